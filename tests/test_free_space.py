"""Free space from the finger's path: segments, distances, voxels, the completion's hinge, the policies."""

import numpy as np
import pytest
import torch
import trimesh

from actvh.shape.free_space import FreePaths, free_segment, outside_hull, segment_distances, unit, voxels_near_paths
from actvh.igr import CompletionSettings, FreeSegments, IGRModel, IGRNetwork, NormFrame, Observation, complete, igr_loss
from actvh.igr.loss import LossWeights
from actvh.policies import PolicyState, make_policy


pytestmark = pytest.mark.usefixtures("one_torch_thread")


def test_free_segment_is_the_tip_sphere_centre_path():
    seg = free_segment([0.0, 0, 0.1], [0.1, 0, 0.1], [2.0, 0, 0], 0.006)  # approach not unit: normalised
    assert np.allclose(seg, [[-0.006, 0, 0.1], [0.094, 0, 0.1]])
    with pytest.raises(ValueError, match="approach"):
        free_segment([0, 0, 0], [1, 0, 0], [0, 0, 0], 0.006)
    with pytest.raises(ValueError, match="finite"):
        free_segment([0, 0, np.nan], [1, 0, 0], [1, 0, 0], 0.006)
    assert np.array_equal(unit([0.0, 3.0, 4.0]), [0.0, 0.6, 0.8])


def test_segment_distances_match_a_dense_sampling(rng):
    segs = rng.uniform(-1, 1, (5, 2, 3))
    pts = rng.uniform(-1.5, 1.5, (300, 3))
    t = np.linspace(0, 1, 1001)
    dense = (segs[:, None, 0] + t[None, :, None] * (segs[:, None, 1] - segs[:, None, 0])).reshape(-1, 3)
    brute = np.linalg.norm(pts[:, None] - dense[None], axis=2).min(axis=1)
    d = segment_distances(pts, segs, chunk=64)
    assert np.all(d <= brute + 1e-12) and np.allclose(d, brute, atol=2e-3)
    assert np.isinf(segment_distances(pts, np.zeros((0, 2, 3)))).all()


