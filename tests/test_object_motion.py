"""Objects a touch can move (sim.object.free) and how the robot notices (actvh.episode.object_motion)."""

import csv
import json

import numpy as np
import pytest
import trimesh

from actvh import igr
from actvh.episode.run import episode_settings, run_episode
from actvh.episode.object_motion import (ObjectFrame, PosedPlanner, check_settings, cloud_normals, displacement_mm,
                                         register, register_checked)
from actvh.sim import build_scene
from conftest import TINY_BOX, TINY_BOX_IGR, TINY_SIM

pytestmark = pytest.mark.usefixtures("one_torch_thread")
LIGHT = {**TINY_SIM, "object": {"free": True, "density_kg_m3": 100.0}}  # a 48 g box: a side touch pushes it
SIDE = np.array([0.89, 0.0, -0.45])  # from the robot's side, a little downwards (reachable, see _side_touch)
SETTINGS = igr.CompletionSettings.from_config(
    {**TINY_BOX_IGR, "completion": {"steps": 40, "steps_after_touch": 20, "sample_every": 10, "points_per_step": 128}})


@pytest.fixture(scope="module")
def light_scene(tmp_path_factory):
    return build_scene(trimesh.creation.box(extents=TINY_BOX), "tiny_box", LIGHT,
                       cache_dir=tmp_path_factory.mktemp("sim"))


def _side_touch(scene, seed=0):
    lo, _ = scene.object_mesh_world.bounds
    return scene.touch(np.array([lo[0], 0.0, 0.08]), SIDE, seed=seed)


def test_register_recovers_a_known_motion():
    rng = np.random.default_rng(0)
    box = trimesh.creation.box(extents=(0.06, 0.08, 0.10))
    pts, _ = trimesh.sample.sample_surface(box, 3000, seed=1)
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = _yaw(4.0), [0.006, -0.003, 0.0]
    moved = pts @ T[:3, :3].T + T[:3, 3] + rng.normal(0, 1e-4, pts.shape)
    reg = register(pts, moved, max_distance_m=0.02)
    assert displacement_mm(reg.transform, T, pts) < 0.5  # recovered to half a millimetre
    assert displacement_mm(np.eye(4), T, pts) > 5
    assert reg.fitness > 0.99
    plane = register(pts, moved, max_distance_m=0.02, method="point_to_plane")
    assert displacement_mm(plane.transform, T, pts) < 0.5 and plane.iterations <= reg.iterations
    with pytest.raises(ValueError, match="at least 3 points"):
        register(pts[:2], moved)
    with pytest.raises(ValueError, match="method 'nope'"):
        register(pts, moved, method="nope")
    kw = {"max_distance_m": 0.02, "iterations": 40}
    assert np.array_equal(register_checked(pts, moved, None, method="point_to_point", **kw).transform, reg.transform)
    assert np.array_equal(register_checked(pts, moved, None, method="point_to_plane", **kw).transform, plane.transform)


def test_a_plane_registration_that_fits_worse_falls_back_to_point_to_point(monkeypatch):
    import actvh.episode.object_motion as om

    good = om.Registration(np.eye(4), 0.001, 1.0, 5)
    ran_off = om.Registration(np.diag([1.0, 1.0, 1.0, 1.0]) + np.eye(4, k=3), 0.006, 0.0, 40)  # matched nothing
    monkeypatch.setattr(om, "register", lambda *a, method, **kw: good if method == "point_to_point" else ran_off)
    assert om.register_checked(None, None, None, method="point_to_plane", max_distance_m=0.01, iterations=40) is good


def test_cloud_normals_are_the_faces_normals_on_a_box():
    box = trimesh.creation.box(extents=(0.1, 0.1, 0.1))
    pts, face = trimesh.sample.sample_surface(box, 4000, seed=0)
    n = cloud_normals(pts)
    true = box.face_normals[face]
    inside = np.abs(pts).max(axis=1) - np.sort(np.abs(pts), axis=1)[:, 1] > 0.01  # away from the edges
    assert np.median(np.abs(np.einsum("ij,ij->i", n[inside], true[inside]))) > 0.999


def _yaw(deg):
    a = np.radians(deg)
    return np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])


