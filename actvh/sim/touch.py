"""A touch: inverse kinematics to a start pose, a straight Cartesian line, contact detection
from joint torques, and the return.

Plan (:func:`plan_touch`): the finger tip's path is the segment from ``start = target -
start_offset * approach`` (5 cm) to ``target + beyond * approach`` (10 cm past it), in
waypoints every ``waypoint_m``; the finger axis points along ``approach`` (roll free). Each
waypoint is solved with :class:`actvh.sim.robot.ArmIK`, warm-started from the previous one.
The touch is *unreachable* when the start or any waypoint up to the target has no IK
solution, the joint path jumps (a branch switch), or an arm link (anything but the finger)
would collide with the table or object on the way to the target. Waypoints past the target
that have no solution shorten the overshoot instead (at least 1 cm must remain). A start whose
finger would lie in the table, or whose wrist would be beyond the arm's reach, is found unreachable
before any IK (the same outcome, without the solver's restarts: :func:`_start_unreachable`).

Execution (:func:`execute_touch`): the arm is put at the start pose (the move there is not
simulated) and follows the joint path, a cubic spline over the waypoints under a smooth
speed profile (``speed_m_s``), with computed-torque control
``tau = ID(q, qd, qdd_ref + Kp e + Kd de)`` (``Kp = w^2``, ``Kd = 2w``, ``w = gain_rad_s``),
the inverse dynamics from a contact-free copy of the model. The joint-torque "sensor" reads
the commanded torque plus Gaussian noise (``torque_noise_nm``). The free-motion model is the
torque the same controller needs on the planned path, ``ID(q, qd, qdd_ref)``, so the deviation
``tau_meas - ID(q, qd, qdd_ref) = M(q)(Kp e + Kd de) + noise`` stays near zero in free motion
and grows as soon as something stops the finger.

Contact detection: a one-sided CUSUM per joint on the deviation's magnitude in units of
``torque_unit_nm`` (protocol: threshold 1.25, drift 0.25), sampled at ``rate_hz``:
``S_j <- max(0, S_j + |r_j| / unit - drift)``, contact when any ``S_j > threshold``. At the
alarm the perceived contact is the finger tip from forward kinematics of the measured joints;
the true contact is where MuJoCo's first finger contact was. The arm then moves back along
the path to the start at ``return_speed_m_s`` (simulated) and is reset home.
"""

from __future__ import annotations

import copy
import time
from dataclasses import dataclass, field

import mujoco
import numpy as np
from scipy.interpolate import CubicSpline

OUTCOMES = ("contact", "no_contact", "unreachable", "timeout")


@dataclass
class TouchResult:
    """Outcome of one touch.

    Attributes:
        outcome: ``contact`` | ``no_contact`` (the path cleared the object) | ``unreachable``
            (no IK path, or an arm link would collide first) | ``timeout``.
        perceived_m: (3,) finger tip at detection, world metres, or None.
        true_m: (3,) first simulator contact of the finger, world metres, or None.
        error_mm: distance between them, mm (nan when either is missing).
        seconds: wall time of the touch.
        reason: a short human-readable explanation.
        touched: ``"object"`` or ``"table"`` (what the finger hit first), or None.
        detection_delay_s: simulated time from the first true contact to the alarm (nan if none).
        contact_force_n: normal force of the finger contact at the alarm, N (nan if none).
        q_contact: (7,) joints at the alarm (for pictures), or None.
        target_m, approach: the request (``approach`` normalised: the direction moved along).
        start_m: (3,) the finger tip at the start pose, world metres (``target_m - start_offset_m *
            approach``), or None when the finger did not move (unreachable) or the run timed out.
        path_end_m: (3,) where the tip's free motion ended, world metres: the perceived contact, or
            the end of the planned line (``target + beyond_m * approach``, shorter where its end had
            no IK solution) when nothing was met; None with ``start_m``. The segment
            ``start_m -> path_end_m`` is the path the tip swept through empty space
            (:mod:`actvh.free_space`).
    """

    outcome: str
    perceived_m: np.ndarray | None
    true_m: np.ndarray | None
    error_mm: float
    seconds: float
    reason: str = ""
    touched: str | None = None
    detection_delay_s: float = float("nan")
    contact_force_n: float = float("nan")
    q_contact: np.ndarray | None = None
    target_m: np.ndarray | None = None
    approach: np.ndarray | None = None
    extras: dict = field(default_factory=dict)
    start_m: np.ndarray | None = None
    path_end_m: np.ndarray | None = None


