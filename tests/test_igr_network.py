"""Tests of actvh.igr.network: the gradient helper, geometric initialisation, checkpoint loading."""

import numpy as np
import pytest
import torch

from actvh.igr import IGRModel, IGRNetwork, build_network, gradient, load_model


def test_gradient_of_analytic_sphere_sdf_has_unit_norm_and_radial_direction():
    torch.manual_seed(0)
    x = (torch.rand(500, 3) * 2 - 1).requires_grad_(True)
    f = x.norm(dim=-1) - 0.5
    g = gradient(f, x)
    assert g.shape == x.shape
    assert torch.allclose(g.norm(dim=-1), torch.ones(500), atol=1e-5)
    assert torch.allclose(g, x.detach() / x.detach().norm(dim=-1, keepdim=True), atol=1e-5)


def test_gradient_of_network_matches_finite_differences():
    net = build_network({"latent_size": 4, "width": 32, "depth": 3, "skip_in": [1], "softplus_beta": 10}, seed=3)
    z = torch.zeros(4, dtype=torch.float64)
    net = net.double()
    x = torch.rand(20, 3, dtype=torch.float64, requires_grad=True)
    g = gradient(net(z, x), x)
    eps = 1e-6
    fd = torch.stack([(net(z, x.detach() + eps * e) - net(z, x.detach() - eps * e)) / (2 * eps)
                      for e in torch.eye(3, dtype=torch.float64)], dim=-1)
    assert torch.allclose(g, fd, atol=1e-6)


def test_geometric_init_is_a_sphere_of_radius_one():
    net = build_network({"latent_size": 16, "width": 512, "depth": 4, "skip_in": [2]}, seed=0)
    z = torch.zeros(16)
    u = torch.randn(2000, 3, generator=torch.Generator().manual_seed(1))
    u = u / u.norm(dim=-1, keepdim=True)
    with torch.no_grad():
        means = [float(net(z, r * u).mean()) for r in (0.5, 1.0, 1.5)]
        on_sphere = net(z, u)
    assert abs(means[1]) < 0.1  # zero level set near radius 1
    assert means[0] < -0.25 and means[2] > 0.25  # inside negative, outside positive
    assert float(on_sphere.abs().mean()) < 0.15
    # the radius of the zero crossing along rays, by bisection, is about 1
    lo, hi = torch.full((2000,), 0.3), torch.full((2000,), 2.0)
    with torch.no_grad():
        for _ in range(30):
            mid = (lo + hi) / 2
            inside = net(z, mid[:, None] * u) < 0
            lo, hi = torch.where(inside, mid, lo), torch.where(inside, hi, mid)
    assert abs(float(lo.mean()) - 1.0) < 0.1


def test_invalid_network_sizes_raise():
    with pytest.raises(ValueError, match="skip_in"):
        IGRNetwork(latent_size=8, width=32, depth=4, skip_in=[4])
    with pytest.raises(ValueError, match="width"):
        IGRNetwork(latent_size=64, width=32, depth=4, skip_in=[2])


def test_build_network_is_deterministic_for_a_seed():
    cfg = {"latent_size": 8, "width": 32, "depth": 3, "skip_in": [1]}
    a, b, c = build_network(cfg, seed=1), build_network(cfg, seed=1), build_network(cfg, seed=2)
    for (_, pa), (_, pb), (_, pc) in zip(a.state_dict().items(), b.state_dict().items(), c.state_dict().items()):
        assert torch.equal(pa, pb)
    assert not torch.equal(a.layers[0].weight, c.layers[0].weight)


