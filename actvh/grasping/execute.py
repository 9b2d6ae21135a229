"""Executing a planned grasp in MuJoCo: the Kinova Gen3 with a Robotiq 2F-85.

The scene: a table (top at z = 0), the Kinova Gen3 from :func:`actvh.sim.load_arm`
(``tool="none"``) with the Robotiq 2F-85 of the robosuite wheel's assets
(``models/assets/grippers/robotiq_gripper_85.xml``, extracted by :mod:`actvh.data.assets`; robosuite
is neither installed nor imported) mounted on the wrist flange, and the
true object as a free body: its convex parts (:func:`actvh.sim.load_or_compute`, or its
convex hull) with density ``density_kg_m3`` and friction ``friction``.

The arm is position-controlled (robosuite's torque motors are turned into position servos
with the same torque limits; the links are gravity-compensated as on the real Gen3). Inverse
kinematics: :class:`actvh.sim.ArmIK` (mink) on the gripper's TCP, the centre between the
finger pads, whose frame is the grasp frame of :mod:`actvh.grasping.planner`.

A trial (:func:`execute_grasp`):

1. the best planned grasps are tried in order until one is reachable: inverse kinematics for
   the pre-grasp pose (``pregrasp_m`` back along the approach), the grasp and the lifted pose,
   each for the grasp and for its 180-degree twin about the approach (the gripper is
   symmetric);
2. the arm starts at the pre-grasp configuration (no motion planning to it), the object settles
   (``settle_s``; moving more than ``max_settle_shift_m`` or ``max_settle_tilt_deg`` ends the
   trial as ``object_moved``);
3. the hand, pre-shaped to the planned opening (``Grasp.opening_m``), moves along the approach
   onto the grasp (a straight line, inverse kinematics
   at waypoints), the fingers close, the hand lifts ``lift_m`` straight up, the last joint
   turns ``+rotate_deg`` and then ``-rotate_deg`` and back to zero;
4. success when the object is still held: both fingers touch it and it is at least
   ``held_fraction * lift_m`` above where it started.

Reasons recorded: ``success``, ``no_grasp`` (the planner found none), ``unreachable`` (no
planned grasp has an IK solution), ``object_moved`` (the free object did not stay where it was
placed and reconstructed, e.g. a bottle lying on its curved side rolls away, or the hand at the
pre-grasp pose hits it), ``not_lifted`` (the object did not come up), ``dropped_lift``
(lost during the lift) and ``dropped_rotation`` (lost while turning the wrist).
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field
import mujoco
import numpy as np
import trimesh

from actvh.grasping.gripper import PAD_CENTRE_DEPTH_M, angle_for_gap, gripper_spec, robotiq85_xml
from actvh.grasping.planner import Grasp
from actvh.sim import ArmIK, add_table, load_arm, load_or_compute, resolve_sim_config

log = logging.getLogger(__name__)

__all__ = ["ExecutionSettings", "GraspOutcome", "GraspScene", "execute_grasp", "robotiq85_xml"]

REASONS = ("success", "no_grasp", "unreachable", "object_moved", "not_lifted", "dropped_lift",
           "dropped_rotation")


@dataclass
class ExecutionSettings:
    """Settings of the grasp execution (the ``grasping.execution`` config block)."""

    density_kg_m3: float = 500.0  #: object density (mass = density x volume of its parts)
    friction: float = 0.8  #: sliding friction of the object and the finger pads
    torsional_friction_m: float = 0.005  #: torsional friction of the object (metres)
    collision: str = "decompose"  #: object collision shape: decompose (convex parts) or hull
    timestep_s: float = 0.002
    pregrasp_m: float = 0.10  #: start this far back along the approach
    lift_m: float = 0.10  #: lift height
    rotate_deg: float = 90.0  #: last-joint rotation, + then -
    held_fraction: float = 0.5  #: success needs the object raised by this fraction of lift_m
    max_ik_grasps: int = 10  #: planned grasps tried for reachability, best first
    approach_s: float = 1.0  #: durations of the motions (simulated seconds)
    close_s: float = 1.0
    lift_s: float = 1.5
    rotate_s: float = 3.0  #: per 90 degrees (peak about 1 rad/s, within the Gen3 wrist speed)
    settle_s: float = 0.5
    max_settle_shift_m: float = 0.01  #: the object moving more than this while settling ...
    max_settle_tilt_deg: float = 10.0  #: ... or turning more than this is ``object_moved``
    gripper_close_ctrl: float = 0.8  #: robosuite's closed finger command (rad)
    arm_kp: float = 300.0  #: position-servo stiffness of the arm joints (N m / rad)
    rigid_linkage: bool = True  #: parallel pads (joint equalities) instead of robosuite's soft tendons

    @classmethod
    def from_config(cls, block: dict | None) -> "ExecutionSettings":
        block = dict(block or {})
        unknown = set(block) - set(cls.__dataclass_fields__)
        if unknown:
            raise ValueError(f"grasping.execution: unknown keys {sorted(unknown)}; "
                             f"known: {sorted(cls.__dataclass_fields__)}")
        if block.get("collision", "decompose") not in ("decompose", "hull"):
            raise ValueError(f"grasping.execution.collision must be 'decompose' or 'hull', got {block['collision']!r}")
        return cls(**block)


@dataclass
class GraspOutcome:
    """Result of one grasp trial.

    ``success`` bool; ``reason`` one of :data:`REASONS`; ``quality`` the epsilon quality of the
    executed grasp (nan when none); ``grasp_index`` its rank among the planned grasps (-1 when
    none); ``lift_height_m`` how far the object came up at the end; ``seconds`` wall time of the
    execution (IK + simulation); ``log`` phase-by-phase notes.
    """

    success: bool
    reason: str
    quality: float = float("nan")
    grasp_index: int = -1
    lift_height_m: float = 0.0
    object_mass_kg: float = 0.0
    seconds: float = 0.0
    log: list = field(default_factory=list)


def _ik(base_pos) -> ArmIK:
    """Inverse kinematics of the gripper's TCP on a model of the bare arm (its only joints)."""
    spec = mujoco.MjSpec()
    info = load_arm(spec, tool="none", base_pos_m=base_pos)
    spec.body(info.prefix + "right_hand").add_site(name="tcp", pos=[0, 0, PAD_CENTRE_DEPTH_M])
    return ArmIK(spec.compile(), "tcp", info.ready_qpos, position_tolerance_m=2e-3, angle_tolerance_rad=0.03)


