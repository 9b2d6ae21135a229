"""The simulated benchmark scene (paper section IV-B): table, taped-down object, Kinova Gen3
with a finger, depth camera. Built in code with ``mujoco.MjSpec``.

Layout (world frame, metres, z up, table top at z = 0): the arm base stands on the table at
``sim.robot.base_xy_m`` (origin by default); the object stands at ``sim.object.xy_m``
(0.62 m in front of the robot, +x); the camera is "in front of the robot" as in the paper's
real setup: on the far side of the object, facing the robot, above the table
(``sim.camera.position_m``, default (1.25, 0, 0.45)). So the surface the camera cannot see
faces the robot, which can reach it with the finger.

The object: the real-size mesh is rotated (test-run label, :mod:`actvh.core.rotations`) about its
bounding-box centre, turned by ``sim.object.yaw_deg`` about z, and moved so that its
bounding-box centre is over ``xy_m`` and its lowest point on the table top. It is welded to the
world (taped down). The exact mesh is the visual geometry the camera sees; a cached convex
decomposition (:mod:`actvh.sim.collision`) is what the finger touches.

With ``sim.object.free`` (beyond the paper) the object is a free body instead (``density_kg_m3``,
``friction``; its joint comes after the arm's, which stay the model's first seven): it settles on the
table before anything looks at it (:meth:`Scene.settle`, at most ``settle_s`` simulated seconds), a
touch may push or tip it, and it settles again after every touch. :attr:`Scene.object_mesh_world`
and :attr:`Scene.transform` always give its current pose; :meth:`Scene.object_pose` its motion since
it settled first.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np
import trimesh

from ..data.dataset import size_problem, split_run
from ..core.rotations import rotation_matrix
from . import camera as cam
from .collision import load_or_compute
from .config import resolve_sim_config
from .planning import TouchPlanner
from .robot import ARM_DOF, CONAFFINITY_ENV, CONTYPE_OBJECT, GROUP_COLLISION, ArmIK, ArmInfo
from .touch import execute_touch
from .world import TABLE, add_arm, new_spec

OBJECT_VISUAL = "object_visual"
OBJECT_JOINT = "object_free"
#: A free object counts as at rest below this speed, m/s (and this angular speed, rad/s).
REST_SPEED_M_S, REST_SPEED_RAD_S = 1e-3, 1e-2
CAMERA = "depth_camera"


def placement_transform(mesh_m: trimesh.Trimesh, rotation: str, xy_m, yaw_deg: float = 0.0) -> np.ndarray:
    """(4, 4) world-from-mesh transform: rotate about the bounding-box centre, yaw about z, put
    the bounding-box centre over ``xy_m`` and the lowest point at z = 0."""
    R = rotation_matrix(rotation)
    yaw = np.radians(yaw_deg)
    Rz = np.array([[np.cos(yaw), -np.sin(yaw), 0], [np.sin(yaw), np.cos(yaw), 0], [0, 0, 1]])
    R = Rz @ R
    centre = mesh_m.bounds.mean(axis=0)
    rotated = (np.asarray(mesh_m.vertices) - centre) @ R.T
    lo, hi = rotated.min(axis=0), rotated.max(axis=0)
    offset = np.array([xy_m[0] - (lo[0] + hi[0]) / 2, xy_m[1] - (lo[1] + hi[1]) / 2, -lo[2]])
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = offset - R @ centre
    return T


def _quat_from_matrix(R: np.ndarray) -> np.ndarray:
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.asarray(R, float).ravel())
    return q


@dataclass
class Scene:
    """A built scene. Create with :func:`build_scene`.

    Attributes:
        name: object name; rotation: its rotation label.
        model, data: the compiled MuJoCo model and its state.
        arm: names of the arm elements (:class:`actvh.sim.robot.ArmInfo`).
        ik: the finger-tip inverse kinematics (:class:`actvh.sim.robot.ArmIK`).
        object_mesh_world: the true object as placed (world frame, metres).
        transform: (4, 4) world-from-mesh transform of the object.
        config: the resolved ``sim`` block.
        intrinsics: camera intrinsics; camera_position_m (3,), camera_rotation (3, 3) MuJoCo
            camera axes as columns; look_at_m (3,).
        collision_info: the decomposition's ``collision.json`` (+ ``cached``).
        build_seconds: wall time of :func:`build_scene`.

    Helpers that capture and touch build once per scene (the renderer, scratch MuJoCo data, id
    sets) are kept in the scene's own cache: :meth:`cached`.
    """

    name: str
    rotation: str
    model: mujoco.MjModel
    data: mujoco.MjData
    arm: ArmInfo
    ik: ArmIK
    object_mesh_world: trimesh.Trimesh
    transform: np.ndarray
    config: dict
    intrinsics: cam.Intrinsics
    camera_position_m: np.ndarray
    camera_rotation: np.ndarray
    look_at_m: np.ndarray
    collision_info: dict
    build_seconds: float = 0.0
    _cache: dict = field(default_factory=dict, repr=False)
    # a free object: its body pose, transform and mesh as placed (before settling), its body pose once settled
    _placed_body: np.ndarray = field(default_factory=lambda: np.eye(4), repr=False)
    _placed_transform: np.ndarray | None = field(default=None, repr=False)
    _placed_mesh: trimesh.Trimesh | None = field(default=None, repr=False)
    _settled_body: np.ndarray = field(default_factory=lambda: np.eye(4), repr=False)
    _settled_qpos: np.ndarray | None = field(default=None, repr=False)

    def cached(self, key: str, factory):
        """The scene's helper ``key``, made by ``factory()`` on first use and kept for the scene's life.

        For what depends on the scene alone (its model, arm and object), never on a touch's request.
        """
        if key not in self._cache:
            self._cache[key] = factory()
        return self._cache[key]

    # ids used by capture and touch
    @property
    def object_geom(self) -> int:
        return self.model.geom(OBJECT_VISUAL).id

    @property
    def free(self) -> bool:
        """Whether the object is a free body (``sim.object.free``) rather than welded to the world."""
        return bool(self.config["object"]["free"])

    def set_arm(self, q) -> None:
        """Put the arm at joints ``q`` (7,) rad, at rest, and update the kinematics (a free object keeps
        its pose and is put at rest)."""
        pose = self._object_qpos()
        mujoco.mj_resetData(self.model, self.data)  # also time = 0, no warm start left over
        self.data.qpos[:ARM_DOF] = q
        if pose is not None:
            self.data.qpos[self._object_adr():self._object_adr() + 7] = pose
        mujoco.mj_forward(self.model, self.data)

    def _object_adr(self) -> int:
        return int(self.model.jnt_qposadr[self.model.joint(OBJECT_JOINT).id])

    def _object_qpos(self) -> np.ndarray | None:
        """The free object's joint position (position and quaternion, (7,)), or None when it is welded."""
        if not self.free:
            return None
        return self.data.qpos[self._object_adr():self._object_adr() + 7].copy()

    def object_pose(self) -> np.ndarray:
        """(4, 4) the object's motion since it first settled: current world from first-settled world
        (the identity for a welded object). For the simulator and for scoring only: a decision must not read it."""
        if not self.free:
            return np.eye(4)
        return _body_pose(self.model, self.data) @ np.linalg.inv(self._settled_body)

    def reset_object(self) -> None:
        """Put a free object back where it first came to rest (an episode starts from there; nothing for a
        welded one)."""
        if self.free:
            self.set_arm(self.arm.home_qpos)
            self.data.qpos[self._object_adr():self._object_adr() + 7] = self._settled_qpos
            mujoco.mj_forward(self.model, self.data)
            self._sync_mesh()

    def _sync_mesh(self) -> None:
        """:attr:`object_mesh_world` and :attr:`transform` from the free body's current pose."""
        motion = _body_pose(self.model, self.data) @ np.linalg.inv(self._placed_body)
        self.transform = motion @ self._placed_transform
        self.object_mesh_world = self._placed_mesh.copy()
        self.object_mesh_world.apply_transform(motion)

    def settle(self) -> float:
        """Let a free object come to rest on the table with the arm held at home: at most
        ``sim.object.settle_s`` simulated seconds, stopping once it is slower than
        :data:`REST_SPEED_M_S` / :data:`REST_SPEED_RAD_S` (after 0.05 s). Updates
        :attr:`object_mesh_world` and :attr:`transform`; returns the simulated seconds (0 when welded)."""
        if not self.free:
            return 0.0
        m, d = self.model, self.data
        self.set_arm(self.arm.home_qpos)
        home = np.asarray(self.arm.home_qpos, float)
        dof = int(m.jnt_dofadr[m.joint(OBJECT_JOINT).id])
        limit, t = float(self.config["object"]["settle_s"]), 0.0
        while t < limit:
            mujoco.mj_step(m, d)
            d.qpos[:ARM_DOF], d.qvel[:ARM_DOF] = home, 0.0  # the arm held at home
            t += float(m.opt.timestep)
            v = d.qvel[dof:dof + 6]
            if t >= 0.05 and np.linalg.norm(v[:3]) < REST_SPEED_M_S and np.linalg.norm(v[3:]) < REST_SPEED_RAD_S:
                break
        self.set_arm(self.arm.home_qpos)  # at rest where it came to lie
        self._sync_mesh()
        return t

    def capture(self, seed: int = 0) -> cam.CameraCloud:
        """Render the depth camera with the arm at home and return the object's cloud.

        Args:
            seed: seeds the depth noise (``sim.noise.enabled``) and the segmentation errors (``sim.segmentation``).

        Returns:
            :class:`actvh.sim.camera.CameraCloud` (world frame, metres).
        """
        t0 = time.perf_counter()
        c = self.config["camera"]
        self.set_arm(self.arm.home_qpos)
        bbox = self.object_mesh_world.bounds
        noise, seg = self.config["noise"], self.config["segmentation"]
        if cam.imperfections_on(noise, seg):
            if c["render"] == "egl":
                raise ValueError("sim.noise.flying_pixels and sim.segmentation need sim.camera.render: raycast "
                                 "(the egl renderer gives no background depth to mix or leak)")
            win = cam.raycast_window(self.model, self.data, self.intrinsics, self.camera_position_m,
                                     self.camera_rotation, bbox, margin_px=2 + int(seg["leak_px"]),
                                     max_depth_m=c["max_depth_m"] + 0.5)
            u, v, z, cos_inc = cam.imperfect_pixels(win, self.object_geom, noise, seg,
                                                    np.random.default_rng([seed, 2]))
        elif c["render"] == "egl":
            u, v, z, cos_inc = cam.egl_depth(self.model, self.data, self.intrinsics, CAMERA,
                                             self.object_geom, self._cache)
        else:
            u, v, z, cos_inc = cam.raycast_depth(self.model, self.data, self.intrinsics,
                                                 self.camera_position_m, self.camera_rotation,
                                                 self.object_geom, bbox, max_depth_m=c["max_depth_m"] + 0.5)
        keep = (z >= c["min_depth_m"]) & (z <= c["max_depth_m"])
        u, v, z, cos_inc = u[keep], v[keep], z[keep], cos_inc[keep]
        if noise["enabled"]:
            rng = np.random.default_rng(seed)
            z, keep = cam.add_depth_noise(z, cos_inc, self.intrinsics, noise, rng)
            u, v, z = u[keep], v[keep], z[keep]
        points = cam.backproject(self.intrinsics, self.camera_position_m, self.camera_rotation, u, v, z)
        raw = len(points)
        points = cam.filter_cloud(points, self.config["cloud"])
        view = self.look_at_m - self.camera_position_m
        return cam.CameraCloud(points_m=points, camera_position_m=self.camera_position_m.copy(),
                               view_direction=view / np.linalg.norm(view), raw_points=raw,
                               seconds=time.perf_counter() - t0)

    @property
    def planner(self):
        """The robot's own :class:`actvh.sim.planning.TouchPlanner` for this scene's ``config``: the
        arm and the table only, never this scene's object (shared by scenes of the same config)."""
        return self.cached("planner", lambda: TouchPlanner.for_config(self.config))

    def touch(self, target_m, approach, seed: int = 0, picture=None):
        """Touch ``target_m`` (3,) world metres moving along the unit ``approach`` (3,).

        See :func:`actvh.sim.touch.execute_touch`: planned by :attr:`planner` against ``picture``
        (a :class:`actvh.sim.planning.RobotPicture`, what the robot knows of the object, or None),
        then simulated from the home pose in this true scene. Never raises for a touch that cannot
        be made (the outcome says why), only for malformed input. A free object then settles again;
        ``extras`` gets ``settle_s`` and ``object_shift_mm``, how far the touch moved it (the mean
        displacement of its mesh's vertices; the simulator's truth, for scoring only).
        """
        before = self.object_pose()
        result = execute_touch(self, target_m, approach, seed=seed, picture=picture)
        if self.free:  # the simulator's truth, for scoring only (extras["object_shift_mm"])
            result.extras["settle_s"] = self.settle()
            result.extras["object_shift_mm"] = _shift_mm(self.object_mesh_world, before, self.object_pose())
        return result

    def reachable(self, target_m, approach, picture=None) -> bool:
        """Whether :attr:`planner` finds a touch at ``target_m`` (3,) m along ``approach`` (3,): the
        transfer from home and the line to the target clear of the table and of ``picture`` (a
        :class:`actvh.sim.planning.RobotPicture` or None); no dynamics, never the true object."""
        return self.planner.reachable(target_m, approach, picture)


