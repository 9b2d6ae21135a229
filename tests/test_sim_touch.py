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


def _shortcut_and_full_plan(scene, cases, monkeypatch):
    """plan_touch of each (target, approach) with the IK-free shortcut, then with it switched off."""
    import actvh.sim.touch as touch

    quick = [plan_touch(scene, t, a) for t, a in cases]
    calls = []
    monkeypatch.setattr(touch, "_start_unreachable", lambda scene, start, direction: calls.append(start) and None)
    full = [plan_touch(scene, t, a) for t, a in cases]
    monkeypatch.undo()
    assert len(calls) == len(cases)
    return quick, full


def test_a_finger_in_the_table_is_unreachable_without_ik(box_scene, monkeypatch):
    """The shortcut answers what the full plan answers (unreachable) for starts inside the table box
    and for starts above it whose finger, pointing up, would reach into it; it stays out of the way
    for a start just above the table top."""
    import actvh.sim.touch as touch

    lo, hi = box_scene.object_mesh_world.bounds
    centre = box_scene.object_mesh_world.bounds.mean(axis=0)
    # targets low on the box, approached upwards: start = target - 5 cm * approach lies in the table
    inside = [([lo[0], 0.0, 0.01], [1.0, 0.0, 1.0]), ([lo[0], 0.03, 0.02], [0.3, 0.2, 1.0]),
              ([hi[0], 0.0, 0.01], [-1.0, 0.0, 1.0]), ([centre[0], lo[1], 0.015], [0.0, 1.0, 0.8]),
              ([centre[0], hi[1], 0.01], [0.2, -1.0, 1.0]), ([centre[0], 0.0, 0.01], [0.0, 0.0, 1.0])]
    # starts 1-3 cm above the table, the finger steeply up: its rod behind the tip lies in the table
    rod = [([lo[0], 0.0, 0.06], [0.3, 0.0, 1.0]), ([hi[0], 0.02, 0.07], [-0.5, 0.0, 1.0]),
           ([centre[0], lo[1], 0.05], [0.0, 1.0, 0.6])]
    quick, full = _shortcut_and_full_plan(box_scene, inside + rod, monkeypatch)
    assert all(not p.ok and "start pose is" in p.reason and "inside the table" in p.reason
               for p in quick[:len(inside)]), [p.reason for p in quick]
    assert all(not p.ok and "behind the tip" in p.reason for p in quick[len(inside):]), [p.reason for p in quick]
    assert not any(p.ok for p in full), [p.reason for p in full]  # the IK path says unreachable too
    tol, ang = box_scene.ik.position_tolerance_m, box_scene.ik.angle_tolerance_rad
    down, side = np.array([0.0, 0.0, -1.0]), np.array([1.0, 0.0, 0.0])
    # a start 1 mm above the top, or only the IK tolerance deep, is left to the plan
    assert touch._finger_in_table(box_scene, np.array([0.5, 0.0, 0.001]), side, tol, ang) is None
    assert touch._finger_in_table(box_scene, np.array([0.5, 0.0, -0.0015]), side, tol, ang) is None
    depth, behind = touch._finger_in_table(box_scene, np.array([0.5, 0.0, -0.01]), side, tol, ang)
    assert depth == pytest.approx(0.01) and behind == 0.0
    assert touch._finger_in_table(box_scene, np.array([3.0, 0.0, -0.01]), side, tol, ang) is None  # beside it
    assert touch._finger_in_table(box_scene, np.array([0.5, 0.0, 0.02]), down, tol, ang) is None  # rod above
    # 2 cm above the top, 45 degrees up: the rod is in the table from 31 mm behind the tip on
    depth, behind = touch._finger_in_table(box_scene, np.array([0.5, 0.0, 0.02]), np.array([1.0, 0.0, 1.0]) /
                                           np.sqrt(2.0), tol, ang)
    assert 0.03 < behind < 0.05 and depth > tol + behind * ang + 1e-3
    # a reachable touch is planned as before
    assert plan_touch(box_scene, [lo[0], 0.0, 0.1], [1.0, 0.0, 0.0]).ok


def test_a_wrist_beyond_reach_is_unreachable_without_ik(box_scene, monkeypatch):
    """Starts on the far side of the object, the finger pointing back at the robot (or far out and
    high), put the wrist beyond what the arm reaches: the shortcut and the full plan agree."""
    lo, hi = box_scene.object_mesh_world.bounds
    far = [([hi[0], 0.0, 0.1], [-1.0, 0.0, 0.0]), ([hi[0], hi[1], 0.15], [-1.0, -1.0, 0.0]),
           ([1.0, 0.0, 0.3], [0.0, 0.0, -1.0]), ([hi[0], lo[1], 0.05], [-1.0, 0.3, -0.2])]
    quick, full = _shortcut_and_full_plan(box_scene, far, monkeypatch)
    assert all(not p.ok and "beyond its reach" in p.reason for p in quick), [p.reason for p in quick]
    assert not any(p.ok for p in full), [p.reason for p in full]
    assert all("no IK solution" in p.reason for p in full), [p.reason for p in full]
    # a reachable start is left to the plan and planned
    from actvh.sim.robot import wrist_reach

    reach = wrist_reach(box_scene.model, box_scene.arm, box_scene.ik)
    start = np.array([lo[0] - 0.05, 0.0, 0.1])
    assert reach.excess_m(start, np.array([1.0, 0.0, 0.0]), 1e-3, 0.02) < 0
    assert plan_touch(box_scene, [lo[0], 0.0, 0.1], [1.0, 0.0, 0.0]).ok


def test_the_wrist_reach_bounds_every_posture(box_scene):
    """WristReach holds at random joint configurations: the wrist centre (joint 6's anchor) within
    radius_m of centre_m, and behind_tip_m behind the tip on the tool axis (within offset_m); the
    bound is tight to a few millimetres (the arm stretched out)."""
    import mujoco

    from actvh.sim.robot import wrist_reach

    reach = wrist_reach(box_scene.model, box_scene.arm, box_scene.ik)
    assert reach is not None and 0.7 < reach.radius_m < 0.8 and 0.3 < reach.behind_tip_m < 0.4
    m = box_scene.model
    data = mujoco.MjData(m)
    j6, site = m.joint(box_scene.arm.joints[5]).id, m.site(box_scene.arm.tip_site).id
    lo = np.where(m.jnt_limited, m.jnt_range[:, 0], -np.pi)
    hi = np.where(m.jnt_limited, m.jnt_range[:, 1], np.pi)
    rng = np.random.default_rng(0)
    gap, off = [], []
    for _ in range(3000):
        data.qpos[:] = rng.uniform(lo, hi)
        mujoco.mj_kinematics(m, data)
        wrist, tip = data.xanchor[j6], data.site_xpos[site]
        axis = data.site_xmat[site].reshape(3, 3) @ box_scene.ik.axis
        gap.append(reach.radius_m - np.linalg.norm(wrist - reach.centre_m))
        off.append(np.linalg.norm(wrist - (tip - reach.behind_tip_m * axis)))
        assert reach.excess_m(tip, axis, 0.0, 0.0) <= 0.0  # a pose the arm takes is never "beyond reach"
    assert min(gap) >= 0 and min(gap) < 0.02
    assert max(off) <= reach.offset_m + 1e-9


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
