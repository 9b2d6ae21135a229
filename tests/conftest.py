"""Shared fixtures: small meshes in metres, the repository root, a small trained IGR model."""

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
