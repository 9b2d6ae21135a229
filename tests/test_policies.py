"""Tests of the touch policies on a known box (synthetic inputs, no network or simulator)."""

from types import SimpleNamespace

import numpy as np
import pytest
import trimesh

from actvh.shape import uncertainty as U
from actvh.core.frame import to_metres, to_norm
from actvh.policies import POLICIES, PolicyState, TouchCandidate, make_policy
from actvh.policies.gpis_policy import heuristic_candidates
from actvh.shape.touch_cloud import touch_disc

R, B = 40, 1.2
CENTRE = np.array([0.5, 0.0, 0.04])
EXTENTS = np.array([0.10, 0.06, 0.08])
FRAME = SimpleNamespace(centre_m=CENTRE, scale=2.0 / 0.10)
CAMERA = np.array([0.0, 0.0, 0.5])  # in front (-x) and above


def box_mesh():
    """The box as a dense mesh (faces <= 5 mm), like a marching-cubes reconstruction."""
    m = trimesh.creation.box(extents=EXTENTS)
    m.apply_translation(CENTRE)
    return m.subdivide_to_size(0.005)


def box_occupancy():
    c = -B + (np.arange(R) + 0.5) * 2 * B / R
    x = to_metres(np.stack(np.meshgrid(c, c, c, indexing="ij"), -1).reshape(-1, 3), FRAME)
    return np.all(np.abs(x - CENTRE) < EXTENTS / 2, axis=1).reshape(R, R, R)


def distance_to_box(p):
    """Distance (m) of points (n, 3) to the box surface."""
    q = np.abs(np.asarray(p) - CENTRE) - EXTENTS / 2
    outside = np.linalg.norm(np.maximum(q, 0), axis=-1)
    inside = np.minimum(q.max(axis=-1), 0)
    return np.abs(outside + inside)


def camera_cloud(n=1500, seed=0):
    """Points on the faces the camera sees, with outward normals."""
    mesh = box_mesh()
    pts, fi = trimesh.sample.sample_surface_even(mesh, 4 * n, seed=seed)
    nrm = mesh.face_normals[fi]
    visible = np.einsum("ij,ij->i", nrm, CAMERA - pts) > 0
    return pts[visible][:n], nrm[visible][:n]


def reachable(target, approach):
    """Stand-in robot: only the half of the box nearer the camera (x < centre) with a downward or
    horizontal approach (a finger from above or the side) is reachable."""
    return bool(target[0] < CENTRE[0] + 0.01 and approach[2] <= 0.2)


def make_state(points, normals, mask=None, touches=np.zeros((0, 3)), reach=reachable):
    mesh = box_mesh()
    occ = box_occupancy()
    view = CENTRE - CAMERA
    return PolicyState(
        k=int(len(touches)), points_m=points, normals_m=normals,
        touch_mask=np.zeros(len(points), bool) if mask is None else mask,
        camera_position_m=CAMERA, view_direction=view / np.linalg.norm(view), frame=FRAME, bounds=B,
        mesh_m=mesh, occupied=occ, variance=np.zeros(occ.shape), touches_m=touches, reachable=reach)


def centres_z(r):
    """(r, r, r) heights (metres) of the voxel centres."""
    c = -B + (np.arange(r) + 0.5) * 2 * B / r
    x = to_metres(np.stack(np.meshgrid(c, c, c, indexing="ij"), -1).reshape(-1, 3), FRAME)
    return x[:, 2].reshape(r, r, r)


def check_on_box(cands, tol=0.006):
    assert cands, "no candidates"
    for c in cands:
        assert isinstance(c, TouchCandidate)
        assert reachable(c.target_m, c.approach), (c.target_m, c.approach)
        assert distance_to_box(c.target_m[None])[0] < tol, c.target_m
        assert np.isclose(np.linalg.norm(c.approach), 1.0)


def test_random_policy_returns_reachable_targets_on_the_box():
    pts, nrm = camera_cloud()
    policy = make_policy("random", {"max_candidates": 8})
    cands = policy.propose(make_state(pts, nrm), np.random.default_rng(3))
    assert len(cands) == 8
    check_on_box(cands, tol=1e-6)  # targets are projected onto the mesh
    # approach goes into the surface: against the outward normal of the nearest face
    for c in cands:
        closest, _, fi = trimesh.proximity.closest_point(box_mesh(), c.target_m[None])
        assert np.dot(c.approach, box_mesh().face_normals[fi[0]]) < 0
    # the same rng gives the same touches; another gives others
    again = policy.propose(make_state(pts, nrm), np.random.default_rng(3))
    assert all(np.allclose(a.target_m, b.target_m) for a, b in zip(cands, again))
    other = policy.propose(make_state(pts, nrm), np.random.default_rng(4))
    assert not all(np.allclose(a.target_m, b.target_m) for a, b in zip(cands, other))


def test_random_policy_without_reachable_voxels_says_why():
    pts, nrm = camera_cloud()
    policy = make_policy("random", {"max_checks": 20})
    cands = policy.propose(make_state(pts, nrm, reach=lambda t, a: False), np.random.default_rng(0))
    assert cands == []
    assert "reachable" in policy.last_info["reason"]


def test_gpis_policy_heuristic_first_touch_is_reachable_and_behind_the_cloud():
    pts, nrm = camera_cloud()
    policy = make_policy("gpis")
    state = make_state(pts, nrm, reach=lambda t, a: True)
    cands = policy.propose(state, np.random.default_rng(0))
    assert policy.last_info["mode"] == "heuristic"
    far = cands[0]
    assert far.info["heuristic"] == "far_side"
    d = state.view_direction.copy()
    d[2] = 0
    d /= np.linalg.norm(d)
    assert np.dot(far.approach, d) == pytest.approx(-1.0)  # from behind, towards the camera
    assert np.dot(far.target_m - pts.mean(axis=0), d) > 0.02
    # with the stand-in robot only candidates it can reach come back
    cands = policy.propose(make_state(pts, nrm), np.random.default_rng(0))
    assert cands and all(reachable(c.target_m, c.approach) for c in cands)