class Cusum:
    """Per-channel one-sided CUSUM on |r| (Page 1954): alarm when a sum exceeds ``threshold``.

    Args:
        channels: number of signals (7 joints).
        threshold, drift: in units of ``unit`` (protocol 1.25 and 0.25).
        unit: scale dividing the raw signal (N m per unit).
    """

    def __init__(self, channels: int, threshold: float, drift: float, unit: float = 1.0):
        self.threshold, self.drift, self.unit = float(threshold), float(drift), float(unit)
        self.sums = np.zeros(channels)

    def update(self, residual: np.ndarray) -> bool:
        """Feed one sample (channels,); True when the alarm fires."""
        self.sums = np.maximum(0.0, self.sums + np.abs(residual) / self.unit - self.drift)
        return bool(np.any(self.sums > self.threshold))


@dataclass
class TouchPlan:
    """Joint path of a touch. ``ok`` False means unreachable (``reason`` says why)."""

    ok: bool
    reason: str
    s_m: np.ndarray | None = None  # (w,) arc length of the waypoints from the start, m
    q: np.ndarray | None = None  # (w, 7) joints of the waypoints, rad
    s_target_m: float = 0.0
    start_m: np.ndarray | None = None
    direction: np.ndarray | None = None


def _validate(target_m, approach) -> tuple[np.ndarray, np.ndarray]:
    target = np.asarray(target_m, dtype=float).reshape(-1)
    direction = np.asarray(approach, dtype=float).reshape(-1)
    if target.shape != (3,) or not np.all(np.isfinite(target)):
        raise ValueError(f"touch: target_m must be 3 finite numbers (metres), got {target_m!r}")
    norm = np.linalg.norm(direction)
    if direction.shape != (3,) or not np.isfinite(norm) or norm < 1e-9:
        raise ValueError(f"touch: approach must be a non-zero 3-vector, got {approach!r}")
    return target, direction / norm


def _arm_collides(scene, q, scratch: mujoco.MjData) -> str | None:
    """Name of an arm-link geom touching the environment at joints q, else None."""
    m = scene.model
    scratch.qpos[:] = q
    mujoco.mj_kinematics(m, scratch)
    mujoco.mj_collision(m, scratch)
    tool = _tool_geom_ids(scene)
    arm_bodies = _arm_body_ids(scene)
    for i in range(scratch.ncon):
        c = scratch.contact[i]
        for g in (c.geom1, c.geom2):
            if m.geom_bodyid[g] in arm_bodies and g not in tool:
                return m.geom(g).name
    return None


def _arm_body_ids(scene) -> set[int]:
    """Ids of the arm's bodies (the finger's included), cached on the scene."""
    m = scene.model
    prefix = scene.arm.prefix
    return scene.cached("arm_bodies", lambda: {b for b in range(m.nbody) if m.body(b).name.startswith(prefix)})


def _tool_geom_ids(scene) -> set[int]:
    """Geom ids of the tool (the finger), cached on the scene."""
    m = scene.model
    return scene.cached("tool_geoms", lambda: {m.geom(g).id for g in scene.arm.tool_geoms})