def _check_object(object_mesh, name: str) -> None:
    """Raise ``ValueError`` unless ``object_mesh`` is a non-empty mesh standing on the table (world frame)."""
    if not isinstance(object_mesh, trimesh.Trimesh) or len(object_mesh.faces) == 0:
        raise ValueError(f"GraspScene({name}): the object mesh is empty")
    if object_mesh.bounds[0, 2] < -0.01:
        raise ValueError(f"GraspScene({name}): the object reaches {object_mesh.bounds[0, 2]:.3f} m, "
                         "below the table top (z = 0); is it in the world frame?")


def _new_spec(s: ExecutionSettings, table: dict) -> mujoco.MjSpec:
    """The grasping scene's spec: its options and the table of ``sim.table`` (the free object rests on it)."""
    spec = mujoco.MjSpec()
    spec.option.timestep = s.timestep_s
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.noslip_iterations = 3
    add_table(spec, table, contype=1)
    return spec


def _add_servo_arm(spec: mujoco.MjSpec, s: ExecutionSettings, base_pos_m):
    """The arm without a tool, its torque motors turned into position servos with the same limits
    and its links gravity-compensated. Returns its :class:`actvh.sim.ArmInfo`."""
    arm = load_arm(spec, tool="none", base_pos_m=base_pos_m)
    for name_a in arm.actuators:
        act = spec.actuator(name_a)
        limit = float(abs(act.ctrlrange[1]))
        act.set_to_position(kp=s.arm_kp, dampratio=1.0)
        act.ctrllimited = False
        act.forcelimited = True
        act.forcerange = [-limit, limit]
    for body in spec.bodies:
        if body.name.startswith(arm.prefix):
            body.gravcomp = 1.0
    return arm