def test_gpis_policy_after_a_touch_returns_reachable_targets_near_the_box():
    pts, nrm = camera_cloud(300)
    rng = np.random.default_rng(1)
    # one touch on the hidden back face (x = max) and one on the far side face (y = max)
    back = CENTRE + np.array([EXTENTS[0] / 2, 0.0, 0.0])
    side = CENTRE + np.array([0.0, EXTENTS[1] / 2, 0.0])
    d1, n1 = touch_disc(back, [-1.0, 0, 0], 45, rng)
    d2, n2 = touch_disc(side, [0, -1.0, 0], 45, rng)
    P = np.vstack([pts, d1, d2])
    N = np.vstack([nrm, n1, n2])
    mask = np.r_[np.zeros(len(pts), bool), np.ones(len(d1) + len(d2), bool)]
    # fixed hyper-parameters keep the test fast (the marginal-likelihood fit takes ~30 s)
    policy = make_policy("gpis", {"resolution": 20, "max_candidates": 5, "gpis": {"optimise": False}})
    cands = policy.propose(make_state(P, N, mask, touches=np.vstack([back, side])), np.random.default_rng(0))
    assert policy.last_info["mode"] == "gpis"
    # targets lie on the GP's surface (|mean| well under a voxel), which away from the data
    # bulges out of the true box: within 4 cm of it, above the table
    check_on_box(cands, tol=0.04)
    assert all(abs(c.info["mean_m"]) < 0.02 and c.target_m[2] >= 0.01 for c in cands)
    stds = [c.info["std_m"] for c in cands]
    assert stds == sorted(stds, reverse=True)
    t = np.array([c.target_m for c in cands])
    gaps = np.linalg.norm(t[:, None] - t[None], axis=-1)[np.triu_indices(len(t), 1)]
    assert gaps.min() >= 0.01 - 1e-9  # spacing_m


def test_actvh_policy_skips_clusters_near_earlier_touches_and_unreachable_ones():
    pts, nrm = camera_cloud()
    state = make_state(pts, nrm, reach=lambda t, a: True)
    occ = state.occupied
    c = -B + (np.arange(R) + 0.5) * 2 * B / R
    x = to_metres(np.stack(np.meshgrid(c, c, c, indexing="ij"), -1).reshape(-1, 3), FRAME).reshape(R, R, R, 3)
    # two uncertain patches: the top face centre and the -y face centre
    top = occ & (np.linalg.norm(x - (CENTRE + [0, 0, 0.035]), axis=-1) < 0.012)
    front = occ & (np.linalg.norm(x - (CENTRE + [0, -0.025, 0]), axis=-1) < 0.012)
    state.variance = np.where(top | front, 0.25, 0.0)
    # the paper's candidates, the top level only (no gathering for spread retries)
    policy = make_policy("actvh", {"candidates": "variance", "retry_distance_m": 0.0})
    first = policy.propose(state, np.random.default_rng(0))
    z_top = CENTRE[2] + EXTENTS[2] / 2
    top_c, front_c = CENTRE + [0, 0, EXTENTS[2] / 2], CENTRE + [0, -EXTENTS[1] / 2, 0]
    near_top = [np.linalg.norm(c.target_m - top_c) < 0.015 for c in first]
    near_front = [np.linalg.norm(c.target_m - front_c) < 0.015 for c in first]
    assert all(a or b for a, b in zip(near_top, near_front))  # every candidate is in a patch
    assert any(near_top) and any(near_front)
    for c in first:  # flat faces: the approach is straight into the face
        assert (c.approach[2] < -0.99) if abs(c.target_m[2] - z_top) < 1e-6 else (c.approach[1] > 0.99)
    # an earlier touch at the top removes that cluster (within 5 cm)
    state.touches_m = np.array([[CENTRE[0], CENTRE[1], z_top]])
    second = policy.propose(state, np.random.default_rng(0))
    assert second and all(np.linalg.norm(c.target_m - state.touches_m[0]) >= 0.05 for c in second)
    assert policy.last_info["skipped_near_touch"] >= 1
    # a robot that cannot reach anything: empty with a reason
    state.reachable = lambda t, a: False
    state.touches_m = np.zeros((0, 3))
    assert policy.propose(state, np.random.default_rng(0)) == []
    assert "unreachable" in policy.last_info["reason"]


def test_policies_without_a_surface_return_nothing_and_say_why():
    pts, nrm = camera_cloud(200)
    for name in ("actvh", "random"):
        state = make_state(pts, nrm)
        state.mesh_m = None
        policy = make_policy(name)
        assert policy.propose(state, np.random.default_rng(0)) == []
        assert "surface" in policy.last_info["reason"]


def test_registry_and_settings():
    assert set(POLICIES) == {"actvh", "random", "gpis", "random_free", "actvh_paper", "oracle"}
    with pytest.raises(ValueError, match="unknown policy 'nope'"):
        make_policy("nope")
    with pytest.raises(ValueError, match="episodes.random: unknown setting"):
        make_policy("random", {"bandwidth": 3})
    with pytest.raises(ValueError, match="zero or non-finite approach"):
        TouchCandidate([0, 0, 0], [0, 0, 0])


def test_heuristic_with_camera_straight_above():
    pts, _ = camera_cloud(300)
    cands = heuristic_candidates(pts, [0.0, 0.0, -1.0])
    assert len(cands) == 4 and cands[-1].approach.tolist() == [0.0, 0.0, -1.0]


def test_actvh_policy_falls_back_to_lower_variance_when_the_top_level_is_unusable():
    pts, nrm = camera_cloud()
    state = make_state(pts, nrm, reach=lambda t, a: True)
    occ = state.occupied
    c = -B + (np.arange(R) + 0.5) * 2 * B / R
    x = to_metres(np.stack(np.meshgrid(c, c, c, indexing="ij"), -1).reshape(-1, 3), FRAME).reshape(R, R, R, 3)
    top = occ & (np.linalg.norm(x - (CENTRE + [0, 0, 0.035]), axis=-1) < 0.012)
    front = occ & (np.linalg.norm(x - (CENTRE + [0, -0.025, 0]), axis=-1) < 0.012)
    state.variance = np.where(top, 0.25, np.where(front, 2 / 9, 0.0))  # the top most uncertain, then the front
    assert U.variance_levels(state.variance, occ) == pytest.approx([0.25, 2 / 9])
    z_top = CENTRE[2] + EXTENTS[2] / 2
    state.touches_m = np.array([[CENTRE[0], CENTRE[1], z_top]])  # the top was touched already
    front_c = CENTRE + [0, -EXTENTS[1] / 2, 0]
    policy = make_policy("actvh", {"candidates": "variance"})
    cands = policy.propose(state, np.random.default_rng(0))
    assert cands and np.linalg.norm(cands[0].target_m - front_c) < 0.015
    assert policy.last_info["fallback_level"] == pytest.approx(2 / 9) and policy.last_info["levels_tried"] == 2
    # the paper's rule: nothing to touch this step
    paper = make_policy("actvh", {"candidates": "variance", "fallback": False})
    assert paper.propose(state, np.random.default_rng(0)) == []
    assert "1 variance level" in paper.last_info["reason"] and "1 spacing" in paper.last_info["reason"]
    # with both patches touched the surface itself is the last level
    state.touches_m = np.array([[CENTRE[0], CENTRE[1], z_top], front_c])
    last = policy.propose(state, np.random.default_rng(0))
    assert last and policy.last_info["fallback_level"] == 0.0
    assert all(np.linalg.norm(state.touches_m - t.target_m, axis=1).min() >= 0.05 for t in last)


