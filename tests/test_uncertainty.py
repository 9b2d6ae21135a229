"""Tests of actvh.shape.uncertainty on hand-made occupancy grids (no network needed)."""

from types import SimpleNamespace

import numpy as np
import pytest
import trimesh
from skimage import measure

from actvh.shape import uncertainty as U
from actvh.core.frame import to_metres, to_norm

R, B = 40, 1.2
FRAME = SimpleNamespace(centre_m=np.array([0.3, -0.1, 0.05]), scale=20.0)  # 1 normalised unit = 5 cm


def _centres():
    c = -B + (np.arange(R) + 0.5) * 2 * B / R
    return np.stack(np.meshgrid(c, c, c, indexing="ij"), axis=-1)


def _box(lo, hi):
    x = _centres()
    return np.all((x > np.asarray(lo)) & (x < np.asarray(hi)), axis=-1)


def _mesh_m(occupied):
    """Marching-cubes mesh (metres) of an occupancy grid, like the reconstruction."""
    h = 2 * B / R
    vol = np.pad(occupied.astype(float), 1)
    verts, faces, _, _ = measure.marching_cubes(vol, 0.5, spacing=(h, h, h))
    verts = verts - B - 0.5 * h
    mesh = trimesh.Trimesh(verts, faces[:, ::-1], process=True)
    trimesh.repair.fix_normals(mesh)
    mesh.vertices = to_metres(mesh.vertices, FRAME)
    return mesh


BASE = _box([-0.5, -0.5, -0.5], [0.5, 0.5, 0.5])
BUMP = _box([0.45, -0.25, -0.25], [0.85, 0.25, 0.25]) & ~BASE  # a region only sample 2 has


def test_identical_samples_have_zero_variance():
    grids = np.stack([BASE] * 4)
    var = U.occupancy_variance(grids)
    assert var.shape == (R, R, R)
    assert np.all(var == 0.0)


def test_samples_differing_in_one_region_put_max_variance_there():
    grids = np.stack([BASE, BASE | BUMP])
    var = U.occupancy_variance(grids)
    assert BUMP.sum() > 0
    assert np.allclose(var[BUMP], 0.25)
    assert np.all(var[~BUMP] == 0.0)
    idx, vmax = U.candidate_voxels(var, BASE | BUMP)
    assert vmax == pytest.approx(0.25)
    assert np.array_equal(np.sort(np.ravel_multi_index(idx.T, var.shape)), np.flatnonzero(BUMP.ravel()))


def test_candidates_must_be_occupied_in_the_reconstruction():
    var = U.occupancy_variance(np.stack([BASE, BASE | BUMP]))
    idx, vmax = U.candidate_voxels(var, BASE)  # the reconstruction lacks the bump
    # no occupied voxel has variance, so the candidates fall back to the surface voxels of BASE
    assert vmax == 0.0
    assert len(idx) == U.surface_voxels(BASE).sum()
    idx, vmax = U.candidate_voxels(var, np.zeros_like(BASE))
    assert len(idx) == 0


def test_chosen_touch_lies_in_the_uncertain_region():
    recon = BASE | BUMP
    var = U.occupancy_variance(np.stack([BASE, recon, recon]))
    clusters = U.rank_clusters(var, recon, FRAME, B, _mesh_m(recon), view_direction=[0, 1, 0])
    assert len(clusters) >= 1
    best = clusters[0]
    t_norm = to_norm(best.target_m[None], FRAME)[0]
    # the target is on the bump's surface (x in [0.45, 0.85] normalised, within a voxel)
    assert 0.4 < t_norm[0] < 0.95, t_norm
    assert abs(t_norm[1]) < 0.35 and abs(t_norm[2]) < 0.35
    # the bump's +x cap is its largest flat face, approached along -x
    assert best.approach[0] < -0.7
    assert np.isclose(np.linalg.norm(best.approach), 1.0)


