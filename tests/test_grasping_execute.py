"""Executing planned grasps with the Kinova Gen3 and the Robotiq 2F-85 in MuJoCo."""

import pytest
import trimesh

from actvh.grasping.execute import ExecutionSettings, GraspScene, execute_grasp, robotiq85_xml
from actvh.grasping.planner import PlannerSettings, plan_grasps

FAST = PlannerSettings(n_points=150, max_evaluated=40, cloud_points=800)
HULL = ExecutionSettings(collision="hull")


def _box(extents, xy=(0.55, 0.0)):
    m = trimesh.creation.box(extents)
    m.apply_translation([xy[0], xy[1], extents[2] / 2])
    return m


@pytest.fixture(scope="module")
def box():
    return _box((0.05, 0.07, 0.12))


@pytest.fixture(scope="module")
def box_scene(box):
    return GraspScene(box, HULL, name="box")


def test_gripper_comes_from_robosuite_with_radian_joint_ranges(box_scene):
    assert robotiq85_xml().name == "robotiq_gripper_85.xml"
    m = box_scene.model
    assert m.jnt_range[m.joint("grip/finger_joint").id][1] == pytest.approx(0.8)
    # mass from the density and the volume: 0.05 * 0.07 * 0.12 m^3 * 500 kg/m^3 = 0.21 kg
    assert box_scene.object_mass_kg == pytest.approx(0.21, rel=1e-3)


def test_grasp_planned_on_the_true_box_succeeds(box, box_scene):
    grasps = plan_grasps(box, FAST, seed=0)
    out = execute_grasp(box_scene, grasps, seed=0)
    assert out.success, out
    assert out.reason == "success"
    assert out.lift_height_m > 0.5 * HULL.lift_m
    assert out.quality == grasps[out.grasp_index].quality > 0
    # the wrist really turned with the object in the hand: it ends near the lifted height
    assert any(note.startswith("rotated") for note in out.log)


def test_grasp_planned_on_a_much_wider_mesh_fails_or_is_flagged():
    true_box = _box((0.04, 0.04, 0.025))
    scene = GraspScene(true_box, HULL, name="small box")
    # wider than the stroke in every direction a pad can reach: the planner flags it
    flagged = execute_grasp(scene, plan_grasps(_box((0.12, 0.15, 0.10)), FAST, seed=0))
    assert not flagged.success and flagged.reason == "no_grasp"
    # wider and taller: grasps exist on the mesh but close where the small box is not
    grasps = plan_grasps(_box((0.07, 0.07, 0.15)), FAST, seed=0)
    assert grasps
    out = execute_grasp(scene, grasps, seed=0)
    assert not out.success
    assert out.reason in ("not_lifted", "dropped_lift", "dropped_rotation")
    assert out.lift_height_m < 0.02


def test_object_out_of_reach_is_unreachable():
    far = _box((0.05, 0.05, 0.08), xy=(1.12, 0.55))  # on the table's far corner, about 1.25 m away
    scene = GraspScene(far, HULL, name="far box")
    out = execute_grasp(scene, plan_grasps(far, FAST, seed=0)[:3])
    assert not out.success and out.reason == "unreachable"


def test_bad_input_is_named():
    with pytest.raises(ValueError, match="unknown keys"):
        ExecutionSettings.from_config({"lift": 0.1})
    with pytest.raises(ValueError, match="collision"):
        ExecutionSettings.from_config({"collision": "exact"})
    sunk = trimesh.creation.box((0.05, 0.05, 0.05))
    with pytest.raises(ValueError, match="below the table"):
        GraspScene(sunk, HULL, name="sunk")