def test_actvh_policy_halves_the_touch_spacing_when_the_object_is_covered():
    pts, nrm = camera_cloud()
    state = make_state(pts, nrm, reach=lambda t, a: True)
    # touches 4 cm apart over the whole box: no place is 5 cm from all of them
    g = np.stack(np.meshgrid(*[np.linspace(-0.06, 0.06, 4)] * 3, indexing="ij"), -1).reshape(-1, 3)
    state.touches_m = CENTRE + g
    policy = make_policy("actvh")
    cands = policy.propose(state, np.random.default_rng(0))
    assert cands and policy.last_info["touch_spacing_m"] == pytest.approx(0.025)
    assert all(np.linalg.norm(state.touches_m - c.target_m, axis=1).min() >= 0.025 for c in cands)
    strict = make_policy("actvh", {"min_touch_distance_floor_m": 0.05})
    assert strict.propose(state, np.random.default_rng(0)) == []


# ------------------------------------------------------------------ floating-point mode (issue 15)
def _shapes():
    """Test shapes in metres, centred at (0.6, 0, h/2): a box, a thin L, a flat plate, a thin rod."""
    from shapely.geometry import Polygon

    ell = trimesh.creation.extrude_polygon(
        Polygon([(0, 0), (0.12, 0), (0.12, 0.012), (0.012, 0.012), (0.012, 0.09), (0, 0.09)]), 0.004)
    ell.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0]))  # standing up, 4 mm thick
    shapes = {
        "box": trimesh.creation.box(extents=(0.10, 0.06, 0.08)),
        "thin_l": ell,
        "flat_plate": trimesh.creation.box(extents=(0.15, 0.10, 0.003)),
        "thin_rod": trimesh.creation.cylinder(radius=0.003, height=0.14, sections=24),
    }
    for m in shapes.values():
        m.apply_translation(-m.bounds.mean(axis=0))
        m.apply_translation([0.6, 0.0, m.extents[2] / 2])
    return shapes


def denormals_survive() -> bool:
    """True when this thread keeps denormal floats (flush-to-zero off), for torch and numpy."""
    import torch

    return bool((torch.tensor(1e-40) * 1.0).item() != 0.0) and bool(np.float32(1e-40) * np.float32(1.0) != 0.0)


def run_policy_geometry() -> dict:
    """Every policy's geometry (MeanShift clustering and KD-trees of actvh.shape.uncertainty, trimesh
    closest-point queries, even surface sampling, the GPIS fit) on each of :func:`_shapes`, in the
    floating-point mode an episode runs its policies in: after the network's work (which flushes
    denormals inside igr.denormals_flushed only). Returns candidates per (shape, policy)."""
    import sys

    from actvh import igr

    camera = np.array([1.25, 0.0, 0.45])
    network = igr.IGRModel(network=igr.build_network({"latent_size": 4, "width": 16, "depth": 2, "skip_in": []}),
                           latents=__import__("torch").zeros(1, 4))
    out = {}
    for name, mesh in _shapes().items():
        network.sdf(np.zeros(4, np.float32), np.zeros((10, 3), np.float32))  # the network's flushed work
        assert denormals_survive(), "the policies would run with denormals flushed to zero"
        frame = SimpleNamespace(centre_m=mesh.bounds.mean(axis=0), scale=2.0 / mesh.extents.max())
        c = -B + (np.arange(R) + 0.5) * 2 * B / R
        x = to_metres(np.stack(np.meshgrid(c, c, c, indexing="ij"), -1).reshape(-1, 3), frame)
        occupied = mesh.contains(x).reshape(R, R, R)
        if not occupied.any():  # thinner than a voxel: the voxel nearest each surface sample
            near = np.unique(np.rint((to_norm(mesh.sample(2000, seed=0), frame) + B) / (2 * B / R) - 0.5)
                             .astype(int).clip(0, R - 1), axis=0)
            occupied[tuple(near.T)] = True
        far = (x[:, 0] > frame.centre_m[0]).reshape(R, R, R)
        variance = np.where(occupied & far, 0.25, 0.0)
        pts, fi = trimesh.sample.sample_surface_even(mesh, 1500, seed=0)  # cKDTree.query_pairs inside
        nrm = mesh.face_normals[fi]
        seen = np.einsum("ij,ij->i", nrm, camera - pts) > 0
        pts, nrm = pts[seen], nrm[seen]
        top = mesh.bounds[1] * [0, 0, 1] + mesh.bounds.mean(axis=0) * [1, 1, 0]
        disc, disc_n = touch_disc(top, [0, 0, -1.0], 40, np.random.default_rng(0))
        for k, (P, N, touches) in enumerate([(pts, nrm, np.zeros((0, 3))),
                                             (np.vstack([pts, disc]), np.vstack([nrm, disc_n]), top[None])]):
            mask = np.r_[np.zeros(len(pts), bool), np.ones(len(P) - len(pts), bool)]
            view = frame.centre_m - camera
            state = PolicyState(k=k, points_m=P, normals_m=N, touch_mask=mask, camera_position_m=camera,
                                view_direction=view / np.linalg.norm(view), frame=frame, bounds=B, mesh_m=mesh,
                                occupied=occupied, variance=variance, touches_m=touches)
            low = {"min_height_m": 0.0}  # the flat plate is 3 mm high: its targets count too
            for policy_name, params in (("actvh", low), ("random", {"max_checks": 50, **low}),
                                        ("gpis", {"resolution": 16, "gpis": {"optimise": False, "max_points": 120},
                                                  **low})):
                policy = make_policy(policy_name, params)
                cands = policy.propose(state, np.random.default_rng(k))
                if not cands:
                    print(name, policy_name, k, policy.last_info, file=sys.stderr)
                assert all(np.isfinite(cand.target_m).all() and np.isfinite(cand.approach).all() for cand in cands)
                out[(name, policy_name, k)] = len(cands)
        assert denormals_survive()
    return out