def plan_touch(scene, target_m, approach, seed: int = 0) -> TouchPlan:
    """IK path of a touch (see the module docstring). Never raises for an unreachable touch.

    The start pose is solved from the ready posture, then from up to ``touch.ik_restarts``
    random postures (seeded); a start solution whose path collides is dropped and the next
    restart tried, so an elbow-down solution that hits the table does not hide an elbow-up one.
    """
    target, direction = _validate(target_m, approach)
    tc = scene.config["touch"]
    rng = np.random.default_rng(seed)
    start = target - tc["start_offset_m"] * direction
    ik = scene.ik
    why = _start_unreachable(scene, start, direction)
    if why is not None:  # no IK solution, or only ones whose finger starts in the table
        return TouchPlan(False, why)
    lo = np.where(np.isfinite(ik._lower), ik._lower, -np.pi)
    hi = np.where(np.isfinite(ik._upper), ik._upper, np.pi)
    reasons = []
    for attempt in range(int(tc["ik_restarts"]) + 1):
        guess = None if attempt == 0 else np.clip(ik.home_qpos + rng.normal(0.0, 0.8, 7), lo, hi)
        sol = ik.solve(start, direction, q_init=guess)
        if not sol.success:
            reasons.append(f"no IK solution at the start pose ({sol.position_error_m * 1000:.0f} mm off)")
            continue
        plan = _plan_from(scene, sol.q, start, direction)
        if plan.ok:
            return plan
        reasons.append(plan.reason)
    # report the most informative reason: a collision beats a missing IK solution
    hits = [r for r in reasons if "collide" in r or "contact" in r or "jump" in r or "target" in r]
    return TouchPlan(False, hits[0] if hits else reasons[0])


def _start_unreachable(scene, start_m: np.ndarray, direction: np.ndarray) -> str | None:
    """Why no start pose with the finger tip at ``start_m`` (3,) and its axis along the unit
    ``direction`` (3,) can begin a touch, found without IK; None when only the IK can tell.

    Shortcuts of :func:`plan_touch` that change no outcome. An IK solution puts the tip site within
    the solver's position tolerance of the start and the tool axis within its angle tolerance of
    the direction, so a point ``s`` behind the tip on the finger's axis lies within ``tol + s *
    angle_tol`` of where the nominal pose puts it. (1) When such a point of the finger is more than
    that (plus 1 mm) inside the table box, every solution starts in contact (:func:`_finger_in_table`).
    (2) When the wrist centre would lie beyond what the arm's links can reach, there is no solution
    (:class:`actvh.sim.robot.WristReach`). Both save the IK restarts such a start costs (5 solves,
    about 0.1 s each); on a small object most of the Act-VH policy's candidates end here.
    """
    if scene.arm.tool != "finger":
        return None
    ik = scene.ik
    tol, ang = float(ik.position_tolerance_m), float(ik.angle_tolerance_rad)
    table = _finger_in_table(scene, start_m, direction, tol, ang)
    if table is not None:
        depth, behind = table
        if behind == 0.0:
            return f"the start pose is {depth * 1000:.0f} mm inside the table"
        return f"the finger would start {depth * 1000:.0f} mm inside the table, {behind * 1000:.0f} mm behind the tip"
    from .robot import wrist_reach

    reach = scene.cached("wrist_reach", lambda: wrist_reach(scene.model, scene.arm, ik))
    if reach is not None:
        excess = reach.excess_m(start_m, direction, tol, ang)
        if excess > 1e-3:
            return f"no IK solution at the start pose (the wrist would be {excess * 1000:.0f} mm beyond its reach)"
    return None


