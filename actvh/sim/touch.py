"""A touch: the robot's plan, the simulated transfer from home to the start pose, a straight
Cartesian line, contact detection from joint torques, and the return.

Plan (:class:`actvh.sim.planning.TouchPlanner`, the scene's ``planner``): only what the robot
knows decides. The planner owns a model of the arm and the table alone and checks a touch against
a :class:`actvh.sim.planning.RobotPicture` (the observed points and the current reconstruction),
never against the true object. The finger tip's path is the segment from ``start = target -
start_offset * approach`` (5 cm) to ``target + beyond * approach`` (10 cm past it), in waypoints
every ``waypoint_m``, the finger axis along ``approach`` (roll free), and before it the transfer
from the home posture, a straight line in joint space. An unplannable touch is ``unreachable``.

Execution (:func:`execute_touch`), in the true scene: the arm starts at home and follows
(1) the transfer, a minimum-jerk (quintic) joint profile whose fastest joint peaks at
``touch.transfer_speed_rad_s``, then (2) the line, a cubic spline over the waypoints under a
smooth speed profile (``speed_m_s``), both with computed-torque control
``tau = ID(q, qd, qdd_ref + Kp e + Kd de)`` (``Kp = w^2``, ``Kd = 2w``, ``w = gain_rad_s``),
the inverse dynamics from a contact-free copy of the model. The joint-torque "sensor" reads
the commanded torque plus Gaussian noise (``torque_noise_nm``). The free-motion model is the
torque the same controller needs on the planned path, ``ID(q, qd, qdd_ref)``, so the deviation
``tau_meas - ID(q, qd, qdd_ref) = M(q)(Kp e + Kd de) + noise`` stays near zero in free motion
and grows as soon as something stops the arm.

Contact detection: one one-sided CUSUM per joint over both phases on the deviation's magnitude
in units of ``torque_unit_nm`` (protocol: threshold 1.25, drift 0.25), sampled at ``rate_hz``:
``S_j <- max(0, S_j + |r_j| / unit - drift)``, an alarm when any ``S_j > threshold``. At the
alarm, what the simulator's first contact involved decides: the finger (tip, rod or adapter) met
the object or the table -> ``contact`` (perceived: the finger tip from forward kinematics of the
measured joints; true: where MuJoCo's first finger contact was); an arm link met something first
-> ``blocked`` (nothing perceived). ``extras["phase"]`` says where (``"transfer"`` or ``"line"``).
After a line alarm the arm moves back along the path to the start at ``return_speed_m_s``
(simulated); after any outcome it is reset home.
"""

from __future__ import annotations

import copy
import time
from dataclasses import dataclass, field

import mujoco
import numpy as np
from scipy.interpolate import CubicSpline

from .planning import RobotPicture, TouchPlan, validate_request
from .robot import ARM_DOF

OUTCOMES = ("contact", "no_contact", "blocked", "unreachable", "timeout")
#: Seconds of each cosine ramp (speeding up, slowing down) of a transfer leg.
TRANSFER_RAMP_S = 0.5


