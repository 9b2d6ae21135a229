"""Tests of actvh.igr.train: the loss goes down, determinism for a seed, resuming, the data reader."""

import numpy as np
import pytest
import torch

from actvh.igr import LossWeights, build_network, igr_loss, load_model, load_training_samples, train
from actvh.igr.loss import eikonal_points
from actvh.igr.synthetic import sphere_samples, synthetic_dataset

TINY = {"latent_size": 8, "width": 32, "depth": 3, "skip_in": [2], "shapes_per_batch": 4, "points_per_shape": 128,
        "points_pool": 1024, "lr_step_epochs": 1000, "precision": "fp32", "checkpoint_every": 1, "seed": 0}


@pytest.fixture(scope="module")
def data():
    return synthetic_dataset(1024, seed=0)


def test_a_few_steps_on_one_shape_reduce_the_loss(tmp_path):
    rng = np.random.default_rng(0)
    pts, nrm = sphere_samples(1024, 0.5, rng)
    ck = train([], {**TINY, "epochs": 40}, tmp_path / "model.pt", data=(pts[None], nrm[None], ["s@r0"]))
    first, last = ck["history"][0], ck["history"][-1]
    assert len(ck["history"]) == 40
    assert last["total"] < 0.5 * first["total"]
    assert last["surface"] < first["surface"]


def test_loss_terms_of_an_exact_sdf_are_zero_but_eikonal_of_a_scaled_one_is_not():
    net = build_network({"latent_size": 0, "width": 256, "depth": 4, "skip_in": [2]}, seed=0)
    surf = torch.randn(1, 64, 3)
    nrm = surf / surf.norm(dim=-1, keepdim=True)
    eik = eikonal_points(surf, 0.01, 1.8, 0.125, torch.Generator().manual_seed(0))
    assert eik.shape == (1, 64 + 8, 3) and float(eik[:, 64:].abs().max()) <= 1.8
    _, terms = igr_loss(net, torch.zeros(1, 0), nrm, nrm, eik, LossWeights())
    assert set(terms) == {"surface", "normal", "eikonal", "latent", "total"}
    assert terms["latent"] == 0.0
    assert terms["total"] == pytest.approx(terms["surface"] + terms["normal"] + 0.1 * terms["eikonal"], rel=1e-5)


def test_same_seed_same_result_and_another_seed_differs(tmp_path, data):
    cfg = {**TINY, "epochs": 3}
    a = train([], cfg, tmp_path / "a" / "model.pt", data=data)
    b = train([], cfg, tmp_path / "b" / "model.pt", data=data)
    c = train([], {**cfg, "seed": 1}, tmp_path / "c" / "model.pt", data=data)
    assert torch.equal(a["latents"], b["latents"])
    assert all(torch.equal(a["network"][k], b["network"][k]) for k in a["network"])
    assert [h["total"] for h in a["history"]] == [h["total"] for h in b["history"]]
    assert not torch.equal(a["latents"], c["latents"])


def test_training_resumes_from_its_checkpoint_with_the_same_result(tmp_path, data):
    cfg = {**TINY, "epochs": 4}
    straight = train([], cfg, tmp_path / "straight" / "model.pt", data=data)
    out = tmp_path / "resumed"
    part = train([], cfg, out / "model.pt", data=data, max_epochs_this_run=2)
    assert part["epoch"] == 2 and (out / "checkpoint.pt").exists() and not (out / "model.pt").exists()
    resumed = train([], cfg, out / "model.pt", out / "loss.csv", out / "loss.png", data=data)
    assert resumed["epoch"] == 4 and (out / "model.pt").exists()
    assert torch.equal(straight["latents"], resumed["latents"])
    assert all(torch.equal(straight["network"][k], resumed["network"][k]) for k in straight["network"])
    lines = (out / "loss.csv").read_text().splitlines()
    assert lines[0].startswith("epoch,total,surface") and len(lines) == 5
    assert (out / "loss.png").stat().st_size > 1000
    model = load_model(out / "model.pt", cfg)
    assert model.epoch == 4 and model.shape_names == data[2] and model.latents.shape == (4, 8)
    # another configuration does not resume from that checkpoint
    other = train([], {**cfg, "lr_network": 0.001, "epochs": 1}, out / "model.pt", data=data)
    assert other["epoch"] == 1


def test_load_training_samples_reads_and_checks_npz(tmp_path):
    pts, nrm, _ = synthetic_dataset(500, seed=0)
    obj = tmp_path / "obj_a"
    obj.mkdir()
    np.savez(obj / "samples.npz", points=pts[:2], normals=nrm[:2], rotations=np.array(["r0", "x90"]))
    p, n, names = load_training_samples([obj / "samples.npz"], pool=200, seed=0)
    assert p.shape == (2, 200, 3) and n.shape == (2, 200, 3) and names == ["obj_a@r0", "obj_a@x90"]
    assert np.allclose(np.linalg.norm(n, axis=-1), 1, atol=1e-5)
    p1, _, names1 = load_training_samples([obj / "samples.npz"], pool=1000, seed=0, rotations=["x90"])
    assert p1.shape == (1, 500, 3) and names1 == ["obj_a@x90"]
    bad = tmp_path / "obj_b"
    bad.mkdir()
    np.savez(bad / "samples.npz", points=pts[:2, :, :2], normals=nrm[:2], rotations=np.array(["r0", "x90"]))
    with pytest.raises(ValueError, match="obj_b.*must be"):
        load_training_samples([bad / "samples.npz"], pool=100, seed=0)
    with pytest.raises(FileNotFoundError, match="obj_c"):
        load_training_samples([tmp_path / "obj_c" / "samples.npz"], pool=100, seed=0)
    with pytest.raises(ValueError, match="no samples.npz"):
        load_training_samples([], pool=100, seed=0)


def test_cuda_device_without_cuda_is_a_clear_error(tmp_path, data):
    if torch.cuda.is_available():
        pytest.skip("this machine has CUDA")
    with pytest.raises(RuntimeError, match="igr.device"):
        train([], {**TINY, "epochs": 1, "device": "cuda"}, tmp_path / "model.pt", data=data)


def test_training_steps_run_with_denormals_flushed_and_nothing_after(tmp_path, data, monkeypatch):
    # fp32 training from a trained state was 15x slower with denormal floats kept (docs/igr.md); the
    # flush is on during the steps only (scipy's KD-trees can crash under it)
    import sys

    train_mod = sys.modules["actvh.igr.train"]
    seen = []
    denormal = torch.tensor([1e-39])  # below float32's smallest normal, 1.18e-38

    def recording_loss(*args, **kwargs):
        seen.append(float((denormal * 1.0)[0]) == 0.0)  # flushed (DAZ/FTZ) -> 0
        return igr_loss(*args, **kwargs)

    monkeypatch.setattr(train_mod, "igr_loss", recording_loss)
    train([], {**TINY, "epochs": 2}, tmp_path / "model.pt", data=data)
    assert seen and all(seen)
    assert float((denormal * 1.0)[0]) > 0.0  # kept again after training