def test_policy_geometry_on_thin_and_flat_shapes_in_the_episode_fp_mode(tmp_path):
    """The geometry every policy runs (clustering, KD-trees, trimesh queries, the GPIS fit) on a box,
    a thin L, a flat plate and a thin rod, after the network's own flushed work, as in an episode:
    denormals are kept while it runs, and it finishes (in a child process, so that a segmentation
    fault, as seen at an L-shaped object's second touch under flush-to-zero, fails this test instead
    of killing pytest)."""
    import ast
    import subprocess
    import sys
    from pathlib import Path

    code = ("import sys; sys.path.insert(0, sys.argv[1]); import test_policies as t; "
            "out = t.run_policy_geometry(); print(sorted(out.items()))")
    res = subprocess.run([sys.executable, "-c", code, str(Path(__file__).parent)], capture_output=True, text=True,
                         timeout=600, cwd=tmp_path)
    assert res.returncode == 0, f"exit {res.returncode} (-11: segmentation fault):\n{res.stderr[-3000:]}"
    counts = dict(ast.literal_eval(res.stdout.strip().splitlines()[-1]))
    expected = {(shape, policy, k) for shape in ("box", "thin_l", "flat_plate", "thin_rod")
                for policy in ("actvh", "random", "gpis") for k in (0, 1)}
    assert set(counts) == expected
    empty = [key for key, n in counts.items() if n == 0]
    assert not empty, f"no candidates (the geometry was not exercised): {empty}\n{res.stderr[-2000:]}"


def test_denormals_are_kept_again_after_the_network_s_work():
    """igr.complete, IGRModel.sdf and IGRModel.sign_sdf flush denormals only while they run: after
    each (also after one that raises), a denormal float survives in torch and numpy."""
    import torch

    from actvh import igr

    model = igr.IGRModel(network=igr.build_network({"latent_size": 4, "width": 16, "depth": 2, "skip_in": []}),
                         latents=torch.zeros(1, 4))
    z = np.zeros(4, np.float32)
    pts = np.random.default_rng(0).uniform(-0.5, 0.5, (300, 3))
    assert denormals_survive()
    model.sdf(z, pts.astype(np.float32))
    assert denormals_survive()
    model.sign_sdf(z, pts.astype(np.float32))
    assert denormals_survive()
    igr.complete(model, igr.Observation(pts * 0.05 + [0.6, 0, 0.05]), igr.CompletionSettings(steps=3, sample_every=1),
                 seed=0)
    assert denormals_survive()
    with pytest.raises(Exception):
        model.sdf(z, np.zeros((5, 7), np.float32))  # a wrong shape raises inside the flushed block
    assert denormals_survive()
    with igr.denormals_flushed():
        assert not denormals_survive()  # the test can see the mode
    assert denormals_survive()


# ---------------------------------------------------------------- policies as plug-ins

EXAMPLES = __import__("pathlib").Path(__file__).resolve().parents[1] / "docs/examples"


def _user_package(tmp_path, name="userpols"):
    import textwrap

    pkg = tmp_path / name
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "nearest.py").write_text(textwrap.dedent("""
        import numpy as np
        from actvh.policies import TouchCandidate
        def propose(state, rng):                      # no params, no DEFAULTS
            p = state.points_m[np.argmin(state.points_m[:, 2])]
            return [TouchCandidate(p, [0, 0, -1], 1.0)]
    """))
    (pkg / "broken.py").write_text("def propose(state, rng, params):\n    return [(0, 0, 0)]\n")
    (pkg / "peeker.py").write_text("NEEDS_VARIANCE = True\nUSES_GROUND_TRUTH = True\n"
                                   "def propose(state, rng):\n    return []\n")
    (pkg / "nopropose.py").write_text("X = 1\n")
    return name


def test_a_user_policy_is_found_built_and_checked(tmp_path, monkeypatch):
    from actvh.policies import PolicyError, available_policies, check_policy_config

    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.syspath_prepend(str(EXAMPLES))
    pkg = _user_package(tmp_path)
    assert {"actvh", "random", "gpis", "nearest", "broken"} <= set(available_policies([pkg]))
    assert "top_first" in available_policies(["mypolicies"])
    st = make_state(*camera_cloud())
    near = make_policy("nearest", None, [pkg])
    (c,) = near.propose(st, np.random.default_rng(0))
    assert np.isclose(c.target_m[2], st.points_m[:, 2].min()) and near.last_info == {"candidates": 1}
    assert not near.needs_variance and not near.uses_ground_truth  # module flags, False when absent
    peeker = make_policy("peeker", None, [pkg])
    assert peeker.needs_variance and peeker.uses_ground_truth
    top = make_policy("top_first", {"max_candidates": 3}, ["mypolicies"])
    cands = top.propose(st, np.random.default_rng(0))
    assert len(cands) == 3 and cands[0].target_m[2] >= cands[-1].target_m[2]
    assert np.allclose(cands[0].target_m[2], box_mesh().vertices[:, 2].max())
    assert top.last_info["candidates"] == 3 and "checked_up_to" in top.last_info
    with pytest.raises(PolicyError, match="TouchCandidate"):  # one line naming the policy (tests/test_bad_inputs.py)
        make_policy("broken", None, [pkg]).propose(st, np.random.default_rng(0))
    with pytest.raises(PolicyError, match=r"policy_params.top_first: unknown setting\(s\) \['radius'\]"):
        make_policy("top_first", {"radius": 1}, ["mypolicies"])
    with pytest.raises(PolicyError, match="has no function propose"):
        make_policy("nopropose", None, [pkg])
    with pytest.raises(PolicyError, match="unknown policy 'bogus'.*nearest"):
        make_policy("bogus", None, [pkg])
    with pytest.raises(PolicyError, match="'nosuchpkg'.*cannot be imported"):
        make_policy("nearest", None, ["nosuchpkg"])
    # the workflow's check: names, settings of both kinds, duplicates, uncertainty_policies
    built = check_policy_config(["actvh", "top_first"], {"actvh": {"max_candidates": 4}},
                                {"top_first": {"max_candidates": 2}}, ["mypolicies"])
    assert [p.name for p in built] == ["actvh", "top_first"] and built[1].params["max_candidates"] == 2
    with pytest.raises(PolicyError, match="twice"):
        check_policy_config(["random", "random"], {})
    with pytest.raises(PolicyError, match="policy 'actvh'.*episodes.actvh: unknown setting"):
        check_policy_config(["actvh"], {"actvh": {"bogus": 1}})
    with pytest.raises(PolicyError, match=r"policy_params: \['random'\] are built-in"):
        check_policy_config(["random"], {}, {"random": {}})
    with pytest.raises(PolicyError, match=r"uncertainty_policies: unknown policy name\(s\) \['actvhh'\]"):
        check_policy_config(["actvh"], {"uncertainty_policies": ["actvhh"]})