def _add_gripper(spec: mujoco.MjSpec, s: ExecutionSettings, hand) -> None:
    """Attach the 2F-85 (prefix ``grip/``) to the flange body ``hand`` and add the ``tcp`` site."""
    frame = hand.add_frame()
    grip = gripper_spec(s.rigid_linkage)
    for geom in grip.geoms:
        if geom.contype or geom.conaffinity:
            geom.contype, geom.conaffinity = 2, 0  # tool: collides with the table and object only
            geom.friction = [s.friction, 0.005, 0.0001]
    for body in grip.bodies:
        body.gravcomp = 1.0
    spec.attach(grip, prefix="grip/", frame=frame)
    hand.add_site(name="tcp", pos=[0, 0, PAD_CENTRE_DEPTH_M])


def _add_free_object(spec: mujoco.MjSpec, s: ExecutionSettings, parts) -> None:
    """The object: a free body of its convex ``parts`` (world frame) with the settings' density and friction."""
    obj = spec.worldbody.add_body(name="object")
    obj.add_freejoint(name="object_free")
    for i, part in enumerate(parts):
        mname = f"object_part_{i}"
        spec.add_mesh(name=mname, uservert=np.asarray(part.vertices, float).ravel().tolist(),
                      userface=np.asarray(part.faces, np.int32).ravel().tolist())
        obj.add_geom(name=f"object_geom_{i}", type=mujoco.mjtGeom.mjGEOM_MESH, meshname=mname,
                     density=s.density_kg_m3, friction=[s.friction, s.torsional_friction_m, 0.0001],
                     condim=4, contype=1, conaffinity=3, rgba=[0.8, 0.6, 0.3, 1])


