"""The Kinova Gen3 7-DoF arm, its tools and its inverse kinematics.

The arm model and meshes come from the ``robosuite`` wheel's assets
(``models/assets/robots/kinova3``, MIT licence, (c) Stanford Vision and Learning Lab and UT
Robot Perception and Learning Lab), extracted by :mod:`actvh.data.assets`; robosuite itself is
neither installed nor imported.

Two public pieces are meant for reuse (the grasping stage mounts a Robotiq 2F-85 on the same
arm):

* :func:`load_arm` attaches the arm to an ``mujoco.MjSpec`` and mounts a tool on the wrist
  flange (``tool="finger"``: the rigid touch finger; ``tool="none"``: nothing, the caller
  attaches its own end-effector to the returned flange site).
* :class:`ArmIK` solves position (+ tool-axis direction, or full orientation) inverse
  kinematics with ``mink`` for any site on the arm.

Frames: world metres, z up. The flange site's +z axis points out of the wrist (away from the
last link); the finger lies along it, its tip ``finger_length_m`` from the flange.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

from actvh.data.assets import robosuite_root

#: Arm joint names in the robosuite model, base to wrist.
JOINT_NAMES: tuple[str, ...] = tuple(f"Actuator{i}" for i in range(1, 8))
#: The arm's joints: the first ARM_DOF of every model that holds the arm (qpos and qvel alike).
ARM_DOF = 7
#: Home posture (rad): the arm folded back, the finger behind the base, clear of the
#: workspace and of the camera's view. The arm waits here for captures and between touches.
HOME_QPOS: tuple[float, ...] = (0.0, -0.35, 0.0, -2.3, 0.0, -0.9, 1.5708)
#: Ready posture (rad, robosuite's initial pose): the tool pointing down in front of the base.
#: Inverse kinematics starts from it and its posture task pulls towards it.
READY_QPOS: tuple[float, ...] = (0.0, 0.65, 0.0, 1.89, 0.0, 0.6, -1.5708)
#: Transfer posture (rad): the elbow high, the finger level and pointing forward above the front of
#: the base (tip about (0.26, 0, 0.45) m from the base). Every move from home to a touch's start pose
#: goes through it (:mod:`actvh.sim.planning`): home -> here sweeps over the base, clear of the
#: workspace in front; here -> start is short, joint 7 (the finger's roll) does not turn.
TRANSFER_QPOS: tuple[float, ...] = (0.0, -1.2, 0.0, 2.6, 0.0, 0.3, 1.5708)
#: Geom groups. Collision geometry is kept out of groups 0-2 so that neither the rendered
#: pictures nor the ray-cast camera see it.
GROUP_VISUAL = 1
GROUP_TOOL = 2
GROUP_COLLISION = 3
#: Collision bit masks: arm links (contype 1) and the tool (contype 2) collide with the
#: environment (table, object: conaffinity 1|2), never with each other.
CONTYPE_ARM = 1
CONTYPE_TOOL = 2
CONAFFINITY_ENV = CONTYPE_ARM | CONTYPE_TOOL
#: A free object's collision parts (``sim.object.free``): they rest on the table, whose affinity then has this bit.
CONTYPE_OBJECT = 4


def kinova3_dir() -> Path:
    """Folder of the Kinova Gen3 model (robosuite's asset files, :func:`actvh.data.assets.robosuite_root`)."""
    return robosuite_root() / "models" / "assets" / "robots" / "kinova3"


@dataclass
class ArmInfo:
    """Names of what :func:`load_arm` added to a spec (all prefixed).

    Attributes:
        prefix: the name prefix of every arm element (e.g. ``"arm/"``).
        joints: (7,) joint names, base to wrist.
        actuators: (7,) torque motor names (N m, robosuite's limits 32/13 N m).
        flange_site: site on the wrist flange, +z out of the wrist; attach end-effectors here.
        tool: ``"finger"`` or ``"none"``.
        tip_site: the finger tip site (its apex, +z along the finger), or None without a tool.
        tool_geoms: names of the tool's collision geoms.
        home_qpos: (7,) home posture, rad (:data:`HOME_QPOS`).
        ready_qpos: (7,) rest posture of the inverse kinematics, rad (:data:`READY_QPOS`).
    """

    prefix: str
    joints: tuple[str, ...]
    actuators: tuple[str, ...]
    flange_site: str
    tool: str
    tip_site: str | None
    tool_geoms: tuple[str, ...] = ()
    home_qpos: np.ndarray = field(default_factory=lambda: np.array(HOME_QPOS))
    ready_qpos: np.ndarray = field(default_factory=lambda: np.array(READY_QPOS))


def load_arm(
    spec: mujoco.MjSpec,
    tool: str = "finger",
    base_pos_m=(0.0, 0.0, 0.0),
    base_quat=(1.0, 0.0, 0.0, 0.0),
    prefix: str = "arm/",
    finger_length_m: float = 0.18,
    finger_radius_m: float = 0.006,
) -> ArmInfo:
    """Attach the Kinova Gen3 to ``spec`` and mount a tool on its flange.

    Args:
        spec: the scene being built; the arm base is attached to its world body.
        tool: ``"finger"`` (a rigid printed finger: a 3 cm adapter disc and a rod with a
            hemispherical tip, apex ``finger_length_m`` from the flange along +z) or ``"none"``.
        base_pos_m: (3,) position of the arm base in the world, metres.
        base_quat: (4,) orientation of the base, w x y z.
        prefix: prefix of every name the arm brings (joints, bodies, geoms, sites).
        finger_length_m: flange-to-tip distance, metres (paper: about 0.18 m).
        finger_radius_m: radius of the rod and its tip, metres.

    Returns:
        :class:`ArmInfo` with the names to address the arm in the compiled model.
    """
    if tool not in ("finger", "none"):
        raise ValueError(f"load_arm: tool must be 'finger' or 'none', got {tool!r}")
    if tool == "finger" and not (0.05 <= finger_length_m <= 0.5):
        raise ValueError(f"load_arm: finger_length_m={finger_length_m} is outside [0.05, 0.5] m")
    arm = mujoco.MjSpec.from_file(str(kinova3_dir() / "robot.xml"))
    for geom in arm.geoms:
        if geom.contype == 0 and geom.conaffinity == 0:
            geom.group = GROUP_VISUAL
        else:  # collision meshes: hidden, collide with the environment only
            geom.group = GROUP_COLLISION
            geom.contype = CONTYPE_ARM
            geom.conaffinity = 0
            geom.rgba = [0.6, 0.6, 0.6, 0.0]
    hand = arm.body("right_hand")
    for cam in list(hand.cameras):  # robosuite's eye-in-hand camera is not ours
        arm.delete(cam)
    # right_hand's +z already points out of the flange (checked in the tests).
    hand.add_site(name="flange", pos=[0, 0, 0], size=[0.005, 0, 0], group=GROUP_TOOL, rgba=[1, 0.3, 0.3, 0])
    tool_geoms: list[str] = []
    tip_site = None
    if tool == "finger":
        finger = hand.add_body(name="finger")
        finger.add_geom(
            name="finger_adapter", type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[0.025, 0.015, 0],
            pos=[0, 0, 0.015], rgba=[0.15, 0.15, 0.15, 1], group=GROUP_TOOL, mass=0.05,
            contype=CONTYPE_TOOL, conaffinity=0,
        )
        rod_end = finger_length_m - finger_radius_m
        finger.add_geom(
            name="finger_rod", type=mujoco.mjtGeom.mjGEOM_CAPSULE, size=[finger_radius_m, 0, 0],
            fromto=[0, 0, 0.03, 0, 0, rod_end], rgba=[0.9, 0.45, 0.1, 1], group=GROUP_TOOL,
            mass=0.05, contype=CONTYPE_TOOL, conaffinity=0,
            solref=[0.004, 1.0], solimp=[0.95, 0.99, 0.001, 0.5, 2], condim=3, priority=1,
        )
        finger.add_site(name="finger_tip", pos=[0, 0, finger_length_m], size=[0.003, 0, 0],
                        group=GROUP_TOOL, rgba=[0, 1, 0, 0])
        tool_geoms = [prefix + "finger_adapter", prefix + "finger_rod"]
        tip_site = prefix + "finger_tip"
    frame = spec.worldbody.add_frame(pos=list(base_pos_m), quat=list(base_quat))
    frame.attach_body(arm.body("base"), prefix, "")
    # keep robosuite's motors (torque, N m) but not its unused cameras elsewhere
    return ArmInfo(
        prefix=prefix,
        joints=tuple(prefix + j for j in JOINT_NAMES),
        actuators=tuple(prefix + f"torq_j{i}" for i in range(1, 8)),
        flange_site=prefix + "flange",
        tool=tool,
        tip_site=tip_site,
        tool_geoms=tuple(tool_geoms),
    )


@dataclass(frozen=True)
class WristReach:
    """Where the wrist centre can be, for an exact "no IK solution" answer without IK.

    The wrist centre ``W`` is the joint-6 anchor. For every joint configuration
    ``|W - centre_m| <= radius_m``, and ``W = tip - behind_tip_m * axis + e`` with ``|e| <= offset_m``,
    ``tip`` and ``axis`` the IK site's position and tool axis (:func:`wrist_reach` derives all four
    from the model).
    """

    centre_m: np.ndarray
    radius_m: float
    behind_tip_m: float
    offset_m: float

    def excess_m(self, tip_m: np.ndarray, axis: np.ndarray, position_tol_m: float, angle_tol_rad: float) -> float:
        """How far (metres) the wrist would lie beyond its reach for a site at ``tip_m`` (3,) with its
        tool axis along the unit ``axis`` (3,), however the IK's errors (within ``position_tol_m`` and
        ``angle_tol_rad``) fall; <= 0 when the pose may be reachable."""
        nominal = np.asarray(tip_m, dtype=float) - self.behind_tip_m * np.asarray(axis, dtype=float)
        slack = position_tol_m + self.behind_tip_m * angle_tol_rad + self.offset_m
        return float(np.linalg.norm(nominal - self.centre_m) - self.radius_m - slack)


def wrist_reach(model: mujoco.MjModel, arm: ArmInfo, ik: "ArmIK") -> WristReach | None:
    """The :class:`WristReach` of ``arm`` in ``model`` (site and tool axis of ``ik``), or None when the
    arm is not built as the bound needs.

    The bound needs what the Kinova Gen3 has: hinge joints at their bodies' origins, each body the
    child of the previous joint's body, the site rigid on the last joint's body, and the tool axis
    along the last joint's axis. Then the joint-2 anchor circles the joint-1 axis (radius ``r0``), each
    later anchor is a fixed distance from the one before (the body offsets), so ``|W - c| <= r0 +`` the
    offsets from joint 2 to joint 6 (triangle inequality) for ``c`` the foot of joint 2 on the joint-1
    axis; and ``W`` seen from the last body is a fixed point on (or ``offset_m`` beside) the tool axis
    however joint 7 turns.
    """
    joints = [model.joint(n).id for n in arm.joints]
    bodies = [int(model.jnt_bodyid[j]) for j in joints]
    if len(joints) != 7 or any(model.jnt_type[j] != mujoco.mjtJoint.mjJNT_HINGE for j in joints):
        return None
    if np.abs(model.jnt_pos[joints]).max() > 1e-12 or any(model.body_parentid[bodies[k]] != bodies[k - 1]
                                                          for k in range(1, 7)):
        return None
    site = model.site(ik.site).id
    b = int(model.site_bodyid[site])
    while b != bodies[6]:  # the site must be rigid on the last joint's body
        if model.body_jntnum[b] or b == 0:
            return None
        b = int(model.body_parentid[b])
    data = mujoco.MjData(model)
    data.qpos[:] = ik.home_qpos
    mujoco.mj_kinematics(model, data)
    a1, u1 = data.xanchor[joints[0]], data.xaxis[joints[0]]
    j2 = data.xanchor[joints[1]]
    centre = a1 + float((j2 - a1) @ u1) * u1
    radius = float(np.linalg.norm(j2 - centre)) + sum(float(np.linalg.norm(model.body_pos[bodies[k]]))
                                                      for k in range(2, 6))
    rot = data.xmat[bodies[6]].reshape(3, 3)  # the last body's frame
    tip_b = rot.T @ (data.site_xpos[site] - data.xpos[bodies[6]])
    axis_b = rot.T @ (data.site_xmat[site].reshape(3, 3) @ ik.axis)
    u7 = model.jnt_axis[joints[6]] / np.linalg.norm(model.jnt_axis[joints[6]])
    if np.linalg.norm(np.cross(axis_b, u7)) > 1e-9:
        return None
    q7 = np.zeros(9)
    mujoco.mju_quat2Mat(q7, model.body_quat[bodies[6]])
    v = q7.reshape(3, 3).T @ model.body_pos[bodies[6]]  # joint 6's anchor is at -R(q7) v in the last body
    behind = float(v @ axis_b + tip_b @ axis_b)
    offset = float(np.linalg.norm(v - (v @ u7) * u7) + np.linalg.norm(tip_b - (tip_b @ axis_b) * axis_b))
    return WristReach(centre_m=centre.copy(), radius_m=radius, behind_tip_m=behind, offset_m=offset)


@dataclass
class IKSolution:
    """Result of :meth:`ArmIK.solve`.

    Attributes:
        q: (7,) joint angles, rad.
        success: position and direction errors within tolerance, joints within limits.
        position_error_m: distance of the site from the target, metres.
        angle_error_rad: angle between the tool axis and the requested direction, rad
            (0 when no direction was requested).
    """

    q: np.ndarray
    success: bool
    position_error_m: float
    angle_error_rad: float


class ArmIK:
    """Differential inverse kinematics of the arm with mink (a QP per iteration, daqp).

    Works on its own copy of the model state, so it never disturbs a running simulation.
    The task: the site at a target position, optionally its local ``axis`` along a world
    direction (roll free) or its full orientation; a light posture task pulls towards
    ``home_qpos`` to pick one solution out of the redundancy.

    Args:
        model: compiled model containing the arm (its only joints must be the arm's 7).
        site: name of the site to place (finger tip, or a gripper's TCP).
        home_qpos: (7,) posture, rad.
        axis: (3,) tool axis in the site frame (default +z).
    """

    def __init__(self, model: mujoco.MjModel, site: str, home_qpos, axis=(0.0, 0.0, 1.0),
                 position_tolerance_m: float = 1e-3, angle_tolerance_rad: float = 0.02,
                 max_iterations: int = 200, solver: str = "daqp"):
        import mink  # local import: mink is only needed when IK is used

        if model.nq != 7:
            raise ValueError(f"ArmIK expects a model whose only joints are the 7 arm joints; nq={model.nq}")
        self.model = model
        self.site = site
        self.home_qpos = np.asarray(home_qpos, dtype=float)
        self.axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
        self.position_tolerance_m = position_tolerance_m
        self.angle_tolerance_rad = angle_tolerance_rad
        self.max_iterations = max_iterations
        self.solver = solver
        self._mink = mink
        self.configuration = mink.Configuration(model)
        self.frame_task = mink.FrameTask(site, "site", position_cost=1.0, orientation_cost=0.0, lm_damping=1e-3)
        self.axis_task = mink.AxisAlignTask(site, "site", axis=tuple(self.axis), cost=0.5, lm_damping=1e-3)
        self.posture_task = mink.PostureTask(model, cost=1e-3)
        self.posture_task.set_target(self.home_qpos)
        self.limits = [mink.ConfigurationLimit(model)]
        self._site_id = model.site(site).id
        self._lower = np.where(model.jnt_limited, model.jnt_range[:, 0], -np.inf)
        self._upper = np.where(model.jnt_limited, model.jnt_range[:, 1], np.inf)

    def site_pose(self, q) -> tuple[np.ndarray, np.ndarray]:
        """Forward kinematics: ((3,) site position m, (3, 3) site rotation) at joints q."""
        self.configuration.update(np.asarray(q, dtype=float))
        d = self.configuration.data
        return d.site_xpos[self._site_id].copy(), d.site_xmat[self._site_id].reshape(3, 3).copy()

    def _errors(self, position, direction, rotation) -> tuple[float, float]:
        d = self.configuration.data
        pos_err = float(np.linalg.norm(d.site_xpos[self._site_id] - position))
        R = d.site_xmat[self._site_id].reshape(3, 3)
        if rotation is not None:
            cos = (np.trace(rotation.T @ R) - 1.0) / 2.0
            ang = float(np.arccos(np.clip(cos, -1.0, 1.0)))
        elif direction is not None:
            ang = float(np.arccos(np.clip(np.dot(R @ self.axis, direction), -1.0, 1.0)))
        else:
            ang = 0.0
        return pos_err, ang

    def solve(self, position_m, direction=None, rotation=None, q_init=None,
              max_iterations: int | None = None) -> IKSolution:
        """Solve IK from one initial guess.

        Args:
            position_m: (3,) target of the site, world metres.
            direction: (3,) world direction for the tool axis (roll free), or None.
            rotation: (3, 3) full target orientation of the site (overrides direction), or None.
            q_init: (7,) initial guess (default: home).
        """
        mink = self._mink
        position = np.asarray(position_m, dtype=float)
        if direction is not None:
            direction = np.asarray(direction, dtype=float)
            direction = direction / np.linalg.norm(direction)
        q = self.home_qpos.copy() if q_init is None else np.asarray(q_init, dtype=float).copy()
        self.configuration.update(q)
        if rotation is not None:
            rotation = np.asarray(rotation, dtype=float)
            target = mink.SE3.from_rotation_and_translation(mink.SO3.from_matrix(rotation), position)
            self.frame_task.set_orientation_cost(1.0)
            tasks = [self.frame_task, self.posture_task]
        else:
            target = mink.SE3.from_translation(position)
            self.frame_task.set_orientation_cost(0.0)
            tasks = [self.frame_task, self.posture_task]
            if direction is not None:
                self.axis_task.set_target(direction)
                tasks.append(self.axis_task)
        self.frame_task.set_target(target)
        dt = 1.0
        pos_err, ang = self._errors(position, direction, rotation)
        best, since = pos_err + ang * 0.1, 0
        for _ in range(max_iterations or self.max_iterations):
            if pos_err < self.position_tolerance_m and ang < self.angle_tolerance_rad:
                break
            score = pos_err + ang * 0.1  # metres, with 0.1 m per radian
            if score < best - 1e-4:
                best, since = score, 0
            else:
                since += 1
                if since >= 25:  # stalled (a joint limit or out of reach): give up early
                    break
            if self.posture_task in tasks and pos_err < 0.01 and ang < 0.1:
                # refine without the posture pull, which would bias the converged pose
                tasks = [t for t in tasks if t is not self.posture_task]
            vel = mink.solve_ik(self.configuration, tasks, dt, self.solver, damping=1e-3, limits=self.limits)
            # limit the step so the linearisation holds
            step = np.max(np.abs(vel)) * dt
            if step > 0.3:
                vel = vel * (0.3 / step)
            self.configuration.integrate_inplace(vel, dt)
            pos_err, ang = self._errors(position, direction, rotation)
        q = self.configuration.q.copy()
        within = bool(np.all(q >= self._lower - 1e-6) and np.all(q <= self._upper + 1e-6))
        ok = within and pos_err < self.position_tolerance_m and ang < self.angle_tolerance_rad
        return IKSolution(q=q, success=ok, position_error_m=pos_err, angle_error_rad=ang)

    def solve_with_restarts(self, position_m, direction=None, rotation=None, q_init=None,
                            restarts: int = 4, rng: np.random.Generator | None = None) -> IKSolution:
        """:meth:`solve` from ``q_init`` (or home), then from random postures near home.

        Returns the first success, else the attempt with the smallest position error.
        """
        rng = np.random.default_rng(0) if rng is None else rng
        best = self.solve(position_m, direction, rotation, q_init)
        for _ in range(restarts):
            if best.success:
                break
            lo = np.where(np.isfinite(self._lower), self._lower, -np.pi)
            hi = np.where(np.isfinite(self._upper), self._upper, np.pi)
            guess = np.clip(self.home_qpos + rng.normal(0.0, 0.8, 7), lo, hi)
            sol = self.solve(position_m, direction, rotation, guess)
            if sol.success or sol.position_error_m < best.position_error_m:
                best = sol
        return best