def test_load_model_rejects_a_checkpoint_of_another_network(tmp_path):
    cfg = {"latent_size": 8, "width": 32, "depth": 3, "skip_in": [1]}
    net = build_network(cfg)
    path = tmp_path / "model.pt"
    torch.save({"network": net.state_dict(), "latents": torch.zeros(2, 8), "config": cfg, "shape_names": ["a", "b"]},
               path)
    model = load_model(path, cfg)
    assert model.latents.shape == (2, 8) and model.latent_size == 8
    assert np.isfinite(model.sdf(np.zeros(8), np.zeros((5, 3)))).all()
    with pytest.raises(ValueError, match="igr.width: checkpoint 32, config 64"):
        load_model(path, {**cfg, "width": 64})
    with pytest.raises(FileNotFoundError, match="does not exist"):
        load_model(tmp_path / "missing.pt", cfg)
    torch.save({"foo": 1}, tmp_path / "bad.pt")
    with pytest.raises(ValueError, match="not an IGR checkpoint"):
        load_model(tmp_path / "bad.pt", cfg)


SHIPPED = __import__("pathlib").Path(__file__).resolve().parents[1] / "models" / "igr_default"


@pytest.mark.skipif(not (SHIPPED / "model.pt").exists(), reason="no shipped checkpoint in models/igr_default")
def test_shipped_checkpoint_matches_the_default_config():
    import json

    from actvh.pipeline.config_check import load_config

    root = SHIPPED.parents[1]
    igr = load_config(root / "config" / "config.yaml")["igr"]
    model = load_model(SHIPPED / "model.pt", igr)
    info = json.loads((SHIPPED / "model.json").read_text())
    assert (SHIPPED / "model.pt").stat().st_size <= 10 * 1024 * 1024
    assert len(info["commit"]) == 40 and info["epochs"] == model.epoch == igr["epochs"]
    assert model.latents.shape == (len(model.shape_names), igr["latent_size"])
    z = model.latents[0].numpy()
    sdf = model.sdf(z, np.array([[0.0, 0.0, 0.0], [1.5, 1.5, 1.5]]))
    assert sdf[1] > 0  # far corner of the box is outside every training shape


def test_the_sdf_chunk_changes_no_value_beyond_rounding():
    """IGRModel.sdf evaluates its points in chunks (SDF_CHUNK) for speed. Each row is its own dot
    products, so the values are the one-pass values; a BLAS may pick another kernel for another
    number of rows and round differently (on the AVX2 machine of 2026-12-17, chunks of 8192 gave the
    one-pass values to the bit and chunks of 1000 did not), hence the 1e-6 tolerance. The signs (the
    occupancy) agree."""
    from actvh.igr import grid_points
    from actvh.igr.network import SDF_CHUNK

    net = build_network({"latent_size": 128, "width": 192, "depth": 6, "skip_in": [3], "softplus_beta": 100}, seed=1)
    model = IGRModel(network=net, latents=torch.zeros(1, 128))
    z = np.random.default_rng(0).normal(0, 0.1, 128).astype(np.float32)
    pts = grid_points(40, 1.2)
    assert len(pts) > SDF_CHUNK
    whole = model.sdf(z, pts, chunk=len(pts))
    assert (whole < 0).any() and (whole > 0).any()
    for got, want in ((model.sdf(z, pts), whole), (model.sdf(z, pts[:12345], chunk=1000), whole[:12345])):
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-6)
        assert np.array_equal(got < 0, want < 0)


def test_network_evaluations_flush_denormals_and_restore():
    """Denormals flushed inside network evaluations (4x faster completion here), not after them
    (scipy's cKDTree.query_pairs segfaults under flush-to-zero)."""
    from actvh.igr.numerics import denormals_flushed

    def flushed():
        return float(torch.tensor([1e-40]) * 1.0) == 0.0

    assert not flushed()
    with denormals_flushed():
        assert flushed()
        with denormals_flushed():
            assert flushed()
        assert flushed()  # the inner block leaves the outer one's setting
    assert not flushed()
    net = build_network({"latent_size": 4, "width": 16, "depth": 2, "skip_in": []})
    model = IGRModel(network=net, latents=torch.zeros((1, 4)), shape_names=["a"])
    model.sdf(np.zeros(4), np.zeros((3, 3)))
    assert not flushed()