def _check_object_mesh(mesh_m, obj_name: str) -> None:
    """Raise ``ValueError`` unless ``mesh_m`` is a non-empty mesh of a real-size object in metres."""
    if not isinstance(mesh_m, trimesh.Trimesh) or len(mesh_m.faces) == 0:
        raise ValueError(f"build_scene({obj_name!r}): the mesh is empty or not a trimesh.Trimesh")
    problem = size_problem(mesh_m.extents)
    if problem:
        raise ValueError(f"build_scene({obj_name!r}): not a real-size object in metres: {problem}")


def _add_object(spec: mujoco.MjSpec, world_mesh: trimesh.Trimesh, parts: list[trimesh.Trimesh], T: np.ndarray,
                free: dict | None = None) -> None:
    """The object: a static body with the exact visual mesh (world frame) and the convex collision
    parts (mesh frame, moved by ``T``; group 3, hidden). With ``free`` (the ``sim.object`` block) a free
    body instead, its mass from the collision parts (``density_kg_m3``), their friction ``friction``,
    resting on the table (contype :data:`actvh.sim.robot.CONTYPE_OBJECT`); the visual mesh has no mass."""
    body = spec.worldbody.add_body(name="object")
    if free is not None:
        body.add_freejoint(name=OBJECT_JOINT)
    vis = spec.add_mesh(name="object_mesh", uservert=np.asarray(world_mesh.vertices, float).ravel().tolist(),
                        userface=np.asarray(world_mesh.faces, np.int32).ravel().tolist())
    vis.inertia = mujoco.mjtMeshInertia.mjMESH_INERTIA_SHELL
    visual = body.add_geom(name=OBJECT_VISUAL, type=mujoco.mjtGeom.mjGEOM_MESH, meshname="object_mesh",
                           rgba=[0.2, 0.45, 0.8, 1], contype=0, conaffinity=0, group=0)
    if free is not None:
        visual.mass = 0.0
    for i, part in enumerate(parts):
        pv = trimesh.transform_points(np.asarray(part.vertices), T)
        spec.add_mesh(name=f"object_part_{i}", uservert=pv.ravel().tolist(),
                      userface=np.asarray(part.faces, np.int32).ravel().tolist(),
                      inertia=mujoco.mjtMeshInertia.mjMESH_INERTIA_CONVEX)
        geom = body.add_geom(name=f"object_collision_{i}", type=mujoco.mjtGeom.mjGEOM_MESH,
                             meshname=f"object_part_{i}", rgba=[0.9, 0.2, 0.2, 0.4], contype=0,
                             conaffinity=CONAFFINITY_ENV, group=GROUP_COLLISION)
        if free is not None:
            geom.contype, geom.density = CONTYPE_OBJECT, float(free["density_kg_m3"])
            geom.friction = [float(free["friction"]), 0.005, 0.0001]
            geom.condim = 4


