"""Tests of igr.numerics (which library does the products without autograd) and igr.grid: band (the SDF grid
near its zero level set): the same function, the same signs and the same mesh as the dense grid."""

import numpy as np
import pytest
import torch

from actvh.igr import (CompletionSettings, IGRModel, NormFrame, Observation, build_network, complete, grid_points,
                       mesh_from_sdf, sdf_grid)
from actvh.igr.numerics import Products, cpu_vendor, resolve_blas
from actvh.igr.grid import band_sdf_grid

from conftest import TINY_IGR as CFG  # noqa: E402


@pytest.fixture(scope="module")
def trained(tiny_igr):
    return tiny_igr


def _cut_voxels(vol: np.ndarray) -> np.ndarray:
    """(R, R, R) bool: both ends of every grid edge of ``vol`` whose sign changes (the voxels marching cubes reads)."""
    s = vol < 0
    cut = np.zeros_like(s)
    for ax in range(3):
        edge = np.diff(s, axis=ax)
        lo = [slice(None)] * 3
        hi = [slice(None)] * 3
        lo[ax], hi[ax] = slice(0, -1), slice(1, None)
        cut[tuple(lo)] |= edge
        cut[tuple(hi)] |= edge
    return cut


def _model(path, **igr):
    from actvh.igr import load_model

    return load_model(path, {**CFG, **igr})


def test_auto_blas_is_read_from_the_machine_and_explicit_settings_are_kept():
    amd = "processor\t: 0\nvendor_id\t: AuthenticAMD\nflags\t\t: avx2\n"
    intel = "processor\t: 0\nvendor_id\t: GenuineIntel\nflags\t\t: avx2 amx_bf16\n"
    assert cpu_vendor(amd) == "AuthenticAMD" and cpu_vendor(intel) == "GenuineIntel" and cpu_vendor("") == ""
    from actvh.igr.numerics import numpy_blas

    lib = numpy_blas()
    use, why = resolve_blas("auto", cpuinfo=amd)
    assert use == ("numpy" if lib == "openblas" else "torch") and "AuthenticAMD" in why
    assert resolve_blas("auto", cpuinfo=intel)[0] == "torch"
    assert resolve_blas("numpy", cpuinfo=intel)[0] == "numpy" and resolve_blas("torch", cpuinfo=amd)[0] == "torch"
    with pytest.raises(ValueError, match="igr.blas"):
        resolve_blas("mkl")


def test_numpy_products_are_torchs_to_rounding_and_keep_shapes():
    gen = torch.Generator().manual_seed(0)
    a, w, b = torch.randn(2, 37, 24, generator=gen), torch.randn(24, 24, generator=gen), torch.randn(24, generator=gen)
    for blas in ("torch", "numpy"):
        p = Products(blas)
        m, ab = p.mm(a, w[:, :11]), p.addmm(b, a, w.T)
        assert m.shape == (2, 37, 11) and ab.shape == (2, 37, 24) and m.dtype == torch.float32
        assert torch.allclose(m, a @ w[:, :11], rtol=1e-5, atol=1e-5)
        assert torch.allclose(ab, a @ w.T + b, rtol=1e-5, atol=1e-5)
    with pytest.raises(ValueError, match="blas"):
        Products("mkl")


@pytest.mark.parametrize("size", [
    {"latent_size": 8, "width": 48, "depth": 4, "skip_in": [2]},
    {"latent_size": 0, "width": 32, "depth": 3, "skip_in": [1]},
])
def test_split_forward_is_the_network_in_either_library(size):
    net = build_network(size, seed=3)
    gen = torch.Generator().manual_seed(1)
    z = torch.randn(size["latent_size"], generator=gen) * 0.3
    x = torch.rand(500, 3, generator=gen) * 2 - 1
    with torch.no_grad():
        want = net(z, x)
    for blas in ("torch", "numpy"):
        got = net.sdf_split(z, x, blas)
        assert got.shape == want.shape and torch.allclose(got, want, rtol=1e-5, atol=2e-6)


def test_band_grid_has_the_dense_grids_signs_values_and_mesh(trained, monkeypatch):
    """On the trained test model's shapes and on completions of a cloud: every voxel's sign is the dense
    grid's, both ends of every edge where the sign changes (what marching cubes interpolates) carry their
    own values (to rounding), and the mesh is the dense grid's; fewer voxels are evaluated than the grid has."""
    path, data = trained
    dense, band = _model(path, grid="dense"), _model(path, grid="band", blas="numpy")
    latents = list(dense.latents.numpy())
    c = complete(dense, Observation(data[0][2] * 0.05, data[1][2]),
                 CompletionSettings.from_config(CFG).replace(steps=60, chains=1), seed=0)
    latents.append(c.latent)
    calls = []
    orig = type(band).sdf_split

    def counting(self, latent, pts, chunk=8192):
        calls.append(len(pts))
        return orig(self, latent, pts, chunk)

    monkeypatch.setattr(type(band), "sdf_split", counting)
    for res in (40, 17):
        for z in latents:
            calls.clear()
            vd, vb = sdf_grid(dense, z, res, 1.2), sdf_grid(band, z, res, 1.2)
            assert vb.shape == vd.shape == (res, res, res) and vb.dtype == np.float32
            assert np.array_equal(vd < 0, vb < 0)
            cut = _cut_voxels(vd)
            assert cut.any() and np.allclose(vb[cut], vd[cut], rtol=1e-5, atol=1e-6)
            assert res < 40 or sum(calls) < 0.75 * res ** 3  # at 17^3 the band is the whole grid
            frame = NormFrame(np.zeros(3), 10.0)
            md, mb = mesh_from_sdf(vd, frame, 1.2), mesh_from_sdf(vb, frame, 1.2)
            assert len(md.faces) == len(mb.faces), (len(md.faces), len(mb.faces))
            err = np.abs(md.vertices - mb.vertices).max()
            assert err < 1e-3 * 2.4 / res / 10.0, err  # metres: a thousandth of a voxel (rounding)