def test_far_side_cluster_wins_over_equal_near_one():
    recon = BASE.copy()
    near = _box([-0.1, -0.1, -0.5], [0.1, 0.1, -0.35]) & BASE  # z- side
    far = _box([-0.1, -0.1, 0.35], [0.1, 0.1, 0.5]) & BASE     # z+ side
    assert near.sum() == far.sum()
    var = np.where(near | far, 0.25, 0.0)
    view = np.array([0.0, 0.0, 1.0])  # camera below, looking up: z+ is the far side
    clusters = U.rank_clusters(var, recon, FRAME, B, _mesh_m(recon), view)
    assert len(clusters) == 2
    assert clusters[0].far_side and not clusters[1].far_side
    assert to_norm(clusters[0].target_m[None], FRAME)[0][2] > 0.4
    assert clusters[0].approach[2] < -0.9  # pushes down onto the top face
    flipped = U.rank_clusters(var, recon, FRAME, B, _mesh_m(recon), -view)
    assert to_norm(flipped[0].target_m[None], FRAME)[0][2] < -0.4


def test_meanshift_separates_distant_blobs():
    a = np.argwhere(_box([-1, -1, -1], [-0.8, -0.8, -0.8]))
    b = np.argwhere(_box([0.8, 0.8, 0.8], [1, 1, 1]))
    labels = U.cluster_voxels(np.vstack([a, b]), bandwidth_voxels=2.0)
    assert len(set(labels[: len(a)])) == 1 and len(set(labels[len(a):])) == 1
    assert labels[0] != labels[-1]
    assert U.cluster_voxels(a[:1]).tolist() == [0]


def test_flatness():
    assert U.flatness(np.tile([0, 0, 1.0], (10, 1))) == pytest.approx(0.0, abs=1e-6)
    assert U.flatness(np.array([[0, 0, 1.0], [1.0, 0, 0]])) == pytest.approx(np.pi / 2)
    assert U.flatness(np.array([[0, 0, 1.0], [0, 0, 1.0], [1.0, 0, 0]])) == pytest.approx(np.pi)


def test_surface_voxels_of_a_cube():
    cube = _box([-0.5] * 3, [0.5] * 3)
    n = round(cube.sum() ** (1 / 3))
    assert U.surface_voxels(cube).sum() == n**3 - (n - 2) ** 3


def test_voxel_centre_convention():
    c = U.voxel_centres(np.array([[0, R - 1, 20]]), R, B)[0]
    h = 2 * B / R
    assert np.allclose(c, [-B + h / 2, B - h / 2, h / 2])
    back = to_norm(to_metres(c[None], FRAME), FRAME)[0]
    assert np.allclose(back, c)


def test_bad_grids_raise():
    with pytest.raises(ValueError, match="S, R, R, R"):
        U.occupancy_variance(np.zeros((4, 4, 4)))
    with pytest.raises(ValueError, match="differ in shape"):
        U.candidate_voxels(np.zeros((4, 4, 4)), np.zeros((5, 5, 5), bool))


def test_mean_shift_matches_scikit_learn():
    from sklearn.cluster import MeanShift
    from sklearn.metrics import adjusted_rand_score

    rng = np.random.default_rng(0)
    blobs = [rng.integers(0, 40, size=(1, 3)) + rng.integers(-3, 4, size=(60, 3)) for _ in range(8)]
    X = np.unique(np.vstack(blobs), axis=0).astype(float)
    ref = MeanShift(bandwidth=2.0, bin_seeding=True).fit(X)
    labels, modes = U.mean_shift(X, 2.0)
    assert len(modes) == len(ref.cluster_centers_)
    assert adjusted_rand_score(ref.labels_, labels) > 0.99
    # modes are far apart (merged within a bandwidth) and every point is labelled
    d = np.linalg.norm(modes[:, None] - modes[None], axis=-1)[np.triu_indices(len(modes), 1)]
    assert d.min() > 2.0 and labels.min() == 0 and labels.max() == len(modes) - 1
