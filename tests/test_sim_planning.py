"""The robot's touch planner: the line, the shortcuts, the picture checks, the transfer; never the true object."""

import mujoco
import numpy as np
import pytest
import trimesh

from actvh.igr import NormFrame
from actvh.sim import TRANSFER_QPOS, RobotPicture, TouchPlanner, build_scene
from actvh.sim.robot import wrist_reach

#: The 8 x 16 x 20 cm box of tests/test_sim_touch.py as the scene places it (centre over (0.62, 0), on the table).
BOX_LO, BOX_HI = np.array([0.58, -0.08, 0.0]), np.array([0.66, 0.08, 0.20])
FACE = ([0.58, 0.0, 0.1], [1.0, 0.0, 0.0])  # the box's side facing the robot, level approach


@pytest.fixture(scope="module")
def planner():
    return TouchPlanner.for_config({})


def _box_picture(voxel_m=0.01, points=True, voxels=True) -> RobotPicture:
    """The box as a robot might know it: points on its faces every 5 mm, voxels filling it."""
    box = trimesh.creation.box(bounds=[BOX_LO, BOX_HI])
    surface = trimesh.sample.sample_surface_even(box, 3000, seed=0)[0] if points else np.zeros((0, 3))
    axes = [np.arange(lo + voxel_m / 2, hi, voxel_m) for lo, hi in zip(BOX_LO, BOX_HI)]
    occupied = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3) if voxels else None
    return RobotPicture(points_m=surface, occupied_m=occupied, voxel_m=voxel_m)


def test_plan_is_a_straight_line_with_the_finger_along_the_approach(planner):
    target, approach = np.array([0.55, 0.0, 0.15]), np.array([1.0, 0.0, 0.0])
    plan = planner.plan(target, approach)
    assert plan.ok, plan.reason
    for s, q in zip(plan.s_m, plan.q):
        pos, R = planner.ik.site_pose(q)
        np.testing.assert_allclose(pos, target + (s - 0.05) * approach, atol=2e-3)
        assert np.dot(R[:, 2], approach) > np.cos(0.03)
    # the transfer: home, the transfer posture, the start; joint 7 (the roll) does not turn on its second leg
    np.testing.assert_allclose(plan.q_transfer[0], planner.home_qpos)
    np.testing.assert_allclose(plan.q_transfer[1], TRANSFER_QPOS)
    np.testing.assert_allclose(plan.q_transfer[2], plan.q[0])
    assert plan.q[0, 6] == pytest.approx(TRANSFER_QPOS[6])
    assert planner.reachable(target, approach)


def test_the_planner_knows_the_arm_and_the_table_only(planner, tmp_path):
    """No object geom in its model; scenes built with different objects get the same plans for the
    same picture (and without one), the same as a planner built from the config alone."""
    names = {planner.model.geom(g).name for g in range(planner.model.ngeom)}
    assert "table" in names and not any(n.startswith("object") for n in names)
    assert "depth_camera" not in {planner.model.camera(c).name for c in range(planner.model.ncam)}
    box = build_scene(trimesh.creation.box(extents=(0.08, 0.16, 0.20)), "box", {"collision": {"method": "hull"}})
    ball = build_scene(trimesh.creation.icosphere(radius=0.03), "ball", {"collision": {"method": "hull"}})
    fresh = TouchPlanner(box.config)
    picture = _box_picture()
    inside = ([0.66, 0.0, 0.1], [1.0, 0.0, 0.0])  # the start inside the true box
    cases = [FACE, inside, ([0.62, 0.0, 0.2], [0.0, 0.0, -1.0]), ([1.6, 0.0, 0.1], [1.0, 0.0, 0.0])]
    for pic in (None, picture):
        plans = [[p.plan(t, a, pic) for t, a in cases] for p in (box.planner, ball.planner, fresh)]
        for other in plans[1:]:
            for a, b in zip(plans[0], other):
                assert (a.ok, a.reason) == (b.ok, b.reason)
                if a.ok:
                    np.testing.assert_array_equal(a.q, b.q)
        assert [box.reachable(t, a, pic) for t, a in cases] == [ball.reachable(t, a, pic) for t, a in cases]
    # blind to the true object: a start inside it is planned without a picture, not with one
    assert box.reachable(*inside) and not box.reachable(*inside, picture)