def test_episode_params_of_a_user_policy_and_unchanged_builtin_blocks():
    from actvh.pipeline.provenance import episode_params

    eps = {"seed": 0, "threads": 1, "actvh": {"fallback": True}, "random": {}, "uncertainty_policies": ["actvh"]}
    builtin = episode_params(eps, "actvh", {"top_first": {"max_candidates": 2}}, ["mypolicies"])
    assert builtin == {"seed": 0, "uncertainty_policies": ["actvh"], "actvh": {"fallback": True}}
    user = episode_params(eps, "top_first", {"top_first": {"max_candidates": 2}}, ["mypolicies"])
    assert user == {"seed": 0, "uncertainty_policies": [], "top_first": {"max_candidates": 2},
                    "policy_packages": ["mypolicies"]}


@pytest.mark.slow
def test_workflow_runs_a_user_policy(tmp_path):
    """One module and two config lines: the real workflow runs episodes of the user's policy
    (docs/examples/mypolicies/top_first.py), scores them, and its touches are the policy's."""
    import json
    import shutil

    import pandas as pd

    from workflow_utils import run_snakemake

    work = tmp_path / "work"
    work.mkdir()
    shutil.copytree(EXAMPLES / "mypolicies", work / "mypolicies")
    trimesh.creation.box(extents=(0.06, 0.08, 0.10)).export(work / "box.stl")
    config = {
        "custom_objects": {"box": "box.stl"},
        "test_objects": ["box"],
        "policies": ["top_first", "random"],
        "policy_packages": ["mypolicies"],
        "policy_params": {"top_first": {"max_candidates": 3}},
        "touches": 2,
        "repetitions": 1,
        "methods": ["igr", "hull"],
        "metrics": {"chamfer_samples": 2000},
        "long_exploration": {"runs": []},
        "igr": {"pretrained": "models/igr_default/model.pt", "completion": {"steps": 60, "steps_after_touch": 30}},
        "sim": {"camera": {"width": 320, "height": 240}},
        # the figures and grasps name a policy and touch counts of their own: this study's
        "figures": {"mesh_policy": "top_first", "summary_touches": [0, 2], "curve_touches": 2, "mesh_touches": 2},
        "grasping": {"policy": "top_first", "touches": [0, 2], "objects": ["box"]},
    }
    res = run_snakemake(work, config, "--", "results/metrics.csv", timeout=900)
    assert res.returncode == 0, res.stderr[-3000:]
    table = pd.read_csv(work / "results/metrics.csv")
    assert set(table.policy) == {"top_first", "random"} and len(table) == 2 * 2 * 3  # policies x methods x k
    ep = work / "results/episodes/top_first/box/0"
    info = json.loads((ep / "episode.json").read_text())
    assert info["policy"] == "top_first" and info["policy_params"] == {"max_candidates": 3, "min_spacing_m": 0.03}
    touches = pd.read_csv(ep / "touches.csv")
    made = touches[touches.added.astype(bool)]
    assert len(made) >= 1
    # straight down onto the top of the 10 cm box (table top at z = 0): the policy's own touches
    assert np.allclose(made[["approach_x", "approach_y", "approach_z"]].to_numpy(), [0, 0, -1], atol=1e-6)
    assert (made.perceived_z_m > 0.085).all(), made.perceived_z_m
    # a bad setting of the user's policy stops the run before any job, naming the key
    config["policy_params"] = {"top_first": {"radius": 1}}
    res = run_snakemake(work, config, "-n", "--", "results/metrics.csv", timeout=300)
    assert res.returncode != 0 and "policy_params.top_first: unknown setting(s) ['radius']" in res.stdout + res.stderr


def test_the_planning_modules_name_the_registry_s_built_in_policies():
    from actvh.policies import BUILTIN_POLICIES
    from actvh.pipeline.provenance import POLICY_BLOCKS

    assert POLICY_BLOCKS == tuple(BUILTIN_POLICIES)


def test_evidence_candidates_touch_the_surface_farthest_from_the_cloud():
    """episodes.actvh.candidates evidence: the targets lie on the box where the camera saw nothing, far
    from every observed point; a touch disc there moves the next choice elsewhere; no variance needed."""
    pts, nrm = camera_cloud()
    state = make_state(pts, nrm, reach=lambda t, a: True)
    state.variance = None
    dist, surface = U.evidence_distance(state.occupied, FRAME, B, pts)
    assert surface.sum() == U.surface_voxels(state.occupied).sum() and not dist[~surface].any()
    voxel_m = U.voxel_size(R, B) / FRAME.scale
    seen = np.argwhere(surface & (dist > 0))
    centres = to_metres(U.voxel_centres(np.argwhere(surface), R, B), FRAME)
    near_cloud = np.linalg.norm(centres[:, None, :] - pts[None, ::10], axis=2).min(axis=1)
    assert len(seen) and np.all(dist[surface] <= near_cloud + 1e-12)  # the nearest point, not a subsample's
    assert dist[surface].min() < voxel_m  # the seen faces are covered by the cloud
    on_table, _ = U.evidence_distance(state.occupied, FRAME, B, pts, table_z_m=0.0)
    assert np.all(on_table <= dist) and on_table[surface & (np.abs(dist - on_table) > 0)].max() < 0.04
    bottom = surface & (centres_z(R) < 0.004)
    assert bottom.any() and on_table[bottom].max() < 0.004 and dist[bottom].max() > 0.05
    policy = make_policy("actvh", {"candidates": "evidence"})
    first = policy.propose(state, np.random.default_rng(0))
    assert first and policy.last_info["candidates"] == "evidence"
    from scipy.spatial import cKDTree

    tree = cKDTree(pts)
    d_first = tree.query(first[0].target_m)[0]
    assert distance_to_box(first[0].target_m[None])[0] < 0.006
    assert d_first > 0.03  # the camera saw the -x face and the top; the target is 3 cm or more from both
    assert first[0].target_m[2] >= 0.01 and "cluster_weight" in first[0].info
    # the paper's candidates on the same state need the variance
    assert make_policy("actvh", {"candidates": "variance"}).propose(state, np.random.default_rng(0)) == []
    # a touch disc at the first target: the next target is 5 cm from it and again far from the cloud
    disc, disc_n = touch_disc(first[0].target_m, first[0].approach, 60, np.random.default_rng(1))
    state.points_m = np.vstack([pts, disc])
    state.normals_m = np.vstack([nrm, disc_n])
    state.touches_m = first[0].target_m[None]
    second = policy.propose(state, np.random.default_rng(0))
    assert second and np.linalg.norm(second[0].target_m - first[0].target_m) >= 0.05
    assert cKDTree(state.points_m).query(second[0].target_m)[0] > 0.02


