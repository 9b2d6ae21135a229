"""Shared fixtures: small meshes in metres, the repository root, small trained IGR models, the simulated
scenes several test modules use, and one torch thread per module."""

from pathlib import Path

import numpy as np
import pytest
import trimesh

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture
def repo() -> Path:
    return REPO


@pytest.fixture
def box_mesh() -> trimesh.Trimesh:
    """A 0.10 x 0.06 x 0.04 m box, off the origin, so centring and scaling are not trivial."""
    box = trimesh.creation.box(extents=(0.10, 0.06, 0.04))
    box.apply_translation((0.3, -0.1, 0.02))
    return box


@pytest.fixture
def sphere_mesh() -> trimesh.Trimesh:
    """A sphere of radius 0.05 m at (0.01, 0.02, 0.03)."""
    s = trimesh.creation.icosphere(subdivisions=3, radius=0.05)
    s.apply_translation((0.01, 0.02, 0.03))
    return s


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(0)


#: The small IGR model of the completion and grid tests (trained once per session on the synthetic shapes).
TINY_IGR = {"latent_size": 8, "width": 64, "depth": 4, "skip_in": [2], "epochs": 50, "shapes_per_batch": 4,
            "points_per_shape": 256, "points_pool": 2048, "lr_step_epochs": 1000, "precision": "fp32",
            "checkpoint_every": 50, "seed": 0, "completion": {"points_per_step": 128}}


@pytest.fixture(scope="session")
def tiny_igr(tmp_path_factory):
    """(checkpoint path, synthetic dataset) of :data:`TINY_IGR`, trained on one thread."""
    import torch

    from actvh.igr import train
    from actvh.igr.synthetic import synthetic_dataset

    out = tmp_path_factory.mktemp("tiny_igr")
    data = synthetic_dataset(2048, seed=0)
    torch.set_num_threads(1)
    train([], TINY_IGR, out / "model.pt", data=data)
    return out / "model.pt", data


@pytest.fixture(scope="module")
def one_torch_thread():
    """One torch thread while a module's tests run (the shared 2-core machine is faster without
    oversubscription); use it with ``pytestmark = pytest.mark.usefixtures("one_torch_thread")``."""
    import torch

    n = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(n)


#: The tiny network of the episode and next-touch tests (training keys; each module adds its completion
#: settings): trained once per session on three boxes.
TINY_BOX_IGR = {"latent_size": 8, "width": 32, "depth": 3, "skip_in": [2], "epochs": 8, "shapes_per_batch": 3,
                "points_per_shape": 256, "points_pool": 1024, "lr_step_epochs": 50, "precision": "fp32",
                "checkpoint_every": 100, "seed": 0}
#: The small box (metres) and the camera of the episode and next-touch scenes.
TINY_BOX = (0.06, 0.08, 0.10)
TINY_SIM = {"camera": {"width": 320, "height": 240}}


@pytest.fixture(scope="session")
def tiny_box_model_path(tmp_path_factory):
    """A checkpoint of :data:`TINY_BOX_IGR` trained from scratch on three boxes, on one thread (a few seconds)."""
    import torch

    from actvh import igr

    data = []
    for i, e in enumerate([(1, 1, 1), (0.6, 0.8, 1.0), (0.5, 1.0, 0.7)]):
        m = trimesh.creation.box(extents=e)
        m.apply_scale(2.0 / m.extents.max())
        pts, fi = trimesh.sample.sample_surface(m, 1024, seed=i)
        data.append((pts.astype(np.float32), m.face_normals[fi].astype(np.float32)))
    path = tmp_path_factory.mktemp("igr") / "model.pt"
    n = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        igr.train([], TINY_BOX_IGR, path, data=(np.stack([d[0] for d in data]), np.stack([d[1] for d in data]),
                                                ["a@r0", "b@r0", "c@r0"]))
    finally:
        torch.set_num_threads(n)
    return path


@pytest.fixture(scope="session")
def tiny_box_scene(tmp_path_factory):
    """The simulated scene of the :data:`TINY_BOX` box (run ``tiny_box``) with the :data:`TINY_SIM` camera."""
    from actvh.sim import build_scene

    return build_scene(trimesh.creation.box(extents=TINY_BOX), "tiny_box", TINY_SIM,
                       cache_dir=tmp_path_factory.mktemp("sim"))


@pytest.fixture(scope="session")
def sim_box_scene(tmp_path_factory):
    """A 0.08 x 0.16 x 0.20 m box (run ``test_box``) in the default simulator: the camera and touch tests'."""
    from actvh.sim import build_scene

    return build_scene(trimesh.creation.box(extents=(0.08, 0.16, 0.20)), "test_box", {},
                       cache_dir=tmp_path_factory.mktemp("box"))