def _finger_in_table(scene, start_m, direction, tol: float, ang: float) -> tuple[float, float] | None:
    """(depth, s): a point ``s`` metres behind the tip on the finger's axis, nominally ``depth`` metres
    inside the table box, deeper than ``tol + s * ang + 1 mm``; None when no such point exists.

    The points: every 5 mm along the part of the axis that the finger's rod (a capsule ending at
    the tip site) covers."""
    from .scene import TABLE

    def box():
        g = scene.model.geom(TABLE)
        rot = np.zeros(9)
        mujoco.mju_quat2Mat(rot, g.quat)
        return np.array(g.pos, dtype=float), rot.reshape(3, 3), np.array(g.size, dtype=float)

    centre, rot, half = scene.cached("table_box", box)
    behind = scene.cached("finger_axis", lambda: _finger_axis_samples(scene))
    points = np.asarray(start_m, dtype=float)[None] - behind[:, None] * np.asarray(direction, dtype=float)[None]
    local = (points - centre) @ rot
    depth = np.min(half - np.abs(local), axis=1)  # > 0 inside: the distance to the nearest face
    deep = np.flatnonzero(depth > tol + behind * ang + 1e-3)
    return None if not len(deep) else (float(depth[deep[0]]), float(behind[deep[0]]))


def _finger_axis_samples(scene) -> np.ndarray:
    """Distances (m) behind the tip site, every 5 mm, along the stretch of the tool axis inside the
    finger's rod: from the tip (0) to the rod capsule's far end (its radius past its segment)."""
    m = scene.model
    rod = m.geom(scene.arm.prefix + "finger_rod")
    site = m.site(scene.arm.tip_site)
    if m.geom_bodyid[rod.id] != m.site_bodyid[site.id] or rod.type[0] != mujoco.mjtGeom.mjGEOM_CAPSULE:
        return np.zeros(1)
    srot, grot = np.zeros(9), np.zeros(9)
    mujoco.mju_quat2Mat(srot, site.quat)
    mujoco.mju_quat2Mat(grot, rod.quat)
    axis = srot.reshape(3, 3) @ scene.ik.axis  # the tool axis in the finger's body frame
    ends = rod.pos[None] + np.array([[-1.0], [1.0]]) * rod.size[1] * grot.reshape(3, 3)[:, 2][None]
    rel = ends - site.pos[None]
    s = -(rel @ axis)  # behind the tip
    if np.linalg.norm(rel + s[:, None] * axis[None], axis=1).max() > 1e-9:
        return np.zeros(1)  # the rod is not on the tool axis: only the tip itself
    far = float(s.max() + rod.size[0])
    return np.append(np.arange(0.0, far, 0.005), far)


def _plan_from(scene, q_start, start, direction) -> TouchPlan:
    tc = scene.config["touch"]
    ik = scene.ik
    length = tc["start_offset_m"] + tc["beyond_m"]
    n = max(2, int(np.ceil(length / tc["waypoint_m"])) + 1)
    s = np.linspace(0.0, length, n)
    scratch = scene.cached("scratch", lambda: mujoco.MjData(scene.model))
    scratch.qpos[:] = q_start
    mujoco.mj_kinematics(scene.model, scratch)
    mujoco.mj_collision(scene.model, scratch)
    if scratch.ncon:
        c = scratch.contact[0]
        return TouchPlan(False, f"the start pose is in contact ({scene.model.geom(c.geom1).name} / "
                         f"{scene.model.geom(c.geom2).name})")
    qs = [q_start]
    for si in s[1:]:
        sol = ik.solve(start + si * direction, direction, q_init=qs[-1], max_iterations=60)
        jump = np.max(np.abs(sol.q - qs[-1]))
        if not sol.success or jump > 0.5:
            if si > tc["start_offset_m"] + 0.01:  # past the target: shorten the overshoot
                break
            why = "no IK solution" if not sol.success else f"a joint jump of {jump:.2f} rad"
            return TouchPlan(False, f"{why} {si - tc['start_offset_m']:+.3f} m from the target")
        qs.append(sol.q)
    s = s[: len(qs)]
    q = np.array(qs)
    for si, qi in zip(s, q):
        if si > tc["start_offset_m"] - 0.005:
            break
        hit = _arm_collides(scene, qi, scratch)
        if hit is not None:
            return TouchPlan(False, f"arm link {hit} would collide {tc['start_offset_m'] - si:.3f} m before the target")
    return TouchPlan(True, "", s_m=s, q=q, s_target_m=float(tc["start_offset_m"]), start_m=start, direction=direction)


