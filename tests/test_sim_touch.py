"""Touches: contact at a face, no contact beside, unreachable out of reach, timeout; CUSUM."""

import numpy as np
import pytest
import trimesh

from actvh.sim import OUTCOMES, build_scene
from actvh.sim.touch import Cusum, plan_touch

BOX_EXTENTS = (0.08, 0.16, 0.20)


@pytest.fixture(scope="module")
def box_scene(tmp_path_factory):
    box = trimesh.creation.box(extents=BOX_EXTENTS)
    return build_scene(box, "test_box", {}, cache_dir=tmp_path_factory.mktemp("box"))


def test_touch_straight_at_the_face_facing_the_robot(box_scene):
    lo, hi = box_scene.object_mesh_world.bounds
    face_x = lo[0]  # the side the camera cannot see
    target = np.array([face_x, 0.02, 0.12])
    res = box_scene.touch(target, [1.0, 0.0, 0.0], seed=0)
    assert res.outcome == "contact", res.reason
    assert res.touched == "object"
    assert abs(res.perceived_m[0] - face_x) < 0.005  # perceived within 5 mm of the face
    assert np.linalg.norm(res.perceived_m[1:] - target[1:]) < 0.005
    # the true contact lies on the face
    assert abs(res.true_m[0] - face_x) < 0.001
    assert lo[1] <= res.true_m[1] <= hi[1] and lo[2] <= res.true_m[2] <= hi[2]
    assert res.error_mm == pytest.approx(np.linalg.norm(res.perceived_m - res.true_m) * 1000)
    assert res.error_mm < 5.0
    assert 0 <= res.detection_delay_s < 0.05
    assert res.seconds < 5.0
    # the arm is back home afterwards
    np.testing.assert_allclose(box_scene.data.qpos, box_scene.arm.home_qpos)


def test_touch_from_above_and_oblique(box_scene):
    lo, hi = box_scene.object_mesh_world.bounds
    centre = box_scene.object_mesh_world.bounds.mean(axis=0)
    top = np.array([centre[0], centre[1], hi[2]])
    res = box_scene.touch(top, [0.0, 0.0, -1.0])
    assert res.outcome == "contact" and abs(res.true_m[2] - hi[2]) < 0.001 and res.error_mm < 5
    res = box_scene.touch(top, [0.3, 0.2, -1.0])  # oblique: the tip's side touches
    assert res.outcome == "contact" and res.error_mm < 5


def test_path_beside_the_object_is_no_contact(box_scene):
    lo, hi = box_scene.object_mesh_world.bounds
    target = np.array([lo[0], hi[1] + 0.05, 0.1])  # 5 cm beside the box, moving along +x
    res = box_scene.touch(target, [1.0, 0.0, 0.0])
    assert res.outcome == "no_contact", res.reason
    assert res.perceived_m is None and res.true_m is None and np.isnan(res.error_mm)
    assert res.extras["max_deviation_nm"] < box_scene.config["contact"]["drift"]  # no false alarm


def test_target_out_of_reach_is_unreachable(box_scene):
    res = box_scene.touch([1.6, 0.0, 0.1], [1.0, 0.0, 0.0])  # behind the object, 1.6 m out
    assert res.outcome == "unreachable" and "IK" in res.reason
    assert not box_scene.reachable([1.6, 0.0, 0.1], [1.0, 0.0, 0.0])
    lo, _ = box_scene.object_mesh_world.bounds
    assert box_scene.reachable([lo[0], 0.0, 0.1], [1.0, 0.0, 0.0])
    # the arm would hit the table before the finger reaches a point this low
    res = box_scene.touch([lo[0], 0.0, 0.005], [1.0, 0.0, 0.0])
    assert res.outcome == "unreachable"


def test_timeout_is_an_outcome(tmp_path):
    box = trimesh.creation.box(extents=BOX_EXTENTS)
    scene = build_scene(box, "test_box", {"touch": {"timeout_s": 1e-3}}, cache_dir=tmp_path)
    lo, _ = scene.object_mesh_world.bounds
    res = scene.touch([lo[0], 0.0, 0.1], [1.0, 0.0, 0.0])
    assert res.outcome == "timeout" and res.outcome in OUTCOMES