def test_a_touch_pushes_a_free_object_and_the_second_look_sees_it(light_scene):
    """A side touch moves the light free box (the simulator's shift and its mesh agree); the robot's second
    look registers the move within 2 mm of the truth, and a look without a touch sees nothing."""
    scene = light_scene
    scene.reset_object()
    before = scene.object_mesh_world.vertices.copy()
    first = scene.capture(seed=0)
    frame = ObjectFrame(first.points_m, check_settings({"handling": "reregister"}))
    assert frame.look(scene.capture(seed=1).points_m)["moved"] is False
    res = _side_touch(scene)
    assert res.outcome == "contact"
    shift = res.extras["object_shift_mm"]
    assert shift > 2.0
    assert np.linalg.norm(scene.object_mesh_world.vertices - before, axis=1).mean() * 1000 == pytest.approx(shift)
    look = frame.look(scene.capture(seed=2).points_m)
    assert look["moved"] and look["action"] == "reregistered"
    assert displacement_mm(scene.object_pose(), frame.pose, first.points_m) < 2.0
    scene.reset_object()
    assert np.allclose(scene.object_mesh_world.vertices, before, atol=1e-9)


def test_a_welded_object_stays_and_keeps_the_arm_only_model(tiny_box_scene):
    scene = tiny_box_scene
    assert not scene.free and scene.model.nq == 7
    lo, _ = scene.object_mesh_world.bounds
    res = scene.touch(np.array([lo[0], 0.0, 0.08]), SIDE, seed=0)
    assert res.outcome == "contact" and "object_shift_mm" not in res.extras
    assert np.allclose(scene.object_pose(), np.eye(4))


def test_the_force_builds_slower_against_a_free_object_than_a_welded_one(light_scene, tiny_box_scene):
    """The same side touch: the alarm's CUSUM rose for longer, with smaller torques, on the light free box
    (it yields) than on the welded one (the robot's own reading, extras alarm_rise_s)."""
    light_scene.reset_object()
    free = _side_touch(light_scene)
    lo, _ = tiny_box_scene.object_mesh_world.bounds
    welded = tiny_box_scene.touch(np.array([lo[0], 0.0, 0.08]), SIDE, seed=0)
    assert free.outcome == welded.outcome == "contact"
    assert free.extras["alarm_rise_s"] > 2 * welded.extras["alarm_rise_s"] > 0
    assert free.extras["max_deviation_nm"] < welded.extras["max_deviation_nm"]
    light_scene.reset_object()


def test_the_posed_planner_moves_the_request_and_the_picture(light_scene):
    from actvh.sim.planning import RobotPicture

    pose = np.eye(4)
    pose[:3, :3], pose[:3, 3] = _yaw(10.0), [0.01, 0.02, 0.0]
    planner = PosedPlanner(light_scene.planner, pose)
    picture = RobotPicture(np.array([[0.6, 0.0, 0.05], [0.62, 0.01, 0.06]]))
    t, a = planner.world_request([0.6, 0.0, 0.05], [1.0, 0.0, 0.0])
    assert np.allclose(t, pose[:3, :3] @ [0.6, 0.0, 0.05] + pose[:3, 3]) and np.allclose(a, _yaw(10.0)[:, 0])
    assert np.allclose(planner.frame0_point(t), [0.6, 0.0, 0.05])  # and back into frame 0
    assert np.allclose(planner.frame0_direction(a), [1, 0, 0])
    world = planner.world_picture(picture)
    assert world is planner.world_picture(picture)  # one moved picture per decision: the plans are shared
    assert np.allclose(world.points_m[0], t)
    assert planner.config is light_scene.planner.config


def test_check_settings_names_a_bad_key_or_handling():
    with pytest.raises(ValueError, match="episodes.object_motion: unknown setting"):
        check_settings({"handle": "stop"})
    with pytest.raises(ValueError, match="episodes.object_motion.handling: 'undo'"):
        episode_settings({"object_motion": {"handling": "undo"}})
    with pytest.raises(ValueError, match="episodes.object_motion.icp: 'plane'"):
        check_settings({"icp": "plane"})


@pytest.fixture(scope="module")
def tiny_model(tiny_box_model_path):
    return igr.load_model(tiny_box_model_path, TINY_BOX_IGR)