def test_evidence_settings_are_checked():
    with pytest.raises(ValueError, match="episodes.actvh.candidates: 'nope'"):
        make_policy("actvh", {"candidates": "nope"})
    with pytest.raises(ValueError, match="episodes.actvh.evidence_quantiles"):
        make_policy("actvh", {"candidates": "evidence", "evidence_quantiles": [1.5]})


# ------------------------------------------------------------------ a fair comparison: random_free, actvh_paper, oracle
def _free_paths_through_the_front():
    """A free path through the -x face's centre, 3 cm in radius (it covers most of that face)."""
    from actvh.shape.free_space import FreePaths

    seg = np.array([[CENTRE + [-0.12, 0, 0], CENTRE + [-0.03, 0, 0]]])
    return FreePaths(0.03, seg, k=[0], attempt=[0], contact=[False])


def test_random_free_skips_swept_space_and_random_does_not():
    pts, nrm = camera_cloud()
    state = make_state(pts, nrm, reach=lambda t, a: True)
    state.free_paths = _free_paths_through_the_front()
    assert state.free_voxels(U.surface_voxels(state.occupied)).any()
    settings = {"max_candidates": 60, "max_checks": 4000}
    free = make_policy("random_free", settings)  # exclude_free_space by default
    assert free.params["exclude_free_space"] and not make_policy("random").params["exclude_free_space"]
    got = free.propose(state, np.random.default_rng(5))
    assert len(got) == 60 and not any(state.on_free_path(c.target_m) for c in got)
    assert free.last_info["excluded_free_voxels"] > 0
    plain = make_policy("random", settings).propose(state, np.random.default_rng(5))
    assert any(state.on_free_path(c.target_m) for c in plain)  # the paper's random touches there
    # random_free without the exclusion and the spread retries is the random policy, touch for touch
    same = make_policy("random_free", {**settings, "exclude_free_space": False, "retry_distance_m": 0.0}).propose(
        state, np.random.default_rng(5))
    assert all(np.allclose(a.target_m, b.target_m) for a, b in zip(plain, same)) and len(plain) == len(same)


def test_actvh_paper_needs_the_variance_and_touches_the_maximum_variance_cluster():
    from actvh.policies import BUILTIN_POLICIES

    needs = {n for n in BUILTIN_POLICIES if make_policy(n).needs_variance}
    assert needs == {"actvh_paper"}  # actvh at the library default, candidates: evidence
    assert make_policy("actvh", {"candidates": "variance"}).needs_variance
    paper = make_policy("actvh_paper")
    assert paper.params["candidates"] == "variance" and not paper.params["exclude_free_space"]
    assert paper.params["fallback"]
    with pytest.raises(ValueError, match="episodes.actvh_paper: unknown setting"):
        make_policy("actvh_paper", {"candidates": "evidence"})
    pts, nrm = camera_cloud()
    state = make_state(pts, nrm, reach=lambda t, a: True)
    occ = state.occupied
    c = -B + (np.arange(R) + 0.5) * 2 * B / R
    x = to_metres(np.stack(np.meshgrid(c, c, c, indexing="ij"), -1).reshape(-1, 3), FRAME).reshape(R, R, R, 3)
    top = occ & (np.linalg.norm(x - (CENTRE + [0, 0, 0.035]), axis=-1) < 0.012)
    front = occ & (np.linalg.norm(x - (CENTRE + [0, -0.025, 0]), axis=-1) < 0.012)
    state.variance = np.where(top, 0.25, np.where(front, 2 / 9, 0.0))
    state.free_paths = _free_paths_through_the_front()  # ignored: the paper does not exclude free space
    cands = paper.propose(state, np.random.default_rng(0))
    top_c = CENTRE + [0, 0, EXTENTS[2] / 2]
    assert cands and all(np.linalg.norm(t.target_m - top_c) < 0.015 for t in cands)
    assert cands[0].info["max_variance"] == pytest.approx(0.25) and "excluded_free_voxels" not in paper.last_info
    state.variance = None  # without the variance it has nothing to choose from
    assert paper.propose(state, np.random.default_rng(0)) == []


def _oracle_state(mesh_m, reach=lambda t, a: True):
    pts, nrm = camera_cloud()
    state = make_state(pts, nrm, reach=reach)
    state.mesh_m = mesh_m
    state.ground_truth_mesh_m = box_mesh()
    return state


def test_oracle_touches_where_the_reconstruction_is_wrong():
    # the reconstruction misses the back 3 cm of the box (x > centre + 0.02)
    cut = trimesh.creation.box(extents=EXTENTS - [0.03, 0, 0])
    cut.apply_translation(CENTRE - [0.015, 0, 0])
    state = _oracle_state(cut.subdivide_to_size(0.005))
    policy = make_policy("oracle", {"max_candidates": 3})
    cands = policy.propose(state, np.random.default_rng(0))
    assert len(cands) == 3
    back_x = CENTRE[0] + EXTENTS[0] / 2
    best = cands[0]
    assert abs(best.target_m[0] - back_x) < 1e-6 and distance_to_box(best.target_m[None])[0] < 1e-6
    assert best.info["error_mm"] == pytest.approx(30.0, abs=0.5)
    assert best.approach == pytest.approx([-1.0, 0.0, 0.0], abs=1e-6)  # into the back face
    assert all(c.target_m[0] > CENTRE[0] + 0.02 for c in cands)  # every candidate is in the missing part
    scores = [c.score for c in cands]
    assert scores == sorted(scores, reverse=True)
    # a touch there: the next target is 5 cm from it, still where the reconstruction is wrong
    state.touches_m = best.target_m[None]
    nxt = policy.propose(state, np.random.default_rng(1))
    assert nxt and np.linalg.norm(nxt[0].target_m - best.target_m) >= 0.05 and nxt[0].info["error_mm"] > 5
    # a robot that reaches only the front half gets only reachable targets (of small error)
    state = _oracle_state(cut.subdivide_to_size(0.005), reach=reachable)
    got = policy.propose(state, np.random.default_rng(0))
    assert got and all(reachable(c.target_m, c.approach) for c in got)
    # on a correct reconstruction the errors are tiny
    state = _oracle_state(box_mesh())
    assert policy.propose(state, np.random.default_rng(0))
    assert policy.last_info["error_max_mm"] < 1e-3
    # no reconstruction: every true point is maximally wrong, candidates still come
    state = _oracle_state(None)
    got = policy.propose(state, np.random.default_rng(0))
    assert got and all(distance_to_box(c.target_m[None])[0] < 1e-6 for c in got)