def _profile(length: float, speed: float, ramp_s: float = 0.15):
    """Smooth arc-length profile s(t) over [0, length]: velocity ramps up and down with a
    cosine over ``ramp_s``. Returns (duration, f) with f(t) -> (s, sd, sdd)."""
    ramp_s = min(ramp_s, length / speed / 2)
    cruise = max(length - speed * ramp_s, 0.0) / speed  # each ramp covers speed*ramp/2
    duration = cruise + 2 * ramp_s

    def f(t):
        t = min(max(t, 0.0), duration)
        if t < ramp_s:
            x = t / ramp_s
            sd = speed * 0.5 * (1 - np.cos(np.pi * x))
            sdd = speed * 0.5 * np.pi / ramp_s * np.sin(np.pi * x)
            s = speed * 0.5 * (t - ramp_s / np.pi * np.sin(np.pi * x))
        elif t < ramp_s + cruise:
            sd, sdd = speed, 0.0
            s = speed * ramp_s / 2 + speed * (t - ramp_s)
        else:
            tt = t - ramp_s - cruise
            x = tt / ramp_s
            sd = speed * 0.5 * (1 + np.cos(np.pi * x))
            sdd = -speed * 0.5 * np.pi / ramp_s * np.sin(np.pi * x)
            s = speed * ramp_s / 2 + speed * cruise + speed * 0.5 * (tt + ramp_s / np.pi * np.sin(np.pi * x))
        return min(s, length), sd, sdd

    return duration, f


class _Controller:
    """Computed-torque joint control with the torque sensor and free-motion model."""

    def __init__(self, scene, gain: float, noise_nm: float, rng: np.random.Generator):
        m = scene.model
        self.mf, self.df = scene.cached("free_model", lambda: _free_model(m))
        self.kp, self.kd = gain ** 2, 2 * gain
        self.noise_nm, self.rng = noise_nm, rng
        self.lo, self.hi = m.actuator_ctrlrange[:, 0].copy(), m.actuator_ctrlrange[:, 1].copy()
        self._tmp = np.zeros(m.nv)

    def step(self, data, q_ref, qd_ref, qdd_ref) -> tuple[np.ndarray, np.ndarray]:
        """Command torques into data.ctrl; return (measured torque, deviation) (7,) N m."""
        e = q_ref - data.qpos
        ed = qd_ref - data.qvel
        fb = self.kp * e + self.kd * ed
        df = self.df
        df.qpos[:] = data.qpos
        df.qvel[:] = data.qvel
        df.qacc[:] = qdd_ref
        mujoco.mj_inverse(self.mf, df)
        tau_free = df.qfrc_inverse.copy()
        mujoco.mj_mulM(self.mf, df, self._tmp, fb)
        tau = np.clip(tau_free + self._tmp, self.lo, self.hi)
        data.ctrl[:] = tau
        measured = tau + self.rng.normal(0.0, self.noise_nm, tau.shape) if self.noise_nm > 0 else tau
        return measured, measured - tau_free


def _free_model(m: mujoco.MjModel) -> tuple[mujoco.MjModel, mujoco.MjData]:
    """A copy of ``m`` without constraints (contacts, limits) and its data: the inverse dynamics of
    free motion."""
    mf = copy.deepcopy(m)
    mf.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONSTRAINT)
    return mf, mujoco.MjData(mf)


def _finger_contact(scene, data):
    """(position (3,), normal force N, touched 'object'|'table') of the first finger contact, or None."""
    m = scene.model
    tool, arm_bodies = _tool_geom_ids(scene), _arm_body_ids(scene)
    table = m.geom("table").id
    force = np.zeros(6)
    for i in range(data.ncon):
        c = data.contact[i]
        if c.geom1 in tool or c.geom2 in tool:
            other = c.geom2 if c.geom1 in tool else c.geom1
            if other not in tool and m.geom_bodyid[other] not in arm_bodies:
                mujoco.mj_contactForce(m, data, i, force)
                return c.pos.copy(), float(abs(force[0])), "table" if other == table else "object"
    return None