class _Side:
    """A policy that always proposes the side touch (so the light box is pushed on the first touch)."""

    name, params, uses_ground_truth, needs_variance, last_info = "side", {}, False, False, {}

    def propose(self, state, rng):
        from actvh.policies.base import TouchCandidate

        lo = state.points_m[~state.touch_mask].min(axis=0)  # the camera cloud's near side, in frame 0
        return [TouchCandidate(np.array([lo[0] + 0.002, 0.0, 0.08]), SIDE, 1.0)]


@pytest.mark.parametrize("handling", ["ignore", "stop", "reregister"])
def test_an_episode_with_a_free_object_records_and_handles_the_move(tiny_model, light_scene, tmp_path, monkeypatch,
                                                                     handling):
    import actvh.episode.run as episode

    monkeypatch.setattr(episode, "make_policy", lambda *a, **k: _Side())
    out = tmp_path / handling
    info = run_episode(light_scene, tiny_model, "side", out, run="tiny_box", rep=0, touches=2,
                       completion_settings=SETTINGS,
                       settings={"resolution": 24, "object_motion": {"handling": handling}})
    motion = info["object_motion"]
    assert motion["handling"] == handling and motion["free_object"]
    assert 1 in motion["moved_after"] and 1 in motion["seen_moving_after"]  # the first touch pushed it, seen
    first = info["steps"][0]["object_motion"]
    assert first["true_shift_mm"] > 2.0 and first["moved"]
    record = json.loads((out / "episode.json").read_text())
    assert record["object_motion"]["moved_after"] == motion["moved_after"]
    # where the finger truly met the object at the second touch, in the episode's frame (touches.csv)
    row = next(r for r in csv.DictReader(open(out / "touches.csv")) if r["k"] == "1" and r["outcome"] == "contact") \
        if handling != "stop" else None
    off_mm = None if row is None else abs(trimesh.proximity.signed_distance(
        trimesh.load(out / "object_world.ply", force="mesh"),
        np.array([[float(row[f"true_{a}_m"]) for a in "xyz"]]))[0]) * 1000
    if handling == "stop":
        assert info["status"] == "object_moved" and info["steps"][1]["outcome"] == "stopped"
        assert info["contacts"] == 1
    elif handling == "reregister":
        assert info["steps"][1]["outcome"] == "contact"
        assert motion["final_estimate_error_mm"] < 3.0  # the estimate follows the pushes
        # moved back by the estimate, it lies on the object as it stood at the first look (frame 0)
        assert off_mm < 2.5
    else:
        assert info["steps"][1]["object_motion"]["action"] == "none"
        assert off_mm > 4.0  # kept where it was met: off the first look's object by about the push


def test_a_lost_object_counts_as_moved_and_stops_a_reregistering_episode():
    pts = trimesh.sample.sample_surface(trimesh.creation.box(extents=(0.06, 0.08, 0.10)), 500, seed=0)[0]
    frame = ObjectFrame(pts, check_settings({"handling": "reregister"}))
    far = frame.look(pts + [0.2, 0.0, 0.0])  # rolled 20 cm away: nothing within the ICP's reach
    assert far["lost"] and far["moved"] and far["action"] == "stopped" and frame.stopped
    assert np.allclose(frame.pose, np.eye(4))
    gone = ObjectFrame(pts, check_settings({"handling": "ignore"})).look(np.zeros((0, 3)))
    assert gone["lost"] and gone["moved"] and gone["action"] == "none"


def test_a_registration_that_does_not_fit_counts_as_lost():
    """max_rmse_mm: an object that turned over matches the first cloud only loosely (pairs 5 mm apart on
    average): lost, not re-registered."""
    pts = trimesh.sample.sample_surface(trimesh.creation.box(extents=(0.06, 0.08, 0.10)), 500, seed=0)[0]
    noisy = pts + np.random.default_rng(3).normal(0.0, 0.005, pts.shape)
    frame = ObjectFrame(pts, check_settings({"handling": "reregister", "max_rmse_mm": 2.5}))
    look = frame.look(noisy)
    assert look["rmse_mm"] > 2.5 and look["lost"] and look["action"] == "stopped"
    loose = ObjectFrame(pts, check_settings({"handling": "reregister", "max_rmse_mm": 50.0})).look(noisy)
    assert not loose["lost"]