@dataclass
class TouchResult:
    """Outcome of one touch.

    Attributes:
        outcome: ``contact`` (the alarm fired and the finger met the object or the table first, on
            the transfer or the line) | ``no_contact`` (the line cleared the object) | ``blocked``
            (the alarm fired and an arm link other than the finger met something first; nothing is
            perceived, never add it to a cloud) | ``unreachable`` (the robot's planner found no path,
            :class:`actvh.sim.planning.TouchPlanner`) | ``timeout``.
        perceived_m: (3,) finger tip at detection, world metres, or None.
        true_m: (3,) first simulator contact (of the finger; of the link when ``blocked``), world
            metres, or None.
        error_mm: distance between them, mm (nan when either is missing).
        seconds: wall time of the touch.
        reason: a short human-readable explanation (a ``blocked`` one names the link and the phase).
        touched: ``"object"`` or ``"table"`` (what the finger, or the blocking link, hit first), or None.
        detection_delay_s: simulated time from the first true contact to the alarm (nan if none).
        contact_force_n: normal force of the finger contact at the alarm, N (nan if none).
        q_contact: (7,) joints at the alarm (for pictures), or None.
        target_m, approach: the request (``approach`` normalised: the direction moved along); after
            an alarm on the transfer ``approach`` is the tip's direction of motion at the alarm.
        start_m: (3,) the finger tip at the start pose, world metres (``target_m - start_offset_m *
            approach``), or None when the line was not run (unreachable, an alarm on the transfer,
            ``blocked``) or the run timed out.
        path_end_m: (3,) where the tip's free motion ended, world metres: the perceived contact, or
            the end of the planned line (``target + beyond_m * approach``, shorter where its end had
            no IK solution) when nothing was met; None with ``start_m``. The segment
            ``start_m -> path_end_m`` is the path the tip swept through empty space
            (:mod:`actvh.shape.free_space`).
        extras: ``phase`` (``"transfer"`` | ``"line"``), ``transfer_s``, ``transfer_wall_s``,
            ``link``/``geom`` of the first contact, ... (:func:`execute_touch`).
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
        self.rising = np.zeros(channels, dtype=int)  # samples since each sum was last zero

    def update(self, residual: np.ndarray) -> bool:
        """Feed one sample (channels,); True when the alarm fires."""
        self.sums = np.maximum(0.0, self.sums + np.abs(residual) / self.unit - self.drift)
        self.rising = np.where(self.sums > 0.0, self.rising + 1, 0)
        return bool(np.any(self.sums > self.threshold))

    def rise_samples(self) -> int:
        """How many samples the channels over the threshold have been rising since their sums were last zero
        (the longest of them; 0 without an alarm): how long the force built up before the alarm (a firm
        contact builds it fast, a yielding one slowly)."""
        over = np.flatnonzero(self.sums > self.threshold)
        return int(self.rising[over].max()) if len(over) else 0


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
        self._tmp, self._fb = np.zeros(m.nv), np.zeros(m.nv)

    def step(self, data, q_ref, qd_ref, qdd_ref) -> tuple[np.ndarray, np.ndarray]:
        """Command torques into data.ctrl; return (measured torque, deviation) (7,) N m.

        The arm's joints are the model's first :data:`ARM_DOF` (a free object's joint, when the scene has
        one, comes after them: a tree of its own, so the arm's inverse dynamics do not depend on it)."""
        n = ARM_DOF
        e = q_ref - data.qpos[:n]
        ed = qd_ref - data.qvel[:n]
        self._fb[:n] = self.kp * e + self.kd * ed
        df = self.df
        df.qpos[:] = data.qpos
        df.qvel[:] = data.qvel
        df.qacc[:] = 0.0
        df.qacc[:n] = qdd_ref
        mujoco.mj_inverse(self.mf, df)
        tau_free = df.qfrc_inverse[:n].copy()
        mujoco.mj_mulM(self.mf, df, self._tmp, self._fb)
        tau = np.clip(tau_free + self._tmp[:n], self.lo, self.hi)
        data.ctrl[:] = tau
        measured = tau + self.rng.normal(0.0, self.noise_nm, tau.shape) if self.noise_nm > 0 else tau
        return measured, measured - tau_free


def _free_model(m: mujoco.MjModel) -> tuple[mujoco.MjModel, mujoco.MjData]:
    """A copy of ``m`` without constraints (contacts, limits) and its data: the inverse dynamics of
    free motion."""
    mf = copy.deepcopy(m)
    mf.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONSTRAINT)
    return mf, mujoco.MjData(mf)


def _arm_body_ids(scene) -> set[int]:
    """Ids of the arm's bodies (the finger's included) in the scene's model, cached on the scene."""
    m = scene.model
    prefix = scene.arm.prefix
    return scene.cached("arm_bodies", lambda: {b for b in range(m.nbody) if m.body(b).name.startswith(prefix)})


def _tool_geom_ids(scene) -> set[int]:
    """Geom ids of the tool (the finger) in the scene's model, cached on the scene."""
    m = scene.model
    return scene.cached("tool_geoms", lambda: {m.geom(g).id for g in scene.arm.tool_geoms})


def plan_touch(scene, target_m, approach, seed: int = 0, picture: RobotPicture | None = None) -> TouchPlan:
    """The plan of ``scene.planner`` (:meth:`actvh.sim.planning.TouchPlanner.plan`): against ``picture``,
    never the scene's object. Never raises for an unreachable touch."""
    return scene.planner.plan(target_m, approach, picture, seed=seed)


@dataclass
class _Contact:
    """The simulator's first contact of the arm with the world in one phase."""

    time_s: float
    position_m: np.ndarray  # (3,) world metres
    force_n: float  # normal force
    touched: str  # "object" | "table"
    geom: str  # the arm's geom in contact
    link: str  # its body
    by_finger: bool  # the geom is the finger's (tip, rod or adapter)