def test_the_greedy_oracle_puts_first_the_touch_whose_trial_completion_is_best():
    """With ``state.trial_touch`` the first ``greedy_candidates`` are re-ranked by the Chamfer of the
    completion each touch would give; the others keep the most-wrong order after them."""
    cut = trimesh.creation.box(extents=EXTENTS - [0.03, 0, 0])
    cut.apply_translation(CENTRE - [0.015, 0, 0])
    state = _oracle_state(cut.subdivide_to_size(0.005))
    plain = make_policy("oracle", {"max_candidates": 5, "greedy_candidates": 0}).propose(
        state, np.random.default_rng(0))
    trials = {}

    def trial(target_m, approach):  # a stand-in completion: the lower the target, the better
        trials[tuple(np.round(target_m, 9))] = float(target_m[2]) * 1000.0
        return float(target_m[2]) * 1000.0

    state.trial_touch = trial
    greedy = make_policy("oracle", {"max_candidates": 5, "greedy_candidates": 3, "greedy_random": 0}).propose(
        state, np.random.default_rng(0))
    assert len(trials) == 3 and len(greedy) == len(plain) == 5
    head = [c.info["trial_chamfer_mm"] for c in greedy[:3]]
    assert head == sorted(head) and greedy[0].score == -head[0]
    assert {tuple(c.target_m) for c in greedy[:3]} == {tuple(c.target_m) for c in plain[:3]}
    assert [tuple(c.target_m) for c in greedy[3:]] == [tuple(c.target_m) for c in plain[3:]]
    assert all("trial_chamfer_mm" not in c.info for c in greedy[3:])
    # uniform draws on the true surface join the trials: they can win, and they pass the same checks
    trials.clear()
    mixed = make_policy("oracle", {"max_candidates": 5, "greedy_candidates": 2, "greedy_random": 3}).propose(
        state, np.random.default_rng(0))
    uniform = [c for c in mixed if c.info.get("uniform")]
    assert len(trials) == 5 and len(mixed) == 5 and uniform
    assert all(distance_to_box(c.target_m[None])[0] < 1e-6 and c.target_m[2] >= 0.01 for c in uniform)
    head = [c.info["trial_chamfer_mm"] for c in mixed]
    assert head == sorted(head) and mixed[0].info["trial_chamfer_mm"] == min(trials.values())
    # a uniform draw the robot cannot reach is never tried
    state.reachable = lambda t, a: bool(t[0] < CENTRE[0])
    trials.clear()
    make_policy("oracle", {"max_candidates": 5, "greedy_candidates": 0, "greedy_random": 4}).propose(
        state, np.random.default_rng(0))
    assert len(trials) == 4 and all(t[0] < CENTRE[0] for t in trials)


def test_oracle_refuses_without_the_truth_and_is_the_only_policy_reading_it():
    from actvh.policies import BUILTIN_POLICIES
    from actvh.policies.oracle import distance_to_mesh

    pts, nrm = camera_cloud(200)
    state = make_state(pts, nrm)
    assert state.ground_truth_mesh_m is None
    with pytest.raises(ValueError, match="policy oracle reads the true mesh; only a simulated episode gives it"):
        make_policy("oracle").propose(state, np.random.default_rng(0))
    assert {n for n in BUILTIN_POLICIES if make_policy(n).uses_ground_truth} == {"oracle"}
    assert {n for n, cls in BUILTIN_POLICIES.items() if cls.uses_ground_truth} == {"oracle"}
    with pytest.raises(ValueError, match="episodes.oracle.error_quantile"):
        make_policy("oracle", {"error_quantile": 2})
    # the error is the exact distance to the mesh (points on and off a sphere)
    sphere = trimesh.creation.icosphere(subdivisions=3, radius=0.05)
    rng = np.random.default_rng(2)
    p = rng.normal(size=(500, 3))
    p = p / np.linalg.norm(p, axis=1, keepdims=True) * rng.uniform(0.02, 0.08, (500, 1))
    _, exact, _ = trimesh.proximity.closest_point(sphere, p)
    assert distance_to_mesh(p, sphere, rng) == pytest.approx(exact, abs=1e-6)  # (trimesh: within 0.2 um)


def test_a_costly_policy_runs_fewer_repetitions_paired_with_the_first_ones(tmp_path):
    """policy_repetitions: the oracle's row runs repetition 0 only, the others all three; the plan has
    one episode per (policy, repetition) and scores exactly those."""
    import re

    from workflow_utils import planned_jobs, run_snakemake

    work = tmp_path / "work"
    work.mkdir()
    trimesh.creation.box(extents=(0.06, 0.08, 0.10)).export(work / "box.stl")
    config = {
        "custom_objects": {"box": "box.stl"},
        "test_objects": ["box"],
        "policies": ["actvh", "random", "oracle"],
        "policy_repetitions": {"oracle": 1},
        "policy_methods": {"policies": ["oracle"], "methods": ["igr", "hull"]},
        "repetitions": 3,
        "methods": ["igr", "hull", "bpa"],
        "long_exploration": {"runs": []},
        "igr": {"pretrained": "models/igr_default/model.pt"},
        "grasping": {"objects": ["box"], "repetitions": 1},
    }
    res = run_snakemake(work, config, "-n", "-p", "--", "results/metrics.csv", timeout=300)
    assert res.returncode == 0, res.stderr[-3000:]
    jobs = planned_jobs(res.stdout)
    assert jobs["episode"] == 3 + 3 + 1, jobs
    assert jobs["reconstruct_episode_few_methods"] == 1 and jobs["reconstruct_episode"] == 6, jobs
    episodes = set(re.findall(r"results/episodes/(\w+)/box/(\d+)/episode\.json", res.stdout))
    assert episodes == {(p, r) for p in ("actvh", "random") for r in "012"} | {("oracle", "0")}
    # more than the episodes have is refused before any job, naming the key
    config["policy_repetitions"] = {"oracle": 4}
    res = run_snakemake(work, config, "-n", "--", "results/metrics.csv", timeout=300)
    assert res.returncode != 0 and "policy_repetitions.oracle: 4 exceeds repetitions = 3" in res.stdout + res.stderr


# ------------------------------------------------------------------ retries go elsewhere than a failed attempt
def test_failed_paths_are_the_sweeps_without_contact_and_the_table_hits():
    from actvh.shape.free_space import FreePaths

    state = make_state(*camera_cloud())
    assert state.failed_paths_m(0.01).shape == (0, 2, 3)
    r = 0.006
    sweep = [[0.4, 0.0, 0.05], [0.6, 0.0, 0.05]]          # no contact: failed
    table = [[0.5, 0.1, 0.10], [0.5, 0.1, 0.0 + r]]       # the tip stopped at z = 0: a table hit
    touch = [[0.5, 0.0, 0.20], [0.5, 0.0, 0.08 + r]]      # stopped on the box's top: a touch
    state.free_paths = FreePaths(r, np.array([sweep, table, touch]), k=[0, 0, 1], attempt=[0, 1, 0],
                                 contact=[False, True, True])
    failed = state.failed_paths_m(0.01)
    assert np.allclose(failed, [sweep, table])
    assert np.allclose(state.failed_paths_m(0.09), [sweep, table, touch])  # a touch lower than that counts too