@pytest.mark.parametrize("size", [
    {"latent_size": 8, "width": 48, "depth": 4, "skip_in": [2], "softplus_beta": 100},
    {"latent_size": 8, "width": 48, "depth": 5, "skip_in": [1, 3], "softplus_beta": 10},
    {"latent_size": 0, "width": 32, "depth": 3, "skip_in": [1], "softplus_beta": 100},
])
def test_the_tapes_sdf_and_gradient_are_forward_and_autograds(size):
    """The manual gradient's pass (sdf_gradient_tape: the latent's share once per shape, an explicit
    reverse pass) gives forward's SDF and autograd's point gradient (float64: to rounding); its
    derivatives are test_manual_loss_derivatives_are_autograds'."""
    net = build_network(size, seed=1).double()
    for p in net.parameters():
        p.requires_grad_(False)
    gen = torch.Generator().manual_seed(2)
    d = size["latent_size"]
    z = torch.randn(2, d, generator=gen, dtype=torch.float64) * 0.3
    x = (torch.rand(2, 40, 3, generator=gen, dtype=torch.float64) * 2 - 1).requires_grad_(True)
    f_ref = net(z[:, None, :], x)
    g_ref = gradient(f_ref, x)
    f_new, g_new, _ = net.sdf_gradient_tape(z[:, None, :], x.detach())
    assert f_new.shape == f_ref.shape and g_new.shape == g_ref.shape
    assert torch.allclose(f_new, f_ref, atol=1e-12) and torch.allclose(g_new, g_ref, atol=1e-10)
    # the gradient of the first rows only
    _, g_part, _ = net.sdf_gradient_tape(z[:, None, :], x.detach(), grad_rows=7)
    assert g_part.shape == (2, 7, 3) and torch.allclose(g_part, g_ref[:, :7], atol=1e-10)


def test_igr_loss_under_bf16_autocast_and_rejects_another_mode():
    from actvh.igr.loss import LossWeights, igr_loss

    net = build_network({"latent_size": 8, "width": 48, "depth": 4, "skip_in": [2]}, seed=0)
    gen = torch.Generator().manual_seed(0)
    z = torch.randn(3, 8, generator=gen) * 0.1
    surf, nrm = torch.rand(3, 30, 3, generator=gen) - 0.5, torch.randn(3, 30, 3, generator=gen)
    eik = torch.rand(3, 35, 3, generator=gen) * 2 - 1
    w = LossWeights(normal=1.0, eikonal=0.1, latent=0.01)
    total_a, terms_a = igr_loss(net, z, surf, nrm, eik, w, gradient_mode="autograd")
    assert set(terms_a) == {"surface", "normal", "eikonal", "latent", "total"}
    # under bf16 autocast the terms round differently, but agree to bf16's precision
    bf_a = igr_loss(net, z, surf, nrm, eik, w, "bf16", gradient_mode="autograd")[1]
    for key in ("surface", "normal", "eikonal", "total"):
        assert bf_a[key] == pytest.approx(terms_a[key], rel=3e-2, abs=1e-3)
    for mode in ("numeric", "explicit"):  # explicit was retired
        with pytest.raises(ValueError, match="igr.completion.gradient"):
            igr_loss(net, z, surf, nrm, eik, w, gradient_mode=mode)