def _arm_contacts(scene, data):
    """The contacts (in MuJoCo's order) between a geom of the arm and the world, as :class:`_Contact`.

    The arm's geoms never collide with each other, so each contact has one arm geom at most."""
    m = scene.model
    tool, arm_bodies = _tool_geom_ids(scene), _arm_body_ids(scene)
    table = m.geom("table").id
    force = np.zeros(6)
    for i in range(data.ncon):
        c = data.contact[i]
        g1_arm, g2_arm = m.geom_bodyid[c.geom1] in arm_bodies, m.geom_bodyid[c.geom2] in arm_bodies
        if g1_arm == g2_arm:
            continue
        own, other = (c.geom1, c.geom2) if g1_arm else (c.geom2, c.geom1)
        mujoco.mj_contactForce(m, data, i, force)
        yield _Contact(time_s=float(data.time), position_m=c.pos.copy(), force_n=float(abs(force[0])),
                       touched="table" if other == table else "object", geom=m.geom(own).name,
                       link=m.body(m.geom_bodyid[own]).name, by_finger=own in tool)


def _arm_contact(scene, data) -> _Contact | None:
    """The first contact between a geom of the arm and the world, or None."""
    return next(_arm_contacts(scene, data), None)


def _finger_contact(scene, data) -> _Contact | None:
    """The first contact between the finger (tip, rod or adapter) and the world, or None."""
    return next((c for c in _arm_contacts(scene, data) if c.by_finger), None)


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
    """What one phase of the forward motion met."""

    alarm: tuple | None = None  # (time s, perceived tip (3,) m, joints (7,) rad, arc length m or None)
    first_contact: _Contact | None = None
    max_deviation_nm: float = 0.0
    timed_out: bool = False
    rise_s: float = float("nan")  # how long the alarmed CUSUM sum rose before the alarm (simulated s)


class _Detector:
    """The CUSUM of both phases, sampled at ``contact.rate_hz``, and the wall-clock limit."""

    def __init__(self, scene, wall_limit: float):
        cc = scene.config["contact"]
        self.cusum = Cusum(7, cc["threshold"], cc["drift"], cc["torque_unit_nm"])
        self.every = max(1, int(round(1.0 / (cc["rate_hz"] * scene.model.opt.timestep))))
        self.wall_limit = wall_limit
        self.steps = 0

    def step(self, scene, dev: np.ndarray, out: _Forward) -> bool:
        """Feed the deviation (7,) N m of the step about to be taken; True at the alarm."""
        fired = False
        if self.steps % self.every == 0:
            out.max_deviation_nm = max(out.max_deviation_nm, float(np.max(np.abs(dev))))
            fired = self.cusum.update(dev)
            if fired:
                out.rise_s = self.cusum.rise_samples() * self.every * float(scene.model.opt.timestep)
        self.steps += 1
        return fired

    def after(self, scene, out: _Forward) -> bool:
        """After a simulator step: note the first contact; True when the wall-clock limit is passed."""
        d = scene.data
        if out.first_contact is None and d.ncon:
            out.first_contact = _arm_contact(scene, d)
        if self.steps % 200 == 0 and time.perf_counter() > self.wall_limit:
            out.timed_out = True
        return out.timed_out


def _transfer(scene, corners: np.ndarray, ctrl: "_Controller", det: _Detector) -> _Forward:
    """Simulate the transfer through ``corners`` (k, 7) rad, each leg a straight joint line from rest to
    rest whose fastest joint moves at ``touch.transfer_speed_rad_s`` (cosine ramps of
    :data:`TRANSFER_RAMP_S`), until the alarm, the last corner or the wall-clock limit.

    ``_Forward.alarm`` carries the leg's joint change (7,) rad last (the tip moves along ``J(q) @ it``)."""
    m, d = scene.model, scene.data
    tip = m.site(scene.arm.tip_site).id
    speed = float(scene.config["touch"]["transfer_speed_rad_s"])
    out = _Forward()
    for qa, qb in zip(corners[:-1], corners[1:]):
        delta = qb - qa
        span = float(np.max(np.abs(delta)))
        if span < 1e-9:
            continue
        duration, prof = _profile(span, speed, ramp_s=TRANSFER_RAMP_S)
        t0 = d.time
        while d.time - t0 < duration:
            u, ud, udd = prof(d.time - t0)
            _, dev = ctrl.step(d, qa + delta * (u / span), delta * (ud / span), delta * (udd / span))
            if det.step(scene, dev, out):
                out.alarm = (d.time, d.site_xpos[tip].copy(), d.qpos[:ARM_DOF].copy(), delta)
            mujoco.mj_step(m, d)
            if det.after(scene, out) or out.alarm is not None:
                return out
    return out


