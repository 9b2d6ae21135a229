"""Tests of actvh.core.metrics against point-cloud-utils, brute force and analytic values."""

import numpy as np
import point_cloud_utils as pcu
import pytest
import trimesh
from scipy.spatial.distance import cdist

from actvh.core import metrics as M
from actvh.core.sample import sample_points


def sphere(r, centre=(0, 0, 0), sub=5):
    s = trimesh.creation.icosphere(sub, radius=r)
    s.apply_translation(centre)
    return s


def box(lo, hi):
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    b = trimesh.creation.box(extents=hi - lo)
    b.apply_translation((lo + hi) / 2)
    return b


def test_protocol_defaults():
    assert M.DEFAULTS["chamfer_samples"] == 100000
    assert M.DEFAULTS["jaccard_resolution"] == 40
    assert M.DEFAULTS["jaccard_grid"] == "common"


def test_chamfer_points_equals_pcu_and_brute_force(rng):
    a = rng.normal(size=(700, 3))
    b = rng.normal(size=(500, 3)) + 0.3
    d = cdist(a, b)
    brute = d.min(axis=1).mean() + d.min(axis=0).mean()
    ours = M.chamfer_points(a, b)
    assert ours == pytest.approx(brute, rel=1e-12)
    assert ours == pytest.approx(pcu.chamfer_distance(a, b), rel=1e-9)


def test_chamfer_mm_matches_pcu_on_mesh_samples():
    rec = sphere(0.05, (0.01, 0, 0), sub=4)
    gt = box((-0.04, -0.05, -0.03), (0.05, 0.04, 0.06))
    n = 20000
    ours = M.chamfer_mm(rec, gt, n_samples=n, seed=3)
    a = sample_points(rec, n, 3)
    b = sample_points(gt, n, 4)
    assert ours == pytest.approx(1000 * pcu.chamfer_distance(a, b), rel=1e-9)
    # cached ground-truth samples give the same value
    assert M.chamfer_mm(rec, gt, n, 3, gt_points=b) == pytest.approx(ours, rel=1e-12)


def test_chamfer_mm_analytic_concentric_spheres():
    # every nearest neighbour is radial: d = r2 - r1 both ways -> 2 (r2 - r1) = 20 mm
    c = M.chamfer_mm(sphere(0.05), sphere(0.06), n_samples=100000, seed=0)
    assert c == pytest.approx(20.0, abs=0.2)
    # identical meshes: only sampling noise (~0.5 mm at 100k samples on a 5 cm sphere)
    assert M.chamfer_mm(sphere(0.05), sphere(0.05), n_samples=20000) < 2.0


def test_chamfer_not_squared_and_in_mm():
    # boxes 1 cm apart along x, mm scale: not squared means linear in the shift
    b = box((0, 0, 0), (0.05, 0.05, 0.05))
    c1 = M.chamfer_mm(b, b.copy().apply_translation((0.002, 0, 0)), 50000)
    c2 = M.chamfer_mm(b, b.copy().apply_translation((0.004, 0, 0)), 50000)
    assert 0.5 < c1 < 4 and c2 == pytest.approx(2 * c1, rel=0.25)


def test_jaccard_grid_aligned_boxes_exact():
    # union spans [0, 0.1] in x -> voxel 2.5 mm; both boxes lie on voxel boundaries
    a = box((0, 0, 0), (0.08, 0.08, 0.08))
    b = box((0.02, 0, 0), (0.1, 0.08, 0.08))
    assert M.jaccard(a, b, 40, "common", fill_fraction=0.5) == pytest.approx(0.6, abs=1e-9)
    # binvox rule (default): surface voxels count; within one voxel layer
    assert M.jaccard(a, b) == pytest.approx(0.6, abs=0.03)
    assert M.jaccard(a, a) == 1.0


def test_jaccard_analytic_spheres():
    j = M.jaccard(sphere(0.05, sub=4), sphere(0.06, sub=4), fill_fraction=0.5)
    assert j == pytest.approx((5 / 6) ** 3, abs=0.01)
    assert M.jaccard(sphere(0.05, sub=4), sphere(0.06, sub=4)) == pytest.approx((5 / 6) ** 3, abs=0.03)
    # disjoint
    assert M.jaccard(sphere(0.02), sphere(0.02, (0.1, 0, 0))) == 0.0