@pytest.mark.parametrize("size", [
    {"latent_size": 8, "width": 32, "depth": 6, "skip_in": [3], "softplus_beta": 100},
    {"latent_size": 8, "width": 32, "depth": 5, "skip_in": [1, 3], "softplus_beta": 10},
    {"latent_size": 0, "width": 32, "depth": 3, "skip_in": [], "softplus_beta": 100},
])
def test_manual_loss_derivatives_are_autograds(size):
    """igr.completion.gradient: manual (igr_loss_manual) gives the loss and its derivatives with respect
    to the latents, the surface points and the free-space points that autograd gives (create_graph
    through the forward pass), in float64 to rounding (softplus's linear branch beyond beta * a > threshold
    switched off: there autograd's slope is 1 and the kept sigmoid's 1 - 2e-9)."""
    from actvh.igr.loss import LossWeights, igr_loss_manual

    net = build_network(size, seed=1).double()
    net.activation.threshold = 1e9
    for p in net.parameters():
        p.requires_grad_(False)
    gen = torch.Generator().manual_seed(3)
    d, b, n, m, q = size["latent_size"], 3, 20, 25, 7
    z = (torch.randn(b, d, generator=gen, dtype=torch.float64) * 0.3).requires_grad_(True)
    surf = (torch.randn(b, n, 3, generator=gen, dtype=torch.float64) * 0.5).requires_grad_(True)
    nrm = torch.nn.functional.normalize(torch.randn(b, n, 3, generator=gen, dtype=torch.float64), dim=-1)
    eik = torch.randn(b, m, 3, generator=gen, dtype=torch.float64)
    free = (torch.randn(b, q, 3, generator=gen, dtype=torch.float64) * 0.5).requires_grad_(True)
    nw = torch.rand(n, generator=gen, dtype=torch.float64)
    nw[0] = 0.0
    w = LossWeights(normal=1.0, eikonal=0.1, latent=0.01, free_space=2.0)
    pts = torch.cat([surf, eik, free], dim=1)

    def sdf_and_gradient():
        f = net(z[:, None, :], pts)
        return f, gradient(f, pts)

    f, g = sdf_and_gradient()
    total = (f[:, :n].abs().mean() + ((g[:, :n] - nrm).norm(dim=-1) * nw).mean()
             + 0.1 * ((g[:, n:n + m].norm(dim=-1) - 1) ** 2).mean() + 2.0 * torch.relu(0.3 - f[:, n + m:]).mean())
    if d:
        total = total + 0.01 * z.norm(dim=-1).mean()
    inputs = [z, surf, free] if d else [surf, free]
    want = torch.autograd.grad(total, inputs)
    terms, z_bar, surf_bar, free_bar = igr_loss_manual(net, z, surf, nrm, eik, w, normal_weights=nw,
                                                       free_points=free, free_clearance=0.3)
    assert 0 < terms["free_space"] and terms["total"] == pytest.approx(float(total.detach()), rel=1e-13)
    got = [z_bar, surf_bar, free_bar] if d else [surf_bar, free_bar]
    for a, b_ in zip(want, got):
        assert a.shape == b_.shape
        assert torch.allclose(a, b_, rtol=1e-10, atol=1e-13)
    # with softplus's threshold (the network as built): autograd's slope is 1 beyond it, within 2e-9 of ours
    net.activation.threshold = 20.0
    f, g = sdf_and_gradient()
    total = (f[:, :n].abs().mean() + ((g[:, :n] - nrm).norm(dim=-1) * nw).mean()
             + 0.1 * ((g[:, n:n + m].norm(dim=-1) - 1) ** 2).mean() + 2.0 * torch.relu(0.3 - f[:, n + m:]).mean())
    want_surf = torch.autograd.grad(total, surf)[0]
    assert torch.allclose(surf_bar, want_surf, rtol=1e-7, atol=1e-9)


def test_manual_loss_in_fp32_and_under_bf16_autocast():
    """In fp32 the manual loss and latent derivatives are autograd's to rounding; under bf16
    autocast (igr.completion.precision: bf16; the forward pass in bf16, the derivatives' products in
    fp32) to bf16's precision."""
    from actvh.igr.loss import LossWeights, igr_loss, igr_loss_manual

    net = build_network({"latent_size": 8, "width": 48, "depth": 4, "skip_in": [2]}, seed=0)
    for p in net.parameters():
        p.requires_grad_(False)
    gen = torch.Generator().manual_seed(0)
    z = (torch.randn(3, 8, generator=gen) * 0.1).requires_grad_(True)
    surf, nrm = torch.rand(3, 30, 3, generator=gen) - 0.5, torch.randn(3, 30, 3, generator=gen)
    eik = torch.rand(3, 35, 3, generator=gen) * 2 - 1
    w = LossWeights(normal=1.0, eikonal=0.1, latent=0.01)
    total, want = igr_loss(net, z, surf, nrm, eik, w, gradient_mode="autograd")
    want_z = torch.autograd.grad(total, z)[0]
    for precision, rel in (("fp32", 1e-5), ("bf16", 3e-2)):
        terms, z_bar, surf_bar, free_bar = igr_loss_manual(net, z, surf, nrm, eik, w, precision)
        assert free_bar is None and "free_space" not in terms and z_bar.dtype == surf_bar.dtype == torch.float32
        for key in want:
            assert terms[key] == pytest.approx(want[key], rel=rel, abs=1e-6)
        assert float((z_bar - want_z).abs().max()) <= 2 * rel * float(want_z.abs().max())