def _move_and_detect(scene, path: _JointPath, ctrl: "_Controller", det: _Detector) -> _Forward:
    """Follow the line from its start (after a 0.1 s hold) until the alarm, its end or the wall-clock limit."""
    tc = scene.config["touch"]
    m, d = scene.model, scene.data
    duration, prof = _profile(path.length_m, tc["speed_m_s"])
    tip = m.site(scene.arm.tip_site).id
    settle = 0.1
    t0 = d.time
    out = _Forward()
    while d.time - t0 < settle + duration + 0.5:
        s, sd, sdd = prof(d.time - t0 - settle)
        _, dev = ctrl.step(d, *path.reference(s, sd, sdd))
        if det.step(scene, dev, out):
            out.alarm = (d.time, d.site_xpos[tip].copy(), d.qpos[:ARM_DOF].copy(), s)
        mujoco.mj_step(m, d)
        if det.after(scene, out) or out.alarm is not None:
            break
    return out


def _move_back(scene, path: _JointPath, ctrl: "_Controller", s_alarm: float) -> float:
    """Simulate the return from the alarm back along the path to its start; the simulated seconds."""
    m, d = scene.model, scene.data
    back_len = max(float(s_alarm), 1e-3)
    back_dur, back = _profile(back_len, scene.config["touch"]["return_speed_m_s"], ramp_s=0.1)
    t_back = d.time
    hold_q = d.qpos[:ARM_DOF].copy()
    while d.time - t_back < back_dur + 0.05:
        sb, sbd, sbdd = back(d.time - t_back)
        sb_path = s_alarm - sb
        # blend from the held pose (the finger against the surface) into the path
        q_ref = path.q(sb_path) + (hold_q - path.q(s_alarm)) * max(0.0, 1 - sb / back_len)
        ctrl.step(d, q_ref, -path.dq(sb_path) * sbd, np.zeros(ARM_DOF))
        mujoco.mj_step(m, d)
    return float(d.time - t_back)


def _without_alarm(scene, plan: TouchPlan, path: _JointPath, fwd: _Forward, extras: dict, result) -> TouchResult:
    """The outcome of a line that ended without an alarm: ``no_contact`` or ``timeout``."""
    end = plan.start_m + path.length_m * plan.direction
    reached = np.linalg.norm(scene.data.site_xpos[scene.model.site(scene.arm.tip_site).id] - end)
    scene.set_arm(scene.arm.home_qpos)
    if reached > 0.01:
        return result("timeout", f"no contact detected but the finger stopped {reached * 1000:.0f} mm short "
                      "of the path's end", extras=extras)
    fc = fwd.first_contact
    touched = None if fc is None else fc.touched
    if fc is None:
        why = "path cleared the object"
    elif fc.by_finger:
        why = f"the finger touched the {touched} but the torques stayed under the threshold"
    else:
        why = f"arm link {fc.link} touched the {touched} but the torques stayed under the threshold"
    return result("no_contact", why, touched=touched if fc is None or fc.by_finger else None, extras=extras,
                  start_m=plan.start_m.copy(), path_end_m=end)


def _with_alarm(scene, plan: TouchPlan, path: _JointPath, ctrl: "_Controller", fwd: _Forward, phase: str,
                extras: dict, result) -> TouchResult:
    """The outcome of a torque alarm in ``phase`` (``"transfer"`` or ``"line"``): ``contact`` or ``blocked``."""
    t_alarm, perceived, q_alarm, along = fwd.alarm
    force_now = _finger_contact(scene, scene.data)
    approach = plan.direction
    if phase == "transfer":  # the disc is oriented by the motion: the tip's velocity on the joint line
        jac = np.zeros((3, scene.model.nv))
        mujoco.mj_jacSite(scene.model, scene.data, jac, None, scene.model.site(scene.arm.tip_site).id)
        v = jac[:, :ARM_DOF] @ along
        if np.linalg.norm(v) > 1e-9:
            approach = v / np.linalg.norm(v)
    else:
        extras["return_s"] = _move_back(scene, path, ctrl, along)
    scene.set_arm(scene.arm.home_qpos)
    path_kw = {"start_m": plan.start_m.copy(), "path_end_m": perceived.copy()} if phase == "line" else {}
    fc = fwd.first_contact
    if fc is None:
        return result("contact", f"torque alarm on the {phase} without a simulator contact (false alarm)",
                      perceived_m=perceived, q_contact=q_alarm, approach=approach, extras=extras, **path_kw)
    extras.update(link=fc.link, geom=fc.geom)
    delay = float(t_alarm - fc.time_s)
    if not fc.by_finger:
        return result("blocked", f"arm link {fc.link} ({fc.geom}) hit the {fc.touched} on the {phase}",
                      true_m=fc.position_m, touched=fc.touched, detection_delay_s=delay, q_contact=q_alarm,
                      approach=approach, extras=extras)
    return result("contact", f"contact with the {fc.touched}" + (" on the transfer" if phase == "transfer" else ""),
                  perceived_m=perceived, true_m=fc.position_m,
                  error_mm=float(np.linalg.norm(perceived - fc.position_m) * 1000), touched=fc.touched,
                  detection_delay_s=delay, contact_force_n=float("nan") if force_now is None else force_now.force_n,
                  q_contact=q_alarm, approach=approach, extras=extras, **path_kw)