def test_jaccard_matches_brute_force_inside_test():
    """Independent reference: voxel centres inside the (watertight) meshes by ray casting."""
    rot = trimesh.transformations.rotation_matrix(0.4, [1, 2, 3])
    a = box((-0.05, -0.03, -0.02), (0.05, 0.03, 0.02)).apply_transform(rot)
    b = sphere(0.04, (0.02, 0.01, 0.0), sub=4)
    origin, side = M.common_grid(a, b)
    r = 40
    axes = [origin[i] + (np.arange(r) + 0.5) * side / r for i in range(3)]
    g = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)
    ref = M.jaccard_voxels(a.contains(g), b.contains(g))
    ours = M.jaccard(a, b, r, "common", fill_fraction=0.5)
    assert ours == pytest.approx(ref, abs=0.02)
    assert 0.2 < ref < 0.8  # a non-trivial overlap


def test_per_mesh_grid_ignores_translation_and_scale():
    gt = box((0, 0, 0), (0.1, 0.06, 0.04))
    moved = gt.copy().apply_translation((0.03, 0.01, 0))
    scaled = gt.copy().apply_scale(1.3)
    assert M.jaccard(moved, gt, grid="per_mesh") == pytest.approx(1.0, abs=0.005)
    assert M.jaccard(scaled, gt, grid="per_mesh") == pytest.approx(1.0, abs=0.02)
    assert M.jaccard(moved, gt, grid="common") < 0.8


def test_open_mesh_counts_as_shell():
    s = sphere(0.05, sub=4)
    cap = s.copy()
    cap.update_faces(cap.triangles_center[:, 2] > 0)
    cap.remove_unreferenced_vertices()
    shell = M.jaccard(cap, s)
    assert 0.05 < shell < 0.5  # a one-voxel shell of half the sphere, not the solid
    assert M.jaccard(cap, s, fill_fraction=0.5) < shell


def test_errors_name_the_problem():
    empty = trimesh.Trimesh()
    with pytest.raises(M.MetricError, match="reconstructed mesh is empty"):
        M.chamfer_mm(empty, sphere(0.05))
    with pytest.raises(M.MetricError, match="jaccard_grid"):
        M.jaccard(sphere(0.05), sphere(0.05), grid="bogus")
    with pytest.raises(M.MetricError, match="unknown metrics setting"):
        M.evaluate(sphere(0.05), sphere(0.05), {"chamfer_sample": 10})


def test_evaluate_returns_floats():
    out = M.evaluate(sphere(0.05), sphere(0.06), {"chamfer_samples": 5000})
    assert set(out) == {"chamfer_mm", "jaccard"}
    assert isinstance(out["jaccard"], float) and 15 < out["chamfer_mm"] < 25


def _carve_reference(surf):
    """The axis-line carving by cumulative ORs (the rule of metrics.voxelize, written plainly)."""
    outside = np.zeros_like(surf)
    for axis in range(3):
        outside |= ~np.logical_or.accumulate(surf, axis=axis)
        outside |= ~np.flip(np.logical_or.accumulate(np.flip(surf, axis), axis=axis), axis)
    return outside


def test_carving_matches_the_cumulative_rule_and_keeps_cavities(rng):
    for density in (0.0, 0.01, 0.2):
        surf = rng.random((24, 24, 24)) < density
        assert np.array_equal(M._carve_outside(surf), _carve_reference(surf))
    shell = np.zeros((12, 12, 12), dtype=bool)
    shell[2:10, 2:10, 2:10] = True
    shell[3:9, 3:9, 3:9] = False  # a closed hollow cube: its inside is not reachable
    outside = M._carve_outside(shell)
    assert not outside[3:9, 3:9, 3:9].any() and outside[0].all() and outside[:, :, 11].all()


def test_the_true_meshs_voxels_are_kept_per_grid_with_the_same_values(monkeypatch):
    """Reconstructions inside the true mesh's box share its box as the common grid: the true mesh is
    voxelised once for them, and every value equals the uncached one (the per-mesh grid is always shared)."""
    gt = trimesh.creation.box(extents=(0.10, 0.06, 0.08))
    inner = trimesh.creation.icosphere(subdivisions=2, radius=0.025)
    smaller = trimesh.creation.box(extents=(0.05, 0.05, 0.05))
    wider = trimesh.creation.box(extents=(0.14, 0.04, 0.04))  # sticks out: a grid of its own
    calls = []
    real = M.voxelize
    monkeypatch.setattr(M, "voxelize", lambda mesh, *a, **k: calls.append(mesh) or real(mesh, *a, **k))
    for grid in ("common", "per_mesh"):
        cache: dict = {}
        for rec in (inner, smaller, wider, inner):
            assert M.jaccard(rec, gt, 20, grid, 2, gt_voxels=cache) == M.jaccard(rec, gt, 20, grid, 2)
        gt_calls = sum(m is gt for m in calls)
        calls.clear()
        # cached: once for the shared grid (+ once for the wider mesh's, common only); uncached: 4 times
        assert gt_calls == 4 + (2 if grid == "common" else 1)
        assert len(cache) == (2 if grid == "common" else 1)