def test_manual_completion_follows_the_autograd_one():
    """complete(gradient="manual") runs autograd's optimisation (frame shift and free space included):
    fp32 sums in another order, so the latents agree to a few 1e-6, the losses to 1e-5."""
    from actvh.igr import CompletionSettings, FreeSegments, Observation, complete

    net = build_network({"latent_size": 8, "width": 48, "depth": 4, "skip_in": [2]}, seed=0)
    model = IGRModel(network=net, latents=torch.zeros((1, 8)), shape_names=["a"])
    rng = np.random.default_rng(0)
    p = rng.normal(size=(400, 3))
    p /= np.linalg.norm(p, axis=1, keepdims=True)
    pts, nrm = p[p[:, 0] < 0.3] * 0.05, p[p[:, 0] < 0.3]
    free = np.array([[[0.2, 0.0, 0.0], [0.06, 0.0, 0.0]]])
    out = {}
    obs = Observation(pts, nrm, view_direction=np.array([1.0, 0.0, 0.0]))
    settings = CompletionSettings(steps=40, chains=2, points_per_step=64, free_space=True,
                                  free_space_points_per_step=16)
    for mode in ("autograd", "manual"):
        out[mode] = complete(model, obs, settings.replace(gradient=mode), free=FreeSegments(free, 0.01), seed=1)
    e, m = out["autograd"], out["manual"]
    assert e.info["free_points_per_step"] == 16 and e.info["offset_optimised"]
    assert np.abs(m.chain_latents - e.chain_latents).max() < 1e-4 * max(1.0, np.abs(e.chain_latents).max())
    assert m.offset_norm == pytest.approx(e.offset_norm, abs=1e-5) and e.offset_norm != 0
    assert np.allclose(m.losses, e.losses, rtol=1e-4, atol=1e-6)
    for mode in ("numeric", "explicit"):
        with pytest.raises(ValueError, match="igr.completion.gradient"):
            complete(model, obs, settings.replace(steps=2, gradient=mode))


def test_the_first_flushed_block_starts_torch_worker_threads_flushing():
    # torch.set_flush_denormal sets the calling thread only; workers inherit it when the pool starts.
    # A fresh process with 2 threads: inside the first block every thread flushes, after it the
    # calling thread keeps denormals again (scipy's KD-trees run there) and the workers still flush.
    code = (
        "import torch\n"
        "torch.set_num_threads(2)\n"
        "from actvh.igr.numerics import denormals_flushed, pool_flushes_denormals\n"
        "den = lambda n: torch.full((n,), 0x000AAAAA, dtype=torch.int32).view(torch.float32)\n"
        "with denormals_flushed():\n"
        "    inside = pool_flushes_denormals()\n"
        "after = float(((den(1 << 20) * 1.0) == 0).float().mean())\n"
        "main = float(((den(8) * 1.0) == 0).float().mean())\n"
        "print(inside, after, main)\n"
    )
    import subprocess
    import sys
    from pathlib import Path

    repo = Path(__file__).resolve().parents[1]
    out = subprocess.run([sys.executable, "-c", code], cwd=repo, capture_output=True, text=True,
                         env={"PYTHONPATH": str(repo), "PATH": "/usr/bin:/bin", "OMP_NUM_THREADS": "2"}, timeout=300)
    assert out.returncode == 0, out.stderr
    inside, after, main = out.stdout.split()
    assert inside == "True"
    assert float(main) == 0.0  # the calling thread keeps denormals after the block
    assert 0.0 < float(after) < 1.0  # the worker's share flushed, the calling thread's not