def test_voxels_near_paths_flags_the_swept_tube_only_inside_the_mask():
    frame = NormFrame([0.5, 0.0, 0.1], 10.0)  # 1 normalised unit = 0.1 m
    res, bounds = 24, 1.2  # voxel 0.1 normalised = 1 cm
    paths = FreePaths(0.012, [[[0.4, 0.0, 0.1], [0.6, 0.0, 0.1]]], [0], [0], [False])  # along x through the centre
    mask = np.ones((res, res, res), bool)
    near = voxels_near_paths(mask, frame, bounds, paths)
    idx = np.argwhere(near)
    centres = -bounds + (idx + 0.5) * 2 * bounds / res
    centres_m = centres / frame.scale + frame.centre_m
    # every flagged voxel centre is within 12 mm of the line y = 0, z = 0.1 and between x = 0.4 and 0.6 m
    assert len(idx) > 0
    assert np.all(np.hypot(centres_m[:, 1], centres_m[:, 2] - 0.1) <= 0.012 + 1e-9)
    assert centres_m[:, 0].min() >= 0.4 - 0.012 and centres_m[:, 0].max() <= 0.6 + 0.012
    half = mask.copy()
    half[: res // 2] = False
    assert not (voxels_near_paths(half, frame, bounds, paths) & ~half).any()
    assert voxels_near_paths(half, frame, bounds, paths).sum() < near.sum()
    assert not voxels_near_paths(mask, frame, bounds, FreePaths(0.006)).any()


def test_outside_hull_keeps_the_parts_of_the_paths_outside_the_camera_points_hull(rng):
    cube = rng.uniform(-0.05, 0.05, size=(400, 3))  # fills the 10 cm cube: its hull is nearly the cube
    cube = np.vstack([cube, np.array(np.meshgrid(*[[-0.05, 0.05]] * 3)).reshape(3, -1).T])  # exactly the cube
    seg = np.array([[[-0.2, 0.0, 0.0], [0.2, 0.0, 0.0]],    # through it: two parts outside
                    [[-0.2, 0.0, 0.0], [0.0, 0.0, 0.0]],    # into it: one part
                    [[0.0, 0.0, 0.0], [0.01, 0.01, 0.0]],   # inside: none
                    [[-0.2, 0.1, 0.0], [0.2, 0.1, 0.0]]])   # beside it: unchanged
    out = outside_hull(seg, cube)
    assert len(out) == 4
    assert np.allclose(out[0], [[-0.2, 0, 0], [-0.05, 0, 0]]) and np.allclose(out[1], [[0.05, 0, 0], [0.2, 0, 0]])
    assert np.allclose(out[2], [[-0.2, 0, 0], [-0.05, 0, 0]]) and np.allclose(out[3], seg[3])
    # every kept point is outside the hull (or on it), every dropped one inside
    t = np.linspace(0, 1, 201)[:, None]
    kept = np.vstack([a + t * (b - a) for a, b in out])
    assert (np.abs(kept).max(axis=1) >= 0.05 - 1e-9).all()
    # too few points, or a flat cloud, have no 3-D hull: the paths are kept whole
    assert np.array_equal(outside_hull(seg, cube[:3]), seg)
    flat = cube.copy()
    flat[:, 2] = 0.0
    assert np.array_equal(outside_hull(seg, flat), seg)


def test_free_paths_record_round_trip_and_filter_by_step(tmp_path):
    p = FreePaths(0.006)
    p = p.add(free_segment([0, 0, 0], [0.1, 0, 0], [1, 0, 0], 0.006), k=0, attempt=0, contact=False)
    p = p.add(free_segment([0, 0, 0.1], [0, 0, 0.05], [0, 0, -1], 0.006), k=1, attempt=2, contact=True)
    assert len(p) == 2 and len(p.before(1)) == 1 and len(p.before(0)) == 0
    assert p.summary() == {"paths": 2, "with_contact": 1, "length_m": pytest.approx(0.15), "radius_m": 0.006}
    p.save(tmp_path / "free_space.npz")
    q = FreePaths.load(tmp_path / "free_space.npz")
    assert np.array_equal(q.segments_m, p.segments_m) and list(q.k) == [0, 1] and list(q.attempt) == [0, 2]
    assert list(q.contact) == [False, True] and q.radius_m == 0.006


def test_the_hinge_term_is_mean_relu_clearance_minus_sdf():
    torch.manual_seed(0)
    net = IGRNetwork(latent_size=4, width=32, depth=3, skip_in=[1])  # about the unit sphere's SDF
    z = torch.zeros(2, 4)
    surf = torch.randn(2, 16, 3)
    surf = surf / surf.norm(dim=-1, keepdim=True)
    nrm = surf.clone()
    eik = torch.randn(2, 8, 3)
    free = torch.tensor([[[0.0, 0.0, 0.0], [0.5, 0, 0], [3.0, 0, 0]]]).expand(2, -1, -1)
    w = LossWeights(free_space=2.0)
    base, t0 = igr_loss(net, z, surf, nrm, eik, w)
    total, t1 = igr_loss(net, z, surf, nrm, eik, w, free_points=free, free_clearance=0.1)
    with torch.no_grad():
        f = net(z[:, None, :], free)
    expect = torch.relu(0.1 - f).mean()
    assert "free_space" not in t0 and t1["free_space"] == pytest.approx(float(expect), rel=1e-5)
    assert t1["free_space"] > 0.3  # the sphere's centre is well inside: violated
    assert float(total.detach()) == pytest.approx(float(base.detach()) + 2.0 * float(expect), rel=1e-5)
    # the other terms do not see the extra points
    for key in ("surface", "normal", "eikonal", "latent"):
        assert t1[key] == pytest.approx(t0[key], rel=1e-6)


@pytest.fixture(scope="module")
def sphere_model():
    torch.manual_seed(0)
    net = IGRNetwork(latent_size=8, width=64, depth=4, skip_in=[2])
    return IGRModel(network=net, latents=torch.zeros(1, 8))


SPHERE = CompletionSettings(points_per_step=64)


def _half_sphere(n=400, radius=0.05, centre=(0.6, 0.0, 0.1)):
    g = np.random.default_rng(0)
    d = g.normal(size=(n * 3, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    d = d[d[:, 0] < 0][:n]  # the half facing a camera on the -x side
    return np.asarray(centre) + radius * d, d


def test_free_space_pushes_the_sdf_up_along_the_paths_and_only_when_on(sphere_model):
    pts, nrm = _half_sphere()
    seg = np.array([[[0.6, -0.08, 0.1], [0.6, 0.08, 0.1]]])  # through the sphere's centre, behind the seen half
    obs, free, run = Observation(pts, nrm), FreeSegments(seg, 0.006), SPHERE.replace(steps=40, chains=1)
    off = complete(sphere_model, obs, run.replace(free_space=False), free=free, seed=3)  # off: the paths are ignored
    plain = complete(sphere_model, obs, run, seed=3)  # on by default, but no paths
    assert np.array_equal(off.latent, plain.latent) and "free_points_per_step" not in off.info
    on = complete(sphere_model, obs, run.replace(free_space=True, free_space_weight=5.0), free=free, seed=3)
    assert on.info["free_points_per_step"] == 128 and on.info["free_paths"] == 1
    assert on.info["free_clearance_norm"] == pytest.approx(0.006 * on.frame.scale)
    line = np.linspace(seg[0, 0], seg[0, 1], 50)

    def hinge(c):  # mean relu(r - f) along the path, normalised units
        return float(np.maximum(0.006 * c.frame.scale - sphere_model.sdf(c.latent, c.frame.to_norm(line)), 0).mean())

    assert hinge(plain) > 0.05  # the completion without free space fills the path
    assert hinge(on) < 0.5 * hinge(plain)
    with pytest.raises(ValueError, match="free segments must be finite"):
        complete(sphere_model, obs, run.replace(steps=2), free=FreeSegments(np.zeros((2, 3))))


def _box_state(free_paths):
    """A 10 cm box on the table as the reconstruction; the variance is high on its top layer of voxels,
    so the candidates cover the top face (normalised frame: the box spans [-1, 1]^3)."""
    box = trimesh.creation.box(extents=(0.1, 0.1, 0.1))
    box.apply_translation((0.6, 0.0, 0.05))
    frame = NormFrame(box.bounds.mean(axis=0), 2 / 0.1)
    res, bounds = 24, 1.2
    c = -bounds + (np.arange(res) + 0.5) * 2 * bounds / res
    g = np.stack(np.meshgrid(c, c, c, indexing="ij"), -1)
    occupied = np.all(np.abs(g) < 1.0, axis=-1)
    top = occupied & (g[..., 2] > 0.8)
    variance = np.where(top, 0.25, np.where(occupied, 0.1, 0.0))
    return PolicyState(k=1, points_m=box.vertices, normals_m=box.vertex_normals, touch_mask=np.zeros(8, bool),
                       camera_position_m=np.array([1.2, 0, 0.4]), view_direction=np.array([-1.0, 0, 0]),
                       frame=frame, bounds=bounds, mesh_m=box, occupied=occupied, variance=variance,
                       free_paths=free_paths)


@pytest.mark.parametrize("name", ["actvh", "random"])
def test_policies_can_leave_out_voxels_the_finger_passed_through(name):
    # a path straight down through the box's centre, 15 mm wide: no target near it with the option on
    seg = free_segment([0.6, 0.0, 0.2], [0.6, 0.0, -0.05], [0, 0, -1], 0.015)
    paths = FreePaths(0.015, seg[None], [0], [0], [False])
    state = _box_state(paths)
    base = {"max_candidates": 200, "max_checks": 5000} if name == "random" else \
        {"max_candidates": 200, "candidates": "variance"}  # the top layer's variance (_box_state)
    plain = make_policy(name, {**base, "exclude_free_space": False})
    excl = make_policy(name, {**base, "exclude_free_space": True})
    a = plain.propose(state, np.random.default_rng(0))
    b = excl.propose(state, np.random.default_rng(0))
    assert a and b
    assert excl.last_info["excluded_free_voxels"] > 0 and "excluded_free_voxels" not in plain.last_info

    def near(cands):
        return [c for c in cands if segment_distances(c.target_m[None], seg[None])[0] <= 0.015]

    assert near(a), "the plain policy proposes targets on the path (the test would prove nothing)"
    assert not near(b)


def test_schema_defaults_match_the_library(repo):
    """One source of every default: the schema's igr.completion and policy blocks equal the library's."""
    import yaml

    from actvh.igr.settings import COMPLETION_DEFAULTS
    from actvh.policies import POLICIES

    schema = yaml.safe_load((repo / "workflow/schemas/config.schema.yaml").read_text())
    props = schema["properties"]
    completion = props["igr"]["properties"]["completion"]["properties"]
    assert {k: v["default"] for k, v in completion.items()} == COMPLETION_DEFAULTS
    for name in ("actvh", "random"):
        block = props["episodes"]["properties"][name]["properties"]
        assert {k: v["default"] for k, v in block.items()} == POLICIES[name].defaults, name


def test_the_completion_clips_its_paths_at_the_camera_points_only(rng):
    from actvh.episode.step import Cloud, completion_segments

    camera = rng.uniform(-0.05, 0.05, size=(300, 3))
    touch = np.array([[0.3, 0.0, 0.0]])  # a touch far out: not part of the camera's hull
    cloud = Cloud(np.vstack([camera, touch]), np.tile([1.0, 0, 0], (301, 1)), np.r_[np.zeros(300, bool), True])
    seg = np.array([[[0.0, 0.0, 0.0], [0.25, 0.0, 0.0]]])
    assert np.array_equal(completion_segments(CompletionSettings(free_space_region="all"), seg, cloud), seg)
    assert np.array_equal(completion_segments(CompletionSettings(), seg, cloud), seg)  # the default: every path
    clipped = completion_segments(CompletionSettings(free_space_region="outside_camera_hull"), seg, cloud)
    assert len(clipped) == 1 and 0.04 < clipped[0, 0, 0] <= 0.05 and clipped[0, 1, 0] == 0.25
    with pytest.raises(ValueError, match="free_space_region: 'inside' is not one of"):
        completion_segments(CompletionSettings(free_space_region="inside"), seg, cloud)