def test_band_grid_finds_a_surface_between_coarse_samples():
    """A sphere smaller than the coarse spacing, centred on a voxel that is not a coarse sample: every
    coarse sample is outside it, yet the slope bound marks its cells active from the nearest corners'
    values, so it is not lost."""

    class Sphere:  # an exact SDF with what band_sdf_grid reads from a model
        def sdf_split(self, latent, pts):
            return (np.linalg.norm(np.asarray(pts) + 0.06, axis=1) - 0.1).astype(np.float32)

    res, bounds = 20, 1.2
    vd = Sphere().sdf_split(None, grid_points(res, bounds)).reshape(res, res, res)
    coarse = np.r_[0:res:2, res - 1]
    assert vd[9, 9, 9] < 0 and (vd[np.ix_(coarse, coarse, coarse)] > 0).all()  # (9, 9, 9) is at -0.06
    vb = band_sdf_grid(Sphere(), None, res, bounds)
    assert np.array_equal(vd < 0, vb < 0) and np.array_equal(vb[vd < 0], vd[vd < 0])
    net = build_network({"latent_size": 0, "width": 16, "depth": 2, "skip_in": []}, seed=0)
    with pytest.raises(ValueError, match="igr.grid"):
        IGRModel(network=net, latents=torch.zeros(1, 0), grid="sparse")


def test_manual_completion_with_numpy_products_follows_torchs(trained):
    path, data = trained
    out = {}
    for blas in ("torch", "numpy"):
        model = _model(path, blas=blas)
        settings = CompletionSettings.from_config(CFG).replace(steps=40, chains=2, gradient="manual")
        out[blas] = complete(model, Observation(data[0][2] * 0.05, data[1][2]), settings, seed=1)
    t, n = out["torch"], out["numpy"]
    assert n.info["blas"] == "numpy" and t.info["blas"] == "torch"
    assert np.abs(n.chain_latents - t.chain_latents).max() < 1e-4 * max(1.0, np.abs(t.chain_latents).max())
    assert np.allclose(n.losses, t.losses, rtol=1e-4, atol=1e-6)


def test_occupancy_grids_of_shape_samples_are_the_same_with_the_band(trained):
    """The shape samples' occupancy (the variance policies' grids), each in its own frame: with
    igr.grid: band (band_sdf_grid where bf16 is not fast, sign_sdf elsewhere) the dense grids' signs."""
    from actvh.igr import occupancy_grids

    path, _ = trained
    dense, band = _model(path, grid="dense"), _model(path, grid="band", blas="numpy")
    latents = dense.latents.numpy()
    offsets = np.array([[0.0, 0.0, 0.0], [0.05, -0.1, 0.0], [0.0, 0.0, 0.13]])[: len(latents)]
    occ_d = occupancy_grids(dense, latents[: len(offsets)], 40, 1.2, offsets_norm=offsets)
    occ_b = occupancy_grids(band, latents[: len(offsets)], 40, 1.2, offsets_norm=offsets)
    assert occ_d.shape == occ_b.shape == (len(offsets), 40, 40, 40) and occ_d.any()
    assert np.array_equal(occ_d, occ_b)
    assert not np.array_equal(occ_b[0], occupancy_grids(band, latents[:1], 40, 1.2, offsets_norm=offsets[1:2])[0])


def test_the_mean_of_shape_samples_has_the_same_signs_and_cut_cells_with_the_band(trained):
    """mean_sdf_grid (igr.completion.reconstruction: mean): with igr.grid: band, the dense mean's signs and,
    on every voxel of a cell that marching cubes cuts, its values (last bits aside): the same mesh; dense
    also returns each latent's grid, whose mean it is."""
    from actvh.igr import mean_sdf_grid

    path, _ = trained
    dense, band = _model(path, grid="dense"), _model(path, grid="band", blas="numpy")
    latents = dense.latents.numpy()[:3]
    offsets = np.array([[0.0, 0.0, 0.0], [0.05, -0.1, 0.0], [0.0, 0.0, 0.13]])[: len(latents)]
    vol_d, grids = mean_sdf_grid(dense, latents, offsets, 40, 1.2)
    vol_b, none = mean_sdf_grid(band, latents, offsets, 40, 1.2)
    assert none is None and grids.shape == (len(latents), 40, 40, 40)
    assert np.allclose(vol_d, grids.mean(axis=0), atol=1e-6)
    pts = grid_points(40, 1.2)
    assert np.allclose(grids[1].ravel(), dense.sdf(latents[1], (pts - offsets[1]).astype(np.float32)))
    assert (vol_d < 0).any() and np.array_equal(vol_d < 0, vol_b < 0)
    assert not np.array_equal(vol_d < 0, grids[0] < 0)  # the mean is not the first sample
    cut = _cut_voxels(vol_d)
    assert np.allclose(vol_b[cut], vol_d[cut], atol=1e-5)
    frame = NormFrame(np.zeros(3), 10.0)
    a, b = mesh_from_sdf(vol_d, frame, 1.2), mesh_from_sdf(vol_b, frame, 1.2)
    assert len(a.vertices) == len(b.vertices) and np.allclose(a.vertices, b.vertices, atol=1e-6)