def test_touch_is_reproducible_for_a_seed(box_scene):
    lo, _ = box_scene.object_mesh_world.bounds
    a = box_scene.touch([lo[0], -0.03, 0.08], [1.0, 0.0, 0.0], seed=3)
    b = box_scene.touch([lo[0], -0.03, 0.08], [1.0, 0.0, 0.0], seed=3)
    np.testing.assert_array_equal(a.perceived_m, b.perceived_m)
    np.testing.assert_array_equal(a.true_m, b.true_m)


def test_bad_input_is_a_clear_error(box_scene):
    with pytest.raises(ValueError, match="approach"):
        box_scene.touch([0.5, 0, 0.1], [0, 0, 0])
    with pytest.raises(ValueError, match="target_m"):
        box_scene.touch([np.nan, 0, 0.1], [1, 0, 0])


def test_plan_is_a_straight_line_with_the_finger_along_the_approach(box_scene):
    target, approach = np.array([0.55, 0.0, 0.15]), np.array([1.0, 0.0, 0.0])
    plan = plan_touch(box_scene, target, approach)
    assert plan.ok
    for s, q in zip(plan.s_m, plan.q):
        pos, R = box_scene.ik.site_pose(q)
        np.testing.assert_allclose(pos, target + (s - 0.05) * approach, atol=2e-3)
        assert np.dot(R[:, 2], approach) > np.cos(0.03)


def test_a_start_inside_the_table_is_unreachable_without_ik(box_scene, monkeypatch):
    """The shortcut answers what the full plan answers (unreachable) for starts inside the table
    box, and stays out of the way for a start just above the table top."""
    import actvh.sim.touch as touch

    lo, hi = box_scene.object_mesh_world.bounds
    centre = box_scene.object_mesh_world.bounds.mean(axis=0)
    # targets low on the box, approached upwards: start = target - 5 cm * approach lies in the table
    cases = [([lo[0], 0.0, 0.01], [1.0, 0.0, 1.0]), ([lo[0], 0.03, 0.02], [0.3, 0.2, 1.0]),
             ([hi[0], 0.0, 0.01], [-1.0, 0.0, 1.0]), ([centre[0], lo[1], 0.015], [0.0, 1.0, 0.8]),
             ([centre[0], hi[1], 0.01], [0.2, -1.0, 1.0]), ([centre[0], 0.0, 0.01], [0.0, 0.0, 1.0])]
    quick = [plan_touch(box_scene, t, a) for t, a in cases]
    assert all(not p.ok and "inside the table" in p.reason for p in quick), [p.reason for p in quick]
    calls = []
    monkeypatch.setattr(touch, "_depth_inside_table", lambda scene, point: calls.append(point) and None)
    full = [plan_touch(box_scene, t, a) for t, a in cases]
    assert len(calls) == len(cases)
    assert not any(p.ok for p in full), [p.reason for p in full]  # the IK path says unreachable too
    monkeypatch.undo()
    # a start 1 mm above the top, or only the IK tolerance deep, is left to the plan
    assert touch._depth_inside_table(box_scene, np.array([0.5, 0.0, 0.001])) is None
    assert touch._depth_inside_table(box_scene, np.array([0.5, 0.0, -0.0015])) is None
    assert touch._depth_inside_table(box_scene, np.array([0.5, 0.0, -0.01])) == pytest.approx(0.01)
    assert touch._depth_inside_table(box_scene, np.array([3.0, 0.0, -0.01])) is None  # beside the table
    # a reachable touch is planned as before
    assert plan_touch(box_scene, [lo[0], 0.0, 0.1], [1.0, 0.0, 0.0]).ok


def test_cusum_protocol_numbers():
    det = Cusum(2, threshold=1.25, drift=0.25)
    fired = [det.update(np.array([0.5, 0.0])) for _ in range(8)]
    # each sample adds 0.5 - 0.25: the sum passes 1.25 at the 6th sample
    assert fired.index(True) == 5
    quiet = Cusum(7, threshold=1.25, drift=0.25)
    rng = np.random.default_rng(0)
    assert not any(quiet.update(rng.normal(0, 0.05, 7)) for _ in range(5000))
    scaled = Cusum(1, threshold=1.25, drift=0.25, unit=10.0)  # N m per unit
    assert not any(scaled.update(np.array([2.0])) for _ in range(100))


def test_scene_cached_makes_a_helper_once(box_scene):
    calls = []
    first = box_scene.cached("test_helper", lambda: calls.append(1) or object())
    assert box_scene.cached("test_helper", lambda: calls.append(1) or object()) is first
    assert calls == [1]
