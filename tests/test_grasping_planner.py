"""Antipodal grasp planning for the Robotiq 2F-85 on meshes."""

import numpy as np
import pytest
import trimesh

from actvh.grasping.gripper import angle_for_gap, finger_geometry
from actvh.grasping.planner import PlannerSettings, gripper_boxes, pad_forward_m, plan_grasps

FAST = PlannerSettings(n_points=150, max_evaluated=40, cloud_points=800)


def _on_table(mesh, xy=(0.55, 0.0)):
    mesh = mesh.copy()
    mesh.apply_translation([xy[0], xy[1], -mesh.bounds[0, 2]])
    return mesh


@pytest.fixture(scope="module")
def box():
    return _on_table(trimesh.creation.box((0.05, 0.07, 0.12)))


@pytest.fixture(scope="module")
def box_grasps(box):
    return plan_grasps(box, FAST, seed=0)


def test_box_grasps_are_sensible(box, box_grasps):
    assert len(box_grasps) > 5
    q = [g.quality for g in box_grasps]
    assert q == sorted(q, reverse=True) and q[-1] > 0
    for g in box_grasps[:10]:
        R = g.rotation
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-9)
        assert np.linalg.det(R) == pytest.approx(1.0)
        # the jaws close across the 5 cm or the 7 cm side (12 cm is wider than the stroke)
        widths = {0.05: abs(g.axis[0]), 0.07: abs(g.axis[1])}
        side = min(widths, key=lambda w: abs(g.width_m - w))
        assert abs(g.width_m - side) < 0.004 and widths[side] > 0.95
        assert g.approach[2] <= FAST.max_approach_up + 1e-9
        # contacts on the box surface, on both sides of the centre along the axis
        d = trimesh.proximity.signed_distance(box, g.contacts)
        assert np.abs(d).max() < 1e-3
        s = (g.contacts - g.centre_m) @ g.axis
        assert s.min() < -0.02 and s.max() > 0.02


@pytest.mark.parametrize("margin", [0.0, 0.01])
def test_hand_stays_above_the_table_and_clear_of_the_mesh(box, margin):
    grasps = plan_grasps(box, PlannerSettings(**{**FAST.__dict__, "preshape_margin_m": margin}), seed=0)
    assert grasps
    corners = np.array([[i, j, k] for i in (0, 1) for j in (0, 1) for k in (0, 1)])
    pts = trimesh.sample.sample_surface(box, 3000, seed=1)[0]
    for g in grasps[:10]:
        # fully open, or pre-shaped to the width plus the margin on each side
        expected = 0.0854 if margin == 0 else min(0.0854, g.width_m + 2 * margin)
        assert g.width_m < g.opening_m == pytest.approx(expected, abs=3e-3)
        boxes = gripper_boxes(0.0, 0.0, g.opening_m)
        c = boxes[:, corners, [0, 1, 2]].reshape(-1, 3) @ g.rotation.T + g.centre_m
        assert c[:, 2].min() > 0.0
        local = (pts - g.centre_m) @ g.rotation
        inside = np.all((local[None] > boxes[:, 0][:, None]) & (local[None] < boxes[:, 1][:, None]), axis=2)
        assert not inside.any()


def test_object_wider_than_the_stroke_everywhere_has_no_grasp():
    big = _on_table(trimesh.creation.box((0.12, 0.15, 0.06)))  # 6 cm only vertically: pad under the table
    assert plan_grasps(big, FAST, seed=0) == []


def test_planning_is_reproducible_and_validates_input(box):
    a = plan_grasps(box, FAST, seed=3)
    b = plan_grasps(box, FAST, seed=3)
    assert len(a) == len(b) and a[0].quality == b[0].quality
    np.testing.assert_allclose(a[0].centre_m, b[0].centre_m)
    with pytest.raises(ValueError, match="non-empty"):
        plan_grasps(trimesh.Trimesh(), FAST)
    with pytest.raises(ValueError, match="unknown keys"):
        PlannerSettings.from_config({"n_pionts": 3})


def test_pads_move_forward_as_the_jaws_close():
    assert pad_forward_m(0.0854) == pytest.approx(0.0, abs=1e-6)
    assert pad_forward_m(0.03) > pad_forward_m(0.06) > pad_forward_m(0.08) > 0


def test_gripper_geometry_from_the_mujoco_model():
    geo = finger_geometry()
    assert geo["gap_m"][0] == pytest.approx(0.0854, abs=5e-4)  # the 85 mm stroke
    assert np.all(np.diff(geo["gap_m"]) < 0) and geo["gap_m"][-1] < 0.002
    assert angle_for_gap(geo["gap_m"][5]) == pytest.approx(geo["angle"][5])
    assert angle_for_gap(0.2) == 0.0 and angle_for_gap(0.0) == pytest.approx(0.8)
    # pre-shaped narrower, the fingertips come closer to the closing axis
    tips_open, tips_half = gripper_boxes()[-2:], gripper_boxes(opening_m=0.04)[-2:]
    assert np.abs(tips_half[:, :, 1]).min() < np.abs(tips_open[:, :, 1]).min() - 0.015