class GraspScene:
    """The table, the arm with the 2F-85 and the object as a free body.

    Parameters
    ----------
    object_mesh : trimesh.Trimesh
        The true object as placed, world frame, metres, resting on the table (z = 0).
    settings : ExecutionSettings
    collision_parts : list of trimesh.Trimesh, optional
        Convex parts of the object (world frame); default: by ``settings.collision``
        (``decompose`` uses :func:`actvh.sim.load_or_compute` with ``cache_dir``).
    cache_dir : path, optional
        Where the convex decomposition is cached.
    sim_config : dict, optional
        The ``sim:`` config block; the table and the arm base are placed as in the touch
        scene (:func:`actvh.sim.add_table`), and ``sim.collision`` sets the decomposition.
    name : str
        The object's name, for messages.
    """

    def __init__(self, object_mesh: trimesh.Trimesh, settings: ExecutionSettings | None = None,
                 sim_config: dict | None = None, collision_parts=None, cache_dir=None,
                 name: str = "object"):
        self.settings = s = settings or ExecutionSettings()
        self.name = name
        cfg = resolve_sim_config(sim_config)
        _check_object(object_mesh, name)
        if collision_parts is None:
            if s.collision == "hull":
                collision_parts = [object_mesh.convex_hull]
            else:
                collision_parts, _ = load_or_compute(object_mesh, cache_dir, cfg["collision"])
        self.parts = collision_parts
        spec = _new_spec(s, cfg["table"])
        self.robot_base_m = (cfg["robot"]["base_xy_m"][0], cfg["robot"]["base_xy_m"][1], 0.0)
        self.arm = _add_servo_arm(spec, s, self.robot_base_m)
        _add_gripper(spec, s, spec.body(self.arm.prefix + "right_hand"))
        _add_free_object(spec, s, collision_parts)
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        self._index(len(collision_parts))
        self.ik = _ik(self.robot_base_m)

    def _index(self, n_parts: int) -> None:
        """The ids and addresses of the arm, the gripper and the object in the compiled model."""
        m = self.model
        self.arm_qadr = np.array([m.jnt_qposadr[m.joint(j).id] for j in self.arm.joints])
        self.arm_act = np.array([m.actuator(a).id for a in self.arm.actuators])
        self.grip_act = np.array([m.actuator("grip/finger_1").id, m.actuator("grip/finger_2").id])
        self.obj_body = m.body("object").id
        self.obj_qadr = m.jnt_qposadr[m.joint("object_free").id]
        self.obj_geoms = {m.geom(f"object_geom_{i}").id for i in range(n_parts)}
        self.left_bodies = {m.body(b).id for b in ("grip/left_outer_knuckle", "grip/left_inner_finger",
                                                   "grip/left_inner_knuckle")}
        self.right_bodies = {m.body(b).id for b in ("grip/right_outer_knuckle", "grip/right_inner_finger",
                                                    "grip/right_inner_knuckle")}
        self.gripper_qadr = np.array([m.jnt_qposadr[j] for j in range(m.njnt) if m.joint(j).name.startswith("grip/")])
        self.object_mass_kg = float(m.body_subtreemass[self.obj_body])

    # ---------------------------------------------------------------- kinematics
    def solve_grasp(self, grasp: Grasp, rng: np.random.Generator) -> dict | None:
        """IK for the pre-grasp, grasp and lifted poses of ``grasp`` or of its 180-degree twin.

        Returns a dict with ``rotation`` (3, 3), the joint waypoints ``approach_path`` and
        ``lift_path`` (n, 7) rad and the pre-shape knuckle angle ``preshape`` (rad), or None when
        neither variant is reachable.
        """
        s = self.settings
        flip = np.diag([-1.0, -1.0, 1.0])
        for R in (grasp.rotation, grasp.rotation @ flip):
            z = R[:, 2]
            pre = grasp.centre_m - s.pregrasp_m * z
            sol_pre = self.ik.solve_with_restarts(pre, rotation=R, restarts=3, rng=rng)
            if not sol_pre.success:
                continue
            path = [sol_pre.q]
            ok = True
            for t in np.linspace(0, 1, 6)[1:]:
                sol = self.ik.solve(pre + t * s.pregrasp_m * z, rotation=R, q_init=path[-1])
                if not sol.success or np.abs(sol.q - path[-1]).max() > 0.5:
                    ok = False
                    break
                path.append(sol.q)
            if not ok:
                continue
            lift_path = [path[-1]]
            for t in np.linspace(0, 1, 6)[1:]:
                sol = self.ik.solve(grasp.centre_m + [0, 0, t * s.lift_m], rotation=R, q_init=lift_path[-1])
                if not sol.success or np.abs(sol.q - lift_path[-1]).max() > 0.5:
                    ok = False
                    break
                lift_path.append(sol.q)
            if not ok:
                continue
            return {"rotation": R, "approach_path": np.array(path), "lift_path": np.array(lift_path),
                    "preshape": angle_for_gap(grasp.opening_m)}
        return None

    # ---------------------------------------------------------------- simulation
    def _linkage_qpos(self, angle: float) -> np.ndarray:
        """Gripper joint positions (model order) of the rigid linkage at knuckle ``angle``."""
        m = self.model
        out = []
        for j in range(m.njnt):
            name = m.joint(j).name
            if not name.startswith("grip/"):
                continue
            out.append(-angle if "inner_finger" in name else angle)
        return np.array(out)

    def _contacts(self) -> tuple[bool, bool]:
        """(left finger touches the object, right finger touches the object)."""
        m, d = self.model, self.data
        left = right = False
        for i in range(d.ncon):
            c = d.contact[i]
            g1, g2 = int(c.geom1), int(c.geom2)
            if g1 in self.obj_geoms:
                other = g2
            elif g2 in self.obj_geoms:
                other = g1
            else:
                continue
            b = int(m.geom_bodyid[other])
            left |= b in self.left_bodies
            right |= b in self.right_bodies
        return left, right

    def _run(self, q_from, q_to, grip_from, grip_to, seconds):
        m, d = self.model, self.data
        steps = max(1, int(round(seconds / m.opt.timestep)))
        for i in range(steps):
            a = min(1.0, (i + 1) / (0.8 * steps))  # reach the target, then hold for the last 20 %
            a = 0.5 - 0.5 * np.cos(np.pi * a)
            d.ctrl[self.arm_act] = (1 - a) * q_from + a * q_to
            d.ctrl[self.grip_act] = (1 - a) * grip_from + a * grip_to
            mujoco.mj_step(m, d)

    def _follow(self, path, grip, seconds):
        for q0, q1 in zip(path[:-1], path[1:]):
            self._run(q0, q1, grip, grip, seconds / (len(path) - 1))

    def object_height_m(self) -> float:
        return float(self.data.xipos[self.obj_body][2])

    def run_trial(self, plan: dict) -> tuple[str, float, list]:
        """Simulate approach, close, lift and wrist turns for a solved grasp.

        Returns (reason, object lift in metres, notes).
        """
        s = self.settings
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        notes = []
        q_pre = plan["approach_path"][0]
        d.qpos[self.arm_qadr] = q_pre
        d.ctrl[self.arm_act] = q_pre
        pre = plan["preshape"]
        d.ctrl[self.grip_act] = pre
        d.qpos[self.gripper_qadr] = self._linkage_qpos(pre)
        mujoco.mj_forward(m, d)
        p_start, q_start = d.xipos[self.obj_body].copy(), d.xquat[self.obj_body].copy()
        self._run(q_pre, q_pre, pre, pre, s.settle_s)
        shift = float(np.linalg.norm(d.xipos[self.obj_body] - p_start))
        tilt = float(np.degrees(2 * np.arccos(min(1.0, abs(np.dot(d.xquat[self.obj_body], q_start))))))
        if shift > s.max_settle_shift_m or tilt > s.max_settle_tilt_deg:
            notes.append(f"settling: object moved {shift * 1000:.1f} mm, turned {tilt:.1f} deg "
                         "(not at rest where it was reconstructed)")
            return "object_moved", 0.0, notes
        z0 = self.object_height_m()
        self._follow(plan["approach_path"], pre, s.approach_s)
        q_grasp = plan["approach_path"][-1]
        self._run(q_grasp, q_grasp, pre, s.gripper_close_ctrl, s.close_s)
        left, right = self._contacts()
        notes.append(f"closed: contacts left={left} right={right}")
        self._follow(plan["lift_path"], s.gripper_close_ctrl, s.lift_s)
        self._run(plan["lift_path"][-1], plan["lift_path"][-1], s.gripper_close_ctrl, s.gripper_close_ctrl, 0.3)
        lift = self.object_height_m() - z0
        held = self._held(lift)
        notes.append(f"lifted: object up {lift * 1000:.1f} mm, held={held}")
        if not held:
            return ("not_lifted" if lift < 0.2 * s.lift_m else "dropped_lift"), lift, notes
        q_top = plan["lift_path"][-1]
        turn = np.zeros(7)
        turn[6] = np.deg2rad(s.rotate_deg)
        g = s.gripper_close_ctrl
        self._run(q_top, q_top + turn, g, g, s.rotate_s)
        self._run(q_top + turn, q_top - turn, g, g, 2 * s.rotate_s)
        self._run(q_top - turn, q_top, g, g, s.rotate_s)
        self._run(q_top, q_top, g, g, 0.3)
        lift = self.object_height_m() - z0
        held = self._held(lift)
        notes.append(f"rotated: object up {lift * 1000:.1f} mm, held={held}")
        return ("success" if held else "dropped_rotation"), lift, notes

    def _held(self, lift: float) -> bool:
        left, right = self._contacts()
        return bool(left and right and lift >= self.settings.held_fraction * self.settings.lift_m)