def execute_touch(scene, target_m, approach, seed: int = 0, picture: RobotPicture | None = None) -> TouchResult:
    """Plan and simulate one touch (see the module docstring). Reproducible for a seed.

    Args:
        scene: a :class:`actvh.sim.scene.Scene`.
        target_m: (3,) target point, world metres.
        approach: (3,) direction of motion (from the start pose towards the target).
        seed: seeds the torque-sensor noise (the path is the seed-0 plan that reachable judged: TouchPlanner.planned).
        picture: what the robot knows of the object (:class:`actvh.sim.planning.RobotPicture`), which
            the plan is checked against, or None (the robot and the table only).

    Returns:
        :class:`TouchResult`. ``extras``: ``phase`` (``"transfer"`` | ``"line"``: where the touch
        ended), ``transfer_s`` (simulated seconds of the transfer), ``transfer_wall_s`` (its wall
        time), ``max_deviation_nm``, ``planned_length_m``, ``sim_time_s``, after an alarm
        ``alarm_rise_s`` (how long, in simulated seconds, the alarmed joint's CUSUM sum had been rising:
        the robot's own force-profile reading, :meth:`Cusum.rise_samples`), and after an alarm with a
        simulator contact ``link`` and ``geom`` (the arm's body and geom of the first contact), after
        a line alarm ``return_s``.
    """
    t0 = time.perf_counter()
    target, direction = validate_request(target_m, approach)
    tc = scene.config["touch"]

    def result(outcome, reason, **kw):
        kw.setdefault("approach", direction)
        return TouchResult(outcome=outcome, reason=reason, seconds=time.perf_counter() - t0, target_m=target,
                           **{"perceived_m": None, "true_m": None, "error_mm": float("nan"), **kw})

    # the very plan the policy's reachability check accepted (seed 0), not a new draw of the IK restarts:
    # a candidate judged reachable is then executed along that path
    plan = scene.planner.planned(target, direction, picture)
    if not plan.ok:
        return result("unreachable", plan.reason)
    path = _JointPath(plan)
    ctrl = _Controller(scene, tc["gain_rad_s"], tc["torque_noise_nm"], np.random.default_rng([seed, 1]))
    det = _Detector(scene, wall_limit=t0 + float(tc["timeout_s"]))
    scene.set_arm(plan.q_transfer[0])
    tw = time.perf_counter()
    fwd = _transfer(scene, plan.q_transfer, ctrl, det)
    extras = {"phase": "transfer", "transfer_s": float(scene.data.time), "transfer_wall_s": time.perf_counter() - tw,
              "planned_length_m": path.length_m}
    if not fwd.timed_out and fwd.alarm is None:
        max_dev = fwd.max_deviation_nm
        fwd = _move_and_detect(scene, path, ctrl, det)
        fwd.max_deviation_nm = max(fwd.max_deviation_nm, max_dev)
        extras["phase"] = "line"
    extras.update(max_deviation_nm=fwd.max_deviation_nm, sim_time_s=float(scene.data.time))
    if fwd.alarm is not None:
        extras["alarm_rise_s"] = fwd.rise_s
    if fwd.timed_out:
        scene.set_arm(scene.arm.home_qpos)
        return result("timeout", f"wall-clock limit {tc['timeout_s']} s reached on the {extras['phase']}",
                      extras=extras)
    if fwd.alarm is None:
        return _without_alarm(scene, plan, path, fwd, extras, result)
    return _with_alarm(scene, plan, path, ctrl, fwd, extras["phase"], extras, result)
