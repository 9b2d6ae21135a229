"""Touches: contact at a face, no contact beside, unreachable out of reach, timeout; the simulated
transfer (no false alarms, a contact or a block on the way); CUSUM. The planner: test_sim_planning.py."""

import numpy as np
import pytest
import trimesh

from actvh.sim import OUTCOMES, RobotPicture, build_scene
from actvh.sim.touch import Cusum, plan_touch

BOX_EXTENTS = (0.08, 0.16, 0.20)


@pytest.fixture(scope="module")
def box_scene(sim_box_scene):
    """The 0.08 x 0.16 x 0.20 m box of conftest's ``sim_box_scene`` (:data:`BOX_EXTENTS`)."""
    assert tuple(sim_box_scene.object_mesh_world.extents.round(6)) == BOX_EXTENTS
    return sim_box_scene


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


def test_cusum_rise_counts_the_samples_since_the_alarmed_sum_was_last_zero():
    det = Cusum(2, threshold=1.25, drift=0.25)
    det.update(np.array([0.5, 0.0]))  # rises once, then falls back to zero
    det.update(np.array([0.0, 0.0]))
    assert det.rise_samples() == 0  # no alarm
    fired = [det.update(np.array([0.5, 0.3])) for _ in range(6)]
    assert fired[-1] and not any(fired[:-1])
    assert det.rise_samples() == 6  # the first channel: six samples of +0.25 since its zero
    slow = Cusum(1, threshold=1.25, drift=0.25)
    assert [slow.update(np.array([0.3])) for _ in range(26)][-1]  # +0.05 a sample: 26 samples to pass 1.25
    assert slow.rise_samples() == 26


def test_scene_cached_makes_a_helper_once(box_scene):
    calls = []
    first = box_scene.cached("test_helper", lambda: calls.append(1) or object())
    assert box_scene.cached("test_helper", lambda: calls.append(1) or object()) is first
    assert calls == [1]


def test_plan_touch_is_the_scene_planners_plan(box_scene):
    target, approach = [0.55, 0.0, 0.15], [1.0, 0.0, 0.0]
    a, b = plan_touch(box_scene, target, approach), box_scene.planner.plan(target, approach)
    assert a.ok and b.ok
    np.testing.assert_array_equal(a.q, b.q)


def test_free_transfers_raise_no_alarm(tmp_path):
    """A 3 cm cube far to the side: transfers to several start poses and their lines through empty
    space end as no_contact, the residual under the CUSUM's drift all the way."""
    cube = trimesh.creation.box(extents=(0.03, 0.03, 0.03))
    scene = build_scene(cube, "far_cube", {"object": {"xy_m": [0.9, 0.5]}, "collision": {"method": "hull"}})
    cases = [([0.55, 0.0, 0.15], [1.0, 0.0, 0.0]), ([0.6, 0.0, 0.3], [0.0, 0.0, -1.0]),
             ([0.55, 0.1, 0.12], [1.0, -0.3, 0.0]), ([0.5, -0.15, 0.25], [1.0, 0.0, -0.6]),
             ([0.62, 0.15, 0.28], [0.2, 0.0, -1.0])]
    drift = scene.config["contact"]["drift"]
    for i, (target, approach) in enumerate(cases):
        res = scene.touch(target, approach, seed=i)
        assert res.outcome == "no_contact", (target, res.reason)
        assert res.extras["phase"] == "line" and res.extras["transfer_s"] > 1.0
        assert res.extras["max_deviation_nm"] < drift, (target, res.extras)
        assert res.start_m is not None and res.path_end_m is not None


def test_an_arm_link_that_hits_the_object_on_the_transfer_is_blocked(box_scene):
    """Planned blind (no picture), the bracelet meets the box on the way to a start beside it: the
    outcome is blocked, nothing perceived; the robot's picture of the box would have avoided it."""
    target, approach = [0.456, -0.209, 0.091], [-0.474, -0.877, -0.078]
    res = box_scene.touch(target, approach, seed=0)
    assert res.outcome == "blocked" and res.outcome in OUTCOMES, res.reason
    assert "Bracelet_Link" in res.reason and "transfer" in res.reason
    assert res.extras["phase"] == "transfer" and res.extras["link"].endswith("Bracelet_Link")
    assert res.extras["geom"].endswith("b_collision")
    assert res.perceived_m is None and res.start_m is None and res.path_end_m is None
    assert res.touched == "object" and res.true_m is not None
    np.testing.assert_allclose(box_scene.data.qpos, box_scene.arm.home_qpos)
    picture = RobotPicture(box_scene.capture().points_m)
    assert not box_scene.reachable(target, approach, picture)
    assert box_scene.touch(target, approach, picture=picture).outcome == "unreachable"


def test_the_finger_meeting_the_object_on_the_transfer_is_a_contact(box_scene):
    """Planned blind, the start lies inside the box: the finger meets the box's top on the way there;
    a contact on the transfer, the disc's approach the tip's motion, no free line."""
    lo, hi = box_scene.object_mesh_world.bounds
    res = box_scene.touch([hi[0] + 0.02, 0.0, 0.1], [1.0, 0.0, 0.0], seed=0)
    assert res.outcome == "contact" and res.touched == "object", res.reason
    assert res.extras["phase"] == "transfer" and res.extras["link"].endswith("finger")
    assert res.start_m is None and res.path_end_m is None
    assert abs(res.true_m[2] - hi[2]) < 0.002  # on the top
    assert res.error_mm < 15.0  # the rod's side may meet the top's edge a little behind the tip
    assert res.approach[2] < -0.9  # moving down onto the top, not along the requested +x
    assert np.linalg.norm(res.approach) == pytest.approx(1.0)


def test_a_touch_judged_reachable_is_executed_along_the_judged_plan(box_scene):
    """The policy's check and the execution share one plan (seed 0), whatever the touch's seed: a
    reachable candidate is never 'unreachable' when it is tried."""
    lo, hi = box_scene.object_mesh_world.bounds
    picture = RobotPicture(np.array([[lo[0], 0.0, 0.1], [lo[0], 0.03, 0.05]]))
    planner = box_scene.planner
    for target, approach in (([lo[0], 0.02, 0.12], [1.0, 0.0, 0.0]), ([lo[0], -0.04, 0.08], [1.0, 0.2, 0.0])):
        assert planner.reachable(target, approach, picture)
        assert planner.planned(target, approach, picture) is planner.planned(target, approach, picture)
        for seed in (3, 11):
            assert box_scene.touch(target, approach, seed=seed, picture=picture).outcome != "unreachable"