def _body_pose(model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
    """(4, 4) world pose of the object's body."""
    b = model.body("object").id
    T = np.eye(4)
    T[:3, :3] = data.xmat[b].reshape(3, 3)
    T[:3, 3] = data.xpos[b]
    return T


def _shift_mm(mesh_now: trimesh.Trimesh, before: np.ndarray, after: np.ndarray) -> float:
    """Mean displacement, mm, of the vertices of ``mesh_now`` (the object in pose ``after``) from where
    they lay in pose ``before`` (both :meth:`Scene.object_pose`)."""
    v = np.asarray(mesh_now.vertices, float)
    back = trimesh.transform_points(v, before @ np.linalg.inv(after))
    return float(np.linalg.norm(v - back, axis=1).mean() * 1000.0)


def _add_camera(spec: mujoco.MjSpec, c: dict, world_mesh: trimesh.Trimesh):
    """The depth camera of the ``sim.camera`` block ``c``, looking at ``look_at_m`` or the object's
    bounding-box centre. Returns (intrinsics, position (3,), look-at point (3,), rotation (3, 3))."""
    intr = cam.realsense_intrinsics(int(c["width"]), int(c["height"]), c["focal_px"])
    cam_pos = np.asarray(c["position_m"], float)
    look_at = world_mesh.bounds.mean(axis=0) if c["look_at_m"] is None else np.asarray(c["look_at_m"], float)
    cam_rot = cam.look_at_rotation(cam_pos, look_at)
    spec.worldbody.add_camera(name=CAMERA, pos=cam_pos.tolist(), quat=_quat_from_matrix(cam_rot).tolist(),
                              fovy=intr.fovy_deg)
    return intr, cam_pos, look_at, cam_rot


def build_scene(mesh_m: trimesh.Trimesh, name: str, sim_config: dict | None = None, rotation: str = "r0",
                cache_dir: str | Path | None = None) -> Scene:
    """Build the scene for one object (or test run).

    Args:
        mesh_m: the real-size object mesh, metres, its source frame.
        name: object name (``"003_cracker_box"``) or test run (``"021_bleach_cleanser@y90"``,
            whose rotation is then used).
        sim_config: the ``sim:`` config block (partial blocks are completed with the defaults of
            :data:`actvh.sim.config.DEFAULT_SIM_CONFIG`).
        rotation: rotation label of the test run (``"r0"`` when the name carries none).
        cache_dir: folder of the cached convex decomposition (``results/sim/<object>``), or None
            to compute it without caching.
    """
    t0 = time.perf_counter()
    cfg = resolve_sim_config(sim_config)
    obj_name, rotation = split_run(name, rotation)
    _check_object_mesh(mesh_m, obj_name)
    parts, collision_info = load_or_compute(mesh_m, cache_dir, cfg["collision"])
    T = placement_transform(mesh_m, rotation, cfg["object"]["xy_m"], cfg["object"]["yaw_deg"])
    world_mesh = mesh_m.copy()
    world_mesh.apply_transform(T)

    free = cfg["object"] if cfg["object"]["free"] else None
    spec = new_spec(obj_name, cfg)
    if free is None:
        _add_object(spec, world_mesh, parts, T)
    arm = add_arm(spec, cfg)
    if free is not None:  # after the arm: the arm's joints stay the model's first seven
        spec.geom(TABLE).conaffinity = CONAFFINITY_ENV | CONTYPE_OBJECT
        _add_object(spec, world_mesh, parts, T, free)
    intr, cam_pos, look_at, cam_rot = _add_camera(spec, cfg["camera"], world_mesh)
    try:
        model = spec.compile()
    except Exception as err:  # mujoco raises ValueError with the compiler message
        raise ValueError(f"build_scene({obj_name!r}): MuJoCo could not compile the scene: {err}") from err
    data = mujoco.MjData(model)
    # the scene's own IK needs a model of the arm's joints alone: with a free object, the planner's (the same arm)
    ik = ArmIK(model, arm.tip_site, arm.ready_qpos) if free is None else TouchPlanner.for_config(cfg).ik
    scene = Scene(name=obj_name, rotation=rotation, model=model, data=data, arm=arm, ik=ik,
                  object_mesh_world=world_mesh, transform=T, config=cfg, intrinsics=intr,
                  camera_position_m=cam_pos, camera_rotation=cam_rot, look_at_m=look_at,
                  collision_info=collision_info)
    scene.set_arm(arm.home_qpos)
    if free is not None:
        scene._placed_body, scene._placed_transform = _body_pose(model, data), T.copy()
        scene._placed_mesh = world_mesh.copy()
        scene.settle()
        scene._settled_body, scene._settled_qpos = _body_pose(model, data), scene._object_qpos()
    scene.build_seconds = time.perf_counter() - t0
    return scene