def test_the_finger_must_start_clear_of_the_picture(planner):
    target, approach = FACE
    start = np.asarray(target) - 0.05 * np.asarray(approach)
    r = planner.finger_radius_m
    assert planner.plan(target, approach, RobotPicture(np.zeros((0, 3)))).ok  # an empty picture: as None
    # a point beside the tip, just outside the radius plus the margin, then just inside it
    margin = planner.config["touch"]["finger_margin_m"]
    assert planner.plan(target, approach, RobotPicture(start[None] + [0, 0, r + margin + 1e-3])).ok
    plan = planner.plan(target, approach, RobotPicture(start[None] + [0, 0, r + margin - 1e-3]))
    assert not plan.ok and "finger would start" in plan.reason and "observed point" in plan.reason
    # a point by the rod, 10 cm behind the tip
    plan = planner.plan(target, approach, RobotPicture(start[None] - [0.10, 0, -r]))
    assert not plan.ok and "100 mm behind the tip" in plan.reason
    # an occupied voxel the rod's cross section reaches into, and one beside it
    vox = 0.01
    assert not planner.plan(target, approach, RobotPicture(np.zeros((0, 3)), start[None] - [0.05, 0, 0.01], vox)).ok
    assert planner.plan(target, approach, RobotPicture(np.zeros((0, 3)), start[None] - [0.05, 0, 0.02], vox)).ok
    # the box itself: the face is touched, a start inside the box is not planned
    assert planner.plan(target, approach, _box_picture()).ok
    assert not planner.plan([0.66, 0.0, 0.1], [1.0, 0.0, 0.0], _box_picture(points=False)).ok