class _JointPath:
    """The planned joint path: a natural cubic spline of the joints (7,) over the arc length s (m)."""

    def __init__(self, plan: TouchPlan):
        self.q = CubicSpline(plan.s_m, plan.q, axis=0, bc_type="natural")
        self.dq, self.ddq = self.q.derivative(1), self.q.derivative(2)
        self.length_m = float(plan.s_m[-1])

    def reference(self, s: float, sd: float, sdd: float):
        """Joint position, velocity and acceleration references (7,) at ``s`` moving at ``sd``, ``sdd``."""
        return self.q(s), self.dq(s) * sd, self.ddq(s) * sd ** 2 + self.dq(s) * sdd


@dataclass
class _Forward:
    """What the forward motion met."""

    alarm: tuple | None = None  # (time s, perceived tip (3,) m, joints (7,) rad, arc length m)
    first_contact: tuple | None = None  # (time s, position (3,) m, normal force N, touched)
    max_deviation_nm: float = 0.0
    timed_out: bool = False


def _move_and_detect(scene, path: _JointPath, ctrl: _Controller, wall_limit: float) -> _Forward:
    """Follow the path from its start until the torque alarm, the path's end or the wall-clock limit."""
    tc, cc = scene.config["touch"], scene.config["contact"]
    m, d = scene.model, scene.data
    duration, prof = _profile(path.length_m, tc["speed_m_s"])
    detector = Cusum(7, cc["threshold"], cc["drift"], cc["torque_unit_nm"])
    every = max(1, int(round(1.0 / (cc["rate_hz"] * m.opt.timestep))))
    tip = m.site(scene.arm.tip_site).id
    settle = 0.1
    t_end = settle + duration + 0.5
    out = _Forward()
    step = 0
    while d.time < t_end:
        s, sd, sdd = prof(d.time - settle)
        _, dev = ctrl.step(d, *path.reference(s, sd, sdd))
        if step % every == 0:
            out.max_deviation_nm = max(out.max_deviation_nm, float(np.max(np.abs(dev))))
            if detector.update(dev):
                out.alarm = (d.time, d.site_xpos[tip].copy(), d.qpos.copy(), s)
        mujoco.mj_step(m, d)
        step += 1
        if out.first_contact is None and d.ncon:
            fc = _finger_contact(scene, d)
            if fc is not None:
                out.first_contact = (d.time, *fc)
        if out.alarm is not None:
            break
        if step % 200 == 0 and time.perf_counter() > wall_limit:
            out.timed_out = True
            break
    return out


def _move_back(scene, path: _JointPath, ctrl: _Controller, s_alarm: float) -> float:
    """Simulate the return from the alarm back along the path to its start; the simulated seconds."""
    m, d = scene.model, scene.data
    back_len = max(float(s_alarm), 1e-3)
    back_dur, back = _profile(back_len, scene.config["touch"]["return_speed_m_s"], ramp_s=0.1)
    t_back = d.time
    hold_q = d.qpos.copy()
    while d.time - t_back < back_dur + 0.05:
        sb, sbd, sbdd = back(d.time - t_back)
        sb_path = s_alarm - sb
        # blend from the held pose (the finger against the surface) into the path
        q_ref = path.q(sb_path) + (hold_q - path.q(s_alarm)) * max(0.0, 1 - sb / back_len)
        ctrl.step(d, q_ref, -path.dq(sb_path) * sbd, np.zeros(m.nv))
        mujoco.mj_step(m, d)
    return float(d.time - t_back)