def execute_grasp(scene: GraspScene, grasps: list[Grasp], seed: int = 0) -> GraspOutcome:
    """Try the best reachable of ``grasps`` (sorted best first) on ``scene``'s true object.

    Returns
    -------
    GraspOutcome
        ``no_grasp`` when ``grasps`` is empty, ``unreachable`` when none of the first
        ``max_ik_grasps`` has an IK solution, else the simulated outcome.
    """
    t0 = time.perf_counter()
    mass = scene.object_mass_kg
    if not grasps:
        return GraspOutcome(False, "no_grasp", object_mass_kg=mass, seconds=time.perf_counter() - t0)
    rng = np.random.default_rng(seed)
    for i, grasp in enumerate(grasps[: scene.settings.max_ik_grasps]):
        plan = scene.solve_grasp(grasp, rng)
        if plan is None:
            continue
        reason, lift, notes = scene.run_trial(plan)
        log.info("%s: grasp %d (quality %.4f, width %.1f mm): %s; %s", scene.name, i, grasp.quality,
                 grasp.width_m * 1000, reason, "; ".join(notes))
        return GraspOutcome(reason == "success", reason, grasp.quality, i, lift, mass,
                            time.perf_counter() - t0, notes)
    return GraspOutcome(False, "unreachable", object_mass_kg=mass, seconds=time.perf_counter() - t0)