def test_arm_links_keep_clear_of_the_picture_on_the_line(planner):
    """A picture point where the wrist passes on the line (not the finger) makes the touch unreachable."""
    target, approach = FACE
    plan = planner.plan(target, approach)
    m, d = planner.model, mujoco.MjData(planner.model)
    d.qpos[:] = plan.q[len(plan.q) // 4]  # a waypoint before the target
    mujoco.mj_kinematics(m, d)
    wrist = d.xpos[m.body(planner.arm.prefix + "Bracelet_Link").id].copy()
    blocked = planner.plan(target, approach, RobotPicture(wrist[None]))
    assert not blocked.ok and "arm link" in blocked.reason and "before the target" in blocked.reason, blocked.reason
    assert "observed point" in blocked.reason
    # far from every link: no change
    far = planner.plan(target, approach, RobotPicture(np.array([[1.0, 0.5, 0.05]])))
    assert far.ok
    np.testing.assert_array_equal(far.q, plan.q)


def test_the_transfer_keeps_clear_of_the_picture(planner):
    """Something observed where the arm passes on its way from home makes every touch unreachable."""
    m, d = planner.model, mujoco.MjData(planner.model)
    d.qpos[:] = np.asarray(TRANSFER_QPOS)
    mujoco.mj_kinematics(m, d)
    tip = d.site_xpos[planner.model.site(planner.arm.tip_site).id].copy()
    picture = RobotPicture(tip[None])  # where the finger's tip passes
    plan = planner.plan(*FACE, picture)
    assert not plan.ok and "on the transfer from home to the transfer posture" in plan.reason, plan.reason
    assert "finger" in plan.reason


def test_picture_from_a_grid():
    frame = NormFrame(centre_m=[0.6, 0.0, 0.1], scale=10.0)  # 1 normalised unit = 10 cm
    grid = np.zeros((4, 4, 4), bool)
    grid[3, 0, 1] = True  # x: the last cell, y: the first, z: the second
    pic = RobotPicture.from_grid(np.zeros((0, 3)), grid, frame, bounds=1.0)
    assert pic.voxel_m == pytest.approx(0.05)  # 2 units / 4 cells / 10 per metre
    np.testing.assert_allclose(pic.occupied_m, [[0.6 + 0.075, -0.075, 0.1 - 0.025]])
    assert RobotPicture.from_grid(np.ones((2, 3)), np.zeros((4, 4, 4), bool), frame, 1.0).occupied_m is None
    with pytest.raises(ValueError, match="occupied"):
        RobotPicture.from_grid(np.zeros((0, 3)), np.zeros((4, 4)), frame, 1.0)
    with pytest.raises(ValueError, match="voxel_m"):
        RobotPicture(np.zeros((0, 3)), np.zeros((1, 3)), 0.0)


def _shortcut_and_full_plan(planner, cases, monkeypatch):
    """planner.plan of each (target, approach) with the IK-free shortcut, then with it switched off."""
    quick = [planner.plan(t, a) for t, a in cases]
    calls = []
    monkeypatch.setattr(TouchPlanner, "_start_unreachable", lambda self, start, direction: calls.append(start) and None)
    full = [planner.plan(t, a) for t, a in cases]
    monkeypatch.undo()
    assert len(calls) == len(cases)
    return quick, full


def test_a_finger_in_the_table_is_unreachable_without_ik(planner, monkeypatch):
    """The shortcut answers what the full plan answers (unreachable) for starts inside the table box
    and for starts above it whose finger, pointing up, would reach into it; it stays out of the way
    for a start just above the table top."""
    lo, hi = BOX_LO, BOX_HI
    centre = (lo + hi) / 2
    # targets low on the box, approached upwards: start = target - 5 cm * approach lies in the table
    inside = [([lo[0], 0.0, 0.01], [1.0, 0.0, 1.0]), ([lo[0], 0.03, 0.02], [0.3, 0.2, 1.0]),
              ([hi[0], 0.0, 0.01], [-1.0, 0.0, 1.0]), ([centre[0], lo[1], 0.015], [0.0, 1.0, 0.8]),
              ([centre[0], hi[1], 0.01], [0.2, -1.0, 1.0]), ([centre[0], 0.0, 0.01], [0.0, 0.0, 1.0])]
    # starts 1-3 cm above the table, the finger steeply up: its rod behind the tip lies in the table
    rod = [([lo[0], 0.0, 0.06], [0.3, 0.0, 1.0]), ([hi[0], 0.02, 0.07], [-0.5, 0.0, 1.0]),
           ([centre[0], lo[1], 0.05], [0.0, 1.0, 0.6])]
    quick, full = _shortcut_and_full_plan(planner, inside + rod, monkeypatch)
    assert all(not p.ok and "start pose is" in p.reason and "inside the table" in p.reason
               for p in quick[:len(inside)]), [p.reason for p in quick]
    assert all(not p.ok and "behind the tip" in p.reason for p in quick[len(inside):]), [p.reason for p in quick]
    assert not any(p.ok for p in full), [p.reason for p in full]  # the IK path says unreachable too
    tol, ang = planner.ik.position_tolerance_m, planner.ik.angle_tolerance_rad
    down, side = np.array([0.0, 0.0, -1.0]), np.array([1.0, 0.0, 0.0])
    # a start 1 mm above the top, or only the IK tolerance deep, is left to the plan
    assert planner._finger_in_table(np.array([0.5, 0.0, 0.001]), side, tol, ang) is None
    assert planner._finger_in_table(np.array([0.5, 0.0, -0.0015]), side, tol, ang) is None
    depth, behind = planner._finger_in_table(np.array([0.5, 0.0, -0.01]), side, tol, ang)
    assert depth == pytest.approx(0.01) and behind == 0.0
    assert planner._finger_in_table(np.array([3.0, 0.0, -0.01]), side, tol, ang) is None  # beside it
    assert planner._finger_in_table(np.array([0.5, 0.0, 0.02]), down, tol, ang) is None  # rod above
    # 2 cm above the top, 45 degrees up: the rod is in the table from 31 mm behind the tip on
    depth, behind = planner._finger_in_table(np.array([0.5, 0.0, 0.02]), np.array([1.0, 0.0, 1.0]) / np.sqrt(2.0),
                                             tol, ang)
    assert 0.03 < behind < 0.05 and depth > tol + behind * ang + 1e-3
    # a reachable touch is planned as before
    assert planner.plan([lo[0], 0.0, 0.1], [1.0, 0.0, 0.0]).ok


def test_a_wrist_beyond_reach_is_unreachable_without_ik(planner, monkeypatch):
    """Starts on the far side of the object, the finger pointing back at the robot (or far out and
    high), put the wrist beyond what the arm reaches: the shortcut and the full plan agree."""
    lo, hi = BOX_LO, BOX_HI
    far = [([hi[0], 0.0, 0.1], [-1.0, 0.0, 0.0]), ([hi[0], hi[1], 0.15], [-1.0, -1.0, 0.0]),
           ([1.0, 0.0, 0.3], [0.0, 0.0, -1.0]), ([hi[0], lo[1], 0.05], [-1.0, 0.3, -0.2])]
    quick, full = _shortcut_and_full_plan(planner, far, monkeypatch)
    assert all(not p.ok and "beyond its reach" in p.reason for p in quick), [p.reason for p in quick]
    assert not any(p.ok for p in full), [p.reason for p in full]
    assert all("no IK solution" in p.reason for p in full), [p.reason for p in full]
    # a reachable start is left to the plan and planned
    reach = wrist_reach(planner.model, planner.arm, planner.ik)
    start = np.array([lo[0] - 0.05, 0.0, 0.1])
    assert reach.excess_m(start, np.array([1.0, 0.0, 0.0]), 1e-3, 0.02) < 0
    assert planner.plan([lo[0], 0.0, 0.1], [1.0, 0.0, 0.0]).ok


def test_the_wrist_reach_bounds_every_posture(planner):
    """WristReach holds at random joint configurations: the wrist centre (joint 6's anchor) within
    radius_m of centre_m, and behind_tip_m behind the tip on the tool axis (within offset_m); the
    bound is tight to a few millimetres (the arm stretched out)."""
    reach = wrist_reach(planner.model, planner.arm, planner.ik)
    assert reach is not None and 0.7 < reach.radius_m < 0.8 and 0.3 < reach.behind_tip_m < 0.4
    m = planner.model
    data = mujoco.MjData(m)
    j6, site = m.joint(planner.arm.joints[5]).id, m.site(planner.arm.tip_site).id
    lo = np.where(m.jnt_limited, m.jnt_range[:, 0], -np.pi)
    hi = np.where(m.jnt_limited, m.jnt_range[:, 1], np.pi)
    rng = np.random.default_rng(0)
    gap, off = [], []
    for _ in range(3000):
        data.qpos[:] = rng.uniform(lo, hi)
        mujoco.mj_kinematics(m, data)
        wrist, tip = data.xanchor[j6], data.site_xpos[site]
        axis = data.site_xmat[site].reshape(3, 3) @ planner.ik.axis
        gap.append(reach.radius_m - np.linalg.norm(wrist - reach.centre_m))
        off.append(np.linalg.norm(wrist - (tip - reach.behind_tip_m * axis)))
        assert reach.excess_m(tip, axis, 0.0, 0.0) <= 0.0  # a pose the arm takes is never "beyond reach"
    assert min(gap) >= 0 and min(gap) < 0.02
    assert max(off) <= reach.offset_m + 1e-9