def test_spread_candidates_puts_a_retry_away_from_failed_paths_and_earlier_candidates():
    from actvh.policies.base import spread_candidates

    def cand(x, y):
        return TouchCandidate([x, y, 0.05], [0, 0, -1], score=0)

    a, b, c, d = cand(0.5, 0.0), cand(0.6, 0.0), cand(0.62, 0.0), cand(0.5, 0.2)
    failed = np.array([[[0.5, 0.0, 0.2], [0.5, 0.0, 0.07]]])  # ended 2 cm above a
    order = spread_candidates([a, b, c, d], failed, 0.05, 10)
    assert [o.target_m[:2].tolist() for o in order] == [[0.6, 0.0], [0.5, 0.2], [0.5, 0.0], [0.62, 0.0]]
    assert spread_candidates([a, b, c, d], failed, 0.0, 3) == [a, b, c]  # off: the order, cut
    assert spread_candidates([a, b, c, d], np.zeros((0, 2, 3)), 0.05, 2) == [a, b]  # a first, c near b


def test_lazy_candidates_read_only_as_far_as_needed_and_equal_the_full_spread():
    from actvh.policies.base import LazyCandidates, spread_candidates

    rng = np.random.default_rng(0)
    cands = [TouchCandidate([0.5 + rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1), 0.05], [0, 0, -1], score=-i)
             for i in range(40)]
    failed = np.array([[[0.5, 0.0, 0.2], [0.5, 0.0, 0.07]]])
    for fail, distance in ((failed, 0.05), (np.zeros((0, 2, 3)), 0.05), (failed, 0.0)):
        read = []

        def stream():
            for c in cands:
                read.append(c)  # the expensive check of a real policy would run here
                yield c

        lazy = LazyCandidates(stream(), fail, distance, 10, 30)
        first = lazy[0]
        assert len(read) < 30  # only up to the first candidate that goes first
        assert first is spread_candidates(cands[:30], fail, distance, 10)[0]
        assert list(lazy) == spread_candidates(cands[:30], fail, distance, 10)  # the same, in the same order
        assert len(read) == 30 and lazy.complete and lazy.read == 30  # never past ``wanted``
    empty = LazyCandidates(iter(()), failed, 0.05, 10, 30)
    assert not empty and list(empty) == [] and empty == []


def test_lazy_candidates_are_checked_where_they_leave_the_policy_as_they_are_read():
    from actvh.policies.base import LazyCandidates, PolicyError, checked_candidates

    good = TouchCandidate([0.5, 0.0, 0.05], [0, 0, -1], score=1.0)
    bad = TouchCandidate([0.6, 0.0, 0.05], [0, 0, -1], score=0.0)
    bad.score = float("nan")  # changed after it was made
    lazy = LazyCandidates(iter([good, bad]), np.zeros((0, 2, 3)), 0.0, 10, 10)
    assert lazy[0] is good  # read before the check is set: checked when it is set
    out, _ = checked_candidates("mine", lazy)
    assert out is lazy and out[0] is good
    with pytest.raises(PolicyError, match="policy mine: candidate 1: touch candidate .* non-finite score"):
        out[1]


@pytest.mark.parametrize("name,settings,touched", [("actvh", {}, False), ("random_free", {"max_checks": 4000}, False),
                                                   ("gpis", {"resolution": 16}, True)])
def test_a_policy_checks_reachability_only_for_the_candidates_read(name, settings, touched):
    pts, nrm = camera_cloud()
    mask = np.zeros(len(pts), bool)
    mask[:20] = touched  # GPIS fits its surface once the cloud holds a touch
    checks = []

    def counting(target, approach):
        checks.append(1)
        return reachable(target, approach)

    lazy = make_policy(name, settings).propose(make_state(pts, nrm, mask, reach=counting), np.random.default_rng(3))
    first_checks = len(checks)
    first = lazy[0]
    assert len(checks) == first_checks  # the first was read by propose already
    full = list(lazy)  # read to the end: every check of the full gathering
    assert len(checks) > first_checks and full[0] is first
    again = make_policy(name, settings).propose(make_state(pts, nrm, mask, reach=counting), np.random.default_rng(3))
    assert [c.target_m.tolist() for c in again] == [c.target_m.tolist() for c in full]


@pytest.mark.parametrize("name,settings", [("actvh", {}), ("random_free", {"max_checks": 4000})])
def test_a_retry_after_a_failed_attempt_goes_elsewhere(name, settings):
    from actvh.shape.free_space import FreePaths

    pts, nrm = camera_cloud()
    state = make_state(pts, nrm, reach=lambda t, a: True)
    on = make_policy(name, settings)
    off = make_policy(name, {**settings, "retry_distance_m": 0.0})
    assert on.params["retry_distance_m"] == 0.05
    first_on, first_off = on.propose(state, np.random.default_rng(3)), off.propose(state, np.random.default_rng(3))
    assert np.allclose(first_on[0].target_m, first_off[0].target_m)  # no failure yet: the same first touch
    t = first_on[0].target_m
    gaps = [np.linalg.norm(first_on[1].target_m - t), np.linalg.norm(first_off[1].target_m - t)]
    assert gaps[0] >= 0.05  # the second try is 5 cm away (the box is 10 cm long, so one exists)
    # that touch swept past without contact, ending 2 cm short of the target (not on the path itself)
    start = t + np.array([0.0, 0.0, 0.12])
    state.free_paths = FreePaths(0.006, np.array([[start, t + [0.0, 0.0, 0.02]]]), k=[0], attempt=[0],
                                 contact=[False])
    assert not state.on_free_path(t)
    again_on = on.propose(state, np.random.default_rng(3))
    from actvh.shape.free_space import segment_distances

    assert segment_distances(again_on[0].target_m[None], state.free_paths.segments_m)[0] >= 0.05
    returned = len(again_on)  # reads the candidates to the end, so the counts are the whole gathering's
    assert on.last_info["failed_paths"] == 1 and on.last_info["gathered"] > returned // 3
    if name == "actvh":  # deterministic: without the spread it proposes about the same place again
        assert np.linalg.norm(off.propose(state, np.random.default_rng(3))[0].target_m - t) < 0.01