def _without_alarm(scene, plan: TouchPlan, path: _JointPath, direction: np.ndarray, fwd: _Forward, extras: dict,
                   result) -> TouchResult:
    """The outcome of a forward motion that ended without an alarm: ``no_contact`` or ``timeout``.

    ``direction`` is the touch's unit approach (the end of the line is ``start + length * direction``)."""
    end = plan.start_m + path.length_m * direction
    reached = np.linalg.norm(scene.data.site_xpos[scene.model.site(scene.arm.tip_site).id] - end)
    scene.set_arm(scene.arm.home_qpos)
    if reached > 0.01:
        return result("timeout", f"no contact detected but the finger stopped {reached * 1000:.0f} mm short "
                      "of the path's end", extras=extras)
    touched = None if fwd.first_contact is None else fwd.first_contact[3]
    why = "path cleared the object" if touched is None else \
        f"the finger touched the {touched} but the torques stayed under the threshold"
    return result("no_contact", why, touched=touched, extras=extras, start_m=plan.start_m.copy(), path_end_m=end)


def _with_alarm(scene, plan: TouchPlan, path: _JointPath, ctrl: _Controller, fwd: _Forward, extras: dict,
                result) -> TouchResult:
    """The outcome of a torque alarm (``contact``), after the simulated return."""
    t_alarm, perceived, q_alarm, s_alarm = fwd.alarm
    force_now = _finger_contact(scene, scene.data)
    extras["return_s"] = _move_back(scene, path, ctrl, s_alarm)
    scene.set_arm(scene.arm.home_qpos)
    path_kw = {"start_m": plan.start_m.copy(), "path_end_m": perceived.copy()}
    if fwd.first_contact is None:
        return result("contact", "torque alarm without a simulator contact (false alarm)",
                      perceived_m=perceived, q_contact=q_alarm, extras=extras, **path_kw)
    t_c, true_pos, _, touched = fwd.first_contact
    return result("contact", f"contact with the {touched}", perceived_m=perceived, true_m=true_pos,
                  error_mm=float(np.linalg.norm(perceived - true_pos) * 1000), touched=touched,
                  detection_delay_s=float(t_alarm - t_c),
                  contact_force_n=float("nan") if force_now is None else force_now[1],
                  q_contact=q_alarm, extras=extras, **path_kw)


def execute_touch(scene, target_m, approach, seed: int = 0) -> TouchResult:
    """Plan and simulate one touch (see the module docstring). Reproducible for a seed.

    Args:
        scene: a :class:`actvh.sim.scene.Scene`.
        target_m: (3,) target point, world metres.
        approach: (3,) direction of motion (from the start pose towards the target).
        seed: seeds the IK restarts and the torque-sensor noise.
    """
    t0 = time.perf_counter()
    target, direction = _validate(target_m, approach)
    tc = scene.config["touch"]

    def result(outcome, reason, **kw):
        return TouchResult(outcome=outcome, reason=reason, seconds=time.perf_counter() - t0,
                           target_m=target, approach=direction,
                           **{"perceived_m": None, "true_m": None, "error_mm": float("nan"), **kw})

    plan = plan_touch(scene, target, direction, seed=seed)
    if not plan.ok:
        return result("unreachable", plan.reason)
    path = _JointPath(plan)
    ctrl = _Controller(scene, tc["gain_rad_s"], tc["torque_noise_nm"], np.random.default_rng([seed, 1]))
    scene.set_arm(plan.q[0])
    fwd = _move_and_detect(scene, path, ctrl, wall_limit=t0 + float(tc["timeout_s"]))
    if fwd.timed_out:
        scene.set_arm(scene.arm.home_qpos)
        return result("timeout", f"wall-clock limit {tc['timeout_s']} s reached")
    extras = {"max_deviation_nm": fwd.max_deviation_nm, "planned_length_m": path.length_m,
              "sim_time_s": float(scene.data.time)}
    if fwd.alarm is None:
        return _without_alarm(scene, plan, path, direction, fwd, extras, result)
    return _with_alarm(scene, plan, path, ctrl, fwd, extras, result)
