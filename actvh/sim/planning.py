"""The robot's own touch planner: only what the robot knows decides whether a touch is made.

A real robot knows its kinematics, the table, what it has observed of the object (the camera
cloud, the touch discs) and its current reconstruction; it does not know the true object.
:class:`TouchPlanner` owns a MuJoCo model of the arm with the finger and the table only (built by
the same :func:`actvh.sim.world.new_spec` and :func:`actvh.sim.world.add_arm` as the true scene,
no object, no camera) and checks a touch against a :class:`RobotPicture` of the object.

A touch (world metres): the finger tip moves from its home pose to the start ``start = target -
start_offset_m * approach`` (the *transfer*: a straight line in joint space from
:data:`actvh.sim.robot.HOME_QPOS` to the start joints), then along the straight *line* to
``target + beyond_m * approach`` (waypoints every ``waypoint_m``, the finger axis along the
approach, roll free). The plan is unreachable when

* the start has no IK solution (from the ready posture and ``touch.ik_restarts`` seeded random
  postures), a waypoint up to the target has none or the joints jump (> 0.5 rad, a branch switch);
  waypoints past the target without a solution shorten the overshoot instead;
* the finger would start in the table, or the wrist beyond its reach (found without IK,
  :meth:`TouchPlanner._start_unreachable`);
* the finger at the start pose (its axis from the tip to the rod's far end, nominal pose) comes
  closer than ``finger_radius_m + touch.finger_margin_m`` to a picture point, or its rod's cross
  section reaches into an occupied voxel of the reconstruction;
* on the line, from the start to 5 mm before the target, an arm link other than the finger
  touches the table or comes within ``touch.link_clearance_m`` of a picture point (of an occupied
  voxel: within half a voxel plus that clearance, per axis);
* on the transfer (checked every :data:`TRANSFER_CHECK_RAD` of joint motion) any part of the arm,
  the finger included, touches the table or comes as close to the picture (the finger: its radius
  plus ``finger_margin_m`` from a point).

A start solution whose path fails is dropped and the next restart tried. The arm links are
represented by points sampled once per planner on their collision geometry (the convex hull
MuJoCo collides, surface and inside, every :data:`LINK_SAMPLE_M`), moved with the bodies' poses
and queried against k-d trees of the picture.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from functools import cached_property

import mujoco
import numpy as np
import trimesh
from scipy.spatial import ConvexHull, cKDTree

from ..shape import uncertainty
from ..core.frame import to_metres
from .config import resolve_sim_config
from .robot import TRANSFER_QPOS, ArmIK, wrist_reach
from .world import TABLE, add_arm, new_spec

#: Spacing (m) of the points sampled on each arm link's collision geometry (surface and inside).
LINK_SAMPLE_M = 0.01
#: Largest joint step (rad) between the transfer's checked postures.
TRANSFER_CHECK_RAD = 0.05
#: Largest joint change (rad) between neighbouring waypoints of the line (a bigger one is a branch switch).
MAX_JOINT_JUMP_RAD = 0.5
#: How many planners :meth:`TouchPlanner.for_config` keeps (one per distinct ``sim`` config).
_PLANNER_CACHE_SIZE = 4
_PLANNERS: dict[str, "TouchPlanner"] = {}


@dataclass(eq=False)
class RobotPicture:
    """What the robot knows of the object at one decision (world frame, metres).

    Attributes:
        points_m: (n, 3) observed points: the camera cloud and the touch discs' points.
        occupied_m: (m, 3) centres of the current reconstruction's occupied voxels, or None.
        voxel_m: edge length of those voxels, metres (0 when there are none).

    The k-d trees the planner queries are built on first use and kept with the picture, so build
    one picture per decision and pass it to every plan of that decision.
    """

    points_m: np.ndarray
    occupied_m: np.ndarray | None = None
    voxel_m: float = 0.0
    _checked: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        self.points_m = np.asarray(self.points_m, dtype=float).reshape(-1, 3)
        if self.occupied_m is not None:
            self.occupied_m = np.asarray(self.occupied_m, dtype=float).reshape(-1, 3)
            if not len(self.occupied_m):
                self.occupied_m = None
        self.voxel_m = float(self.voxel_m) if self.occupied_m is not None else 0.0
        if self.occupied_m is not None and not self.voxel_m > 0:
            raise ValueError(f"RobotPicture: voxel_m must be > 0 with occupied voxels, got {self.voxel_m}")
        if not (np.isfinite(self.points_m).all() and (self.occupied_m is None or np.isfinite(self.occupied_m).all())):
            raise ValueError("RobotPicture: points_m and occupied_m must be finite (metres)")

    @classmethod
    def from_grid(cls, points_m, occupied, frame, bounds: float) -> "RobotPicture":
        """The picture of observed ``points_m`` (n, 3) m and a reconstruction's occupancy grid.

        Args:
            points_m: (n, 3) observed points, world metres.
            occupied: (R, R, R) bool occupancy in the network's normalised frame, spanning
                ``[-bounds, bounds]^3`` (index order x, y, z, as :func:`actvh.shape.uncertainty.voxel_centres`).
            frame: the :class:`actvh.igr.NormFrame` (``x_norm = (x_m - centre_m) * scale``).
            bounds: half the grid's edge, normalised units.
        """
        occupied = np.asarray(occupied, dtype=bool)
        if occupied.ndim != 3 or len(set(occupied.shape)) != 1:
            raise ValueError(f"RobotPicture.from_grid: occupied must be an (R, R, R) grid, got shape {occupied.shape}")
        resolution = occupied.shape[0]
        idx = np.argwhere(occupied)
        centres = to_metres(uncertainty.voxel_centres(idx, resolution, bounds), frame)
        return cls(points_m=points_m, occupied_m=centres, voxel_m=2.0 * bounds / resolution / float(frame.scale))

    @cached_property
    def _point_tree(self) -> cKDTree | None:
        return cKDTree(self.points_m) if len(self.points_m) else None

    @cached_property
    def _voxel_tree(self) -> cKDTree | None:
        return None if self.occupied_m is None else cKDTree(self.occupied_m)

    @cached_property
    def box_m(self) -> tuple[np.ndarray, np.ndarray] | None:
        """((3,), (3,)) lower and upper corner of everything in the picture (voxels whole), or None if empty."""
        parts = [self.points_m] if len(self.points_m) else []
        if self.occupied_m is not None:
            parts += [self.occupied_m - self.voxel_m / 2, self.occupied_m + self.voxel_m / 2]
        if not parts:
            return None
        allp = np.concatenate(parts)
        return allp.min(axis=0), allp.max(axis=0)

    def point_distances(self, x_m: np.ndarray, upper_m: float) -> np.ndarray:
        """(k,) distance (m) from each of ``x_m`` (k, 3) m to its nearest observed point; inf beyond ``upper_m``."""
        x_m = np.asarray(x_m, dtype=float).reshape(-1, 3)
        if self._point_tree is None:
            return np.full(len(x_m), np.inf)
        return self._point_tree.query(x_m, distance_upper_bound=upper_m)[0]

    def voxel_distances(self, x_m: np.ndarray, upper_m: float) -> np.ndarray:
        """(k,) per-axis (Chebyshev) distance (m) from each of ``x_m`` (k, 3) m to its nearest occupied
        voxel's centre (below ``voxel_m / 2``: inside the voxel); inf beyond ``upper_m``."""
        x_m = np.asarray(x_m, dtype=float).reshape(-1, 3)
        if self._voxel_tree is None:
            return np.full(len(x_m), np.inf)
        return self._voxel_tree.query(x_m, p=np.inf, distance_upper_bound=upper_m)[0]

    def within(self, centre_m: np.ndarray, radius_m: float) -> bool:
        """Whether a point or a voxel's cube of the picture may lie within ``radius_m`` of ``centre_m`` (3,) m."""
        if np.isfinite(self.point_distances(centre_m, radius_m)).any():
            return True
        return self._voxel_tree is not None and bool(np.isfinite(self._voxel_tree.query(
            centre_m, distance_upper_bound=radius_m + self.voxel_m * np.sqrt(3) / 2)[0]))

    def near(self, x_m: np.ndarray, clearance_m: float) -> str | None:
        """What of the picture lies within ``clearance_m`` of a point of ``x_m`` (k, 3) m: ``"an observed
        point"``, ``"an occupied voxel"`` (a voxel's cube grown by ``clearance_m`` per axis contains the
        point) or None."""
        if np.isfinite(self.point_distances(x_m, clearance_m)).any():
            return "an observed point"
        if np.isfinite(self.voxel_distances(x_m, self.voxel_m / 2 + clearance_m)).any():
            return "an occupied voxel"
        return None


@dataclass
class TouchPlan:
    """Joint path of a touch. ``ok`` False means unreachable (``reason`` says why).

    Attributes:
        ok, reason: whether the touch can be made; why not.
        s_m: (w,) arc length of the line's waypoints from the start, m.
        q: (w, 7) joints of the waypoints, rad (joint 7, the finger's roll, shifted to start as in
            :data:`actvh.sim.robot.TRANSFER_QPOS`; the other unlimited joints within pi of it).
        s_target_m: arc length of the target on the line, m.
        start_m, direction: (3,) the tip's start, world metres, and the unit approach.
        q_transfer: (3, 7) the transfer's corners, rad: home, :data:`actvh.sim.robot.TRANSFER_QPOS`
            and ``q[0]``; each leg a straight line in joint space, from rest to rest.
    """

    ok: bool
    reason: str
    s_m: np.ndarray | None = None
    q: np.ndarray | None = None
    s_target_m: float = 0.0
    start_m: np.ndarray | None = None
    direction: np.ndarray | None = None
    q_transfer: np.ndarray | None = None


def validate_request(target_m, approach) -> tuple[np.ndarray, np.ndarray]:
    """(target (3,) m, unit approach (3,)) of a touch request; ``ValueError`` naming the bad one."""
    target = np.asarray(target_m, dtype=float).reshape(-1)
    direction = np.asarray(approach, dtype=float).reshape(-1)
    if target.shape != (3,) or not np.all(np.isfinite(target)):
        raise ValueError(f"touch: target_m must be 3 finite numbers (metres), got {target_m!r}")
    norm = np.linalg.norm(direction)
    if direction.shape != (3,) or not np.isfinite(norm) or norm < 1e-9:
        raise ValueError(f"touch: approach must be a non-zero 3-vector, got {approach!r}")
    return target, direction / norm


@dataclass
class _Part:
    """Points sampled on one part of the arm: (k, 3) in its body's frame, and how close the picture may come."""

    body: int
    name: str
    points_body: np.ndarray
    clearance_m: float
    centre_body: np.ndarray = field(default_factory=lambda: np.zeros(3))
    radius_m: float = 0.0


#: seed-0 plans a planner keeps (a step's candidates: the policy checks them, the episode executes them)
_RECENT_PLANS = 256


class TouchPlanner:
    """The robot's touch planner: the arm, the finger and the table, never the object.

    Args:
        sim_config: the ``sim:`` config block (completed with the defaults); the planner uses its
            ``table``, ``robot`` and ``touch`` blocks.

    Attributes:
        config: the resolved ``sim`` block.
        model: the robot's MuJoCo model (arm, finger, table); arm: its :class:`actvh.sim.robot.ArmInfo`;
        ik: the finger tip's :class:`actvh.sim.robot.ArmIK`.
    """

    def __init__(self, sim_config: dict | None = None):
        self.config = resolve_sim_config(sim_config)
        spec = new_spec("robot_planner", self.config)
        self.arm = add_arm(spec, self.config)
        try:
            self.model = spec.compile()
        except Exception as err:  # mujoco raises ValueError with the compiler message
            raise ValueError(f"TouchPlanner: MuJoCo could not compile the robot model: {err}") from err
        self.ik = ArmIK(self.model, self.arm.tip_site, self.arm.ready_qpos)
        self._data = mujoco.MjData(self.model)
        m = self.model
        self._arm_bodies = {b for b in range(m.nbody) if m.body(b).name.startswith(self.arm.prefix)}
        self._tool = {m.geom(g).id for g in self.arm.tool_geoms}
        self._tip = m.site(self.arm.tip_site).id
        self._reach = wrist_reach(m, self.arm, self.ik)
        self._axis_behind = self._finger_axis_samples()
        self._unlimited = ~m.jnt_limited.astype(bool)
        self._checked_none: dict = {}  # the first transfer leg's check without a picture
        self._recent: dict = {}  # the last seed-0 plans: (target, approach, picture) -> TouchPlan

    @classmethod
    def for_config(cls, sim_config: dict | None) -> "TouchPlanner":
        """A planner for ``sim_config`` shared by every caller with the same config (a few are kept)."""
        cfg = resolve_sim_config(sim_config)
        key = json.dumps(cfg, sort_keys=True)
        if key not in _PLANNERS:
            while len(_PLANNERS) >= _PLANNER_CACHE_SIZE:
                _PLANNERS.pop(next(iter(_PLANNERS)))
            _PLANNERS[key] = cls(cfg)
        return _PLANNERS[key]

    @property
    def home_qpos(self) -> np.ndarray:
        """(7,) the home posture the transfer starts from, rad."""
        return self.arm.home_qpos

    def reachable(self, target_m, approach, picture: RobotPicture | None = None) -> bool:
        """Whether :meth:`planned` finds the touch at ``target_m`` (3,) m along ``approach`` (3,)."""
        return self.planned(target_m, approach, picture).ok

    def planned(self, target_m, approach, picture: RobotPicture | None = None) -> TouchPlan:
        """The plan (seed 0) that :meth:`reachable` judged and a touch then executes: the same joint path
        for the same request and picture (the last few are kept, so the execution re-plans nothing)."""
        target, direction = validate_request(target_m, approach)
        key = (target.tobytes(), direction.tobytes(), id(picture))
        hit = self._recent.get(key)
        if hit is not None and hit[0] is picture:
            return hit[1]
        plan = self.plan(target, direction, picture, seed=0)
        while len(self._recent) >= _RECENT_PLANS:
            self._recent.pop(next(iter(self._recent)))
        self._recent[key] = (picture, plan)
        return plan

    def plan(self, target_m, approach, picture: RobotPicture | None = None, seed: int = 0) -> TouchPlan:
        """Plan the touch at ``target_m`` (3,) world metres moving along ``approach`` (3,) (module docstring).

        Args:
            target_m, approach: the request (``approach`` need not be unit).
            picture: what the robot knows of the object, or None (only the robot and the table).
            seed: seeds the IK restarts.

        Returns:
            :class:`TouchPlan`; never raises for an unreachable touch, only for malformed input.
        """
        target, direction = validate_request(target_m, approach)
        tc = self.config["touch"]
        start = target - tc["start_offset_m"] * direction
        why = self._start_unreachable(start, direction)
        if why is None:
            why = self._finger_start_in_picture(start, direction, picture)
        if why is not None:
            return TouchPlan(False, why)
        ik = self.ik
        rng = np.random.default_rng(seed)
        lo = np.where(np.isfinite(ik._lower), ik._lower, -np.pi)
        hi = np.where(np.isfinite(ik._upper), ik._upper, np.pi)
        reasons = []
        for attempt in range(int(tc["ik_restarts"]) + 1):
            guess = None if attempt == 0 else np.clip(ik.home_qpos + rng.normal(0.0, 0.8, 7), lo, hi)
            sol = ik.solve(start, direction, q_init=guess)
            if not sol.success:
                reasons.append(f"no IK solution at the start pose ({sol.position_error_m * 1000:.0f} mm off)")
                continue
            plan = self._plan_from(sol.q, start, direction, picture)
            if plan.ok:
                return plan
            reasons.append(plan.reason)
        # report the most informative reason: a collision beats a missing IK solution
        hits = [r for r in reasons if "collide" in r or "contact" in r or "jump" in r or "target" in r]
        return TouchPlan(False, hits[0] if hits else reasons[0])

    # -- the checks --------------------------------------------------------------------------------

    def _start_unreachable(self, start_m: np.ndarray, direction: np.ndarray) -> str | None:
        """Why no start pose with the finger tip at ``start_m`` (3,) and its axis along the unit
        ``direction`` (3,) can begin a touch, found without IK; None when only the IK can tell.

        Shortcuts of :meth:`plan` that change no outcome. An IK solution puts the tip site within
        the solver's position tolerance of the start and the tool axis within its angle tolerance of
        the direction, so a point ``s`` behind the tip on the finger's axis lies within ``tol + s *
        angle_tol`` of where the nominal pose puts it. (1) When such a point of the finger is more
        than that (plus 1 mm) inside the table box, every solution starts in contact
        (:meth:`_finger_in_table`). (2) When the wrist centre would lie beyond what the arm's links
        can reach, there is no solution (:class:`actvh.sim.robot.WristReach`). Both save the IK
        restarts such a start costs (5 solves, about 0.1 s each).
        """
        tol, ang = float(self.ik.position_tolerance_m), float(self.ik.angle_tolerance_rad)
        table = self._finger_in_table(start_m, direction, tol, ang)
        if table is not None:
            depth, behind = table
            if behind == 0.0:
                return f"the start pose is {depth * 1000:.0f} mm inside the table"
            return (f"the finger would start {depth * 1000:.0f} mm inside the table, "
                    f"{behind * 1000:.0f} mm behind the tip")
        if self._reach is not None:
            excess = self._reach.excess_m(start_m, direction, tol, ang)
            if excess > 1e-3:
                return f"no IK solution at the start pose (the wrist would be {excess * 1000:.0f} mm beyond its reach)"
        return None

    def _finger_in_table(self, start_m, direction, tol: float, ang: float) -> tuple[float, float] | None:
        """(depth, s): a point ``s`` metres behind the tip on the finger's axis, nominally ``depth`` metres
        inside the table box, deeper than ``tol + s * ang + 1 mm``; None when no such point exists.

        The points: :meth:`_finger_axis_samples`, every 5 mm along the finger's rod."""
        g = self.model.geom(TABLE)
        rot = np.zeros(9)
        mujoco.mju_quat2Mat(rot, g.quat)
        centre, rot, half = np.array(g.pos, dtype=float), rot.reshape(3, 3), np.array(g.size, dtype=float)
        behind = self._axis_behind
        points = np.asarray(start_m, dtype=float)[None] - behind[:, None] * np.asarray(direction, dtype=float)[None]
        local = (points - centre) @ rot
        depth = np.min(half - np.abs(local), axis=1)  # > 0 inside: the distance to the nearest face
        deep = np.flatnonzero(depth > tol + behind * ang + 1e-3)
        return None if not len(deep) else (float(depth[deep[0]]), float(behind[deep[0]]))

    def _finger_axis_samples(self) -> np.ndarray:
        """Distances (m) behind the tip site, every 5 mm, along the stretch of the tool axis inside the
        finger's rod: from the tip (0) to the rod capsule's far end (its radius past its segment)."""
        m = self.model
        rod = m.geom(self.arm.prefix + "finger_rod")
        site = m.site(self.arm.tip_site)
        if m.geom_bodyid[rod.id] != m.site_bodyid[site.id] or rod.type[0] != mujoco.mjtGeom.mjGEOM_CAPSULE:
            return np.zeros(1)
        srot, grot = np.zeros(9), np.zeros(9)
        mujoco.mju_quat2Mat(srot, site.quat)
        mujoco.mju_quat2Mat(grot, rod.quat)
        axis = srot.reshape(3, 3) @ self.ik.axis  # the tool axis in the finger's body frame
        ends = rod.pos[None] + np.array([[-1.0], [1.0]]) * rod.size[1] * grot.reshape(3, 3)[:, 2][None]
        rel = ends - site.pos[None]
        s = -(rel @ axis)  # behind the tip
        if np.linalg.norm(rel + s[:, None] * axis[None], axis=1).max() > 1e-9:
            return np.zeros(1)  # the rod is not on the tool axis: only the tip itself
        far = float(s.max() + rod.size[0])
        return np.append(np.arange(0.0, far, 0.005), far)

    @property
    def finger_radius_m(self) -> float:
        """Radius of the finger's rod and tip, metres."""
        return float(self.config["robot"]["finger_radius_m"])

    def _finger_start_in_picture(self, start_m, direction, picture: RobotPicture | None) -> str | None:
        """Why the finger cannot start at ``start_m`` (3,) m along ``direction`` (3,) for ``picture``, or None.

        The finger's axis points (tip to the rod's far end, nominal pose) must keep the finger radius
        plus ``touch.finger_margin_m`` from every observed point, and the rod's cross section (the
        radius, per axis) must stay out of every occupied voxel."""
        if picture is None or picture.box_m is None:
            return None
        axis = np.asarray(start_m)[None] - self._axis_behind[:, None] * np.asarray(direction)[None]
        r = self.finger_radius_m
        d = picture.point_distances(axis, r + float(self.config["touch"]["finger_margin_m"]))
        if np.isfinite(d).any():
            k = int(np.argmin(d))
            return (f"the finger would start in contact with the observed object: an observed point "
                    f"{d[k] * 1000:.1f} mm from its axis, {self._axis_behind[k] * 1000:.0f} mm behind the tip")
        d = picture.voxel_distances(axis, picture.voxel_m / 2 + r)
        if np.isfinite(d).any():
            k = int(np.argmin(d))
            return (f"the finger would start in contact with the reconstruction: an occupied voxel "
                    f"{self._axis_behind[k] * 1000:.0f} mm behind the tip")
        return None

    @cached_property
    def _parts(self) -> tuple[list[_Part], list[_Part]]:
        """(links, finger): the sampled arm links (not the finger) and the finger's parts, cached."""
        m = self.model
        touch = self.config["touch"]
        links, finger = [], []
        for g in range(m.ngeom):
            body = int(m.geom_bodyid[g])
            if body not in self._arm_bodies or not (m.geom_contype[g] or m.geom_conaffinity[g]):
                continue
            if g in self._tool and m.geom_type[g] == mujoco.mjtGeom.mjGEOM_CAPSULE:
                # the rod: points on its axis, the picture kept its radius plus the margin away
                half = float(m.geom_size[g][1])
                local = np.zeros((max(2, int(np.ceil(2 * half / 0.005)) + 1), 3))
                local[:, 2] = np.linspace(-half, half, len(local))
                clearance = float(m.geom_size[g][0]) + float(touch["finger_margin_m"])
            else:
                local = _sample_geom(m, g, LINK_SAMPLE_M)
                clearance = float(touch["link_clearance_m"])
            rot = np.zeros(9)
            mujoco.mju_quat2Mat(rot, m.geom_quat[g])
            pts = local @ rot.reshape(3, 3).T + m.geom_pos[g]
            centre = (pts.min(axis=0) + pts.max(axis=0)) / 2
            part = _Part(body=body, name=m.geom(g).name, points_body=pts, clearance_m=clearance, centre_body=centre,
                         radius_m=float(np.linalg.norm(pts - centre, axis=1).max()))
            (finger if g in self._tool else links).append(part)
        return links, finger

    def _posture_problem(self, q, picture: RobotPicture | None, finger: bool) -> str | None:
        """What part of the arm at joints ``q`` (7,) touches the table or comes too close to ``picture``,
        as ``"<geom> would collide with the table"`` / ``"<geom> would collide with <what>"``; None if clear.

        ``finger`` False leaves the finger out (the line, where the finger is meant to touch)."""
        m, d = self.model, self._data
        d.qpos[:] = q
        mujoco.mj_kinematics(m, d)
        mujoco.mj_collision(m, d)
        for i in range(d.ncon):
            c = d.contact[i]
            for g in (c.geom1, c.geom2):
                if m.geom_bodyid[g] in self._arm_bodies and (finger or g not in self._tool):
                    return f"{m.geom(g).name} would collide with the table"
        box = None if picture is None else picture.box_m
        if box is None:
            return None
        lo, hi = box
        links, tool = self._parts
        for part in links + (tool if finger else []):
            R = d.xmat[part.body].reshape(3, 3)
            centre = d.xpos[part.body] + R @ part.centre_body
            reach = part.radius_m + part.clearance_m + picture.voxel_m
            if np.any(centre + reach < lo) or np.any(centre - reach > hi) or \
                    not picture.within(centre, part.radius_m + part.clearance_m):
                continue
            what = picture.near(d.xpos[part.body] + part.points_body @ R.T, part.clearance_m)
            if what is not None:
                return f"{part.name} would collide with the observed object (within {part.clearance_m * 1000:.0f} mm " \
                       f"of {what})"
        return None

    def _plan_from(self, q_start, start, direction, picture: RobotPicture | None) -> TouchPlan:
        """The plan from the start solution ``q_start`` (7,) rad: the line's waypoints and both checks."""
        tc = self.config["touch"]
        ik = self.ik
        length = tc["start_offset_m"] + tc["beyond_m"]
        n = max(2, int(np.ceil(length / tc["waypoint_m"])) + 1)
        s = np.linspace(0.0, length, n)
        m, d = self.model, self._data
        d.qpos[:] = q_start
        mujoco.mj_kinematics(m, d)
        mujoco.mj_collision(m, d)
        if d.ncon:
            c = d.contact[0]
            return TouchPlan(False, f"the start pose is in contact ({m.geom(c.geom1).name} / {m.geom(c.geom2).name})")
        qs = [q_start]
        for si in s[1:]:
            sol = ik.solve(start + si * direction, direction, q_init=qs[-1], max_iterations=60)
            jump = np.max(np.abs(sol.q - qs[-1]))
            if not sol.success or jump > MAX_JOINT_JUMP_RAD:
                if si > tc["start_offset_m"] + 0.01:  # past the target: shorten the overshoot
                    break
                why = "no IK solution" if not sol.success else f"a joint jump of {jump:.2f} rad"
                return TouchPlan(False, f"{why} {si - tc['start_offset_m']:+.3f} m from the target")
            qs.append(sol.q)
        s = s[: len(qs)]
        q = np.array(qs)
        # the transfer turns no joint more than it must: joint 7 (the finger's roll, free) starts as in
        # the transfer posture, the other unlimited joints within pi of it (the same poses)
        via = np.asarray(TRANSFER_QPOS)
        shift = np.where(self._unlimited, np.round((q[0] - via) / (2 * np.pi)) * 2 * np.pi, 0.0)
        shift[6] = q[0, 6] - via[6]
        q = q - shift[None]
        for si, qi in zip(s, q):
            if si > tc["start_offset_m"] - 0.005:
                break
            hit = self._posture_problem(qi, picture, finger=False)
            if hit is not None:
                return TouchPlan(False, f"arm link {hit} {tc['start_offset_m'] - si:.3f} m before the target")
        corners = np.array([self.home_qpos, TRANSFER_QPOS, q[0]], dtype=float)
        # the first leg is the same for every touch: checked once per picture
        checked = self._checked_none if picture is None else picture._checked
        if id(self) not in checked:
            checked[id(self)] = self._leg_problem(corners[0], corners[1], picture)
        hit = checked[id(self)]
        if hit is not None:
            return TouchPlan(False, f"on the transfer from home to the transfer posture, {hit}")
        hit = self._leg_problem(corners[1], corners[2], picture)
        if hit is not None:
            return TouchPlan(False, f"on the transfer from the transfer posture to the start, {hit}")
        return TouchPlan(True, "", s_m=s, q=q, s_target_m=float(tc["start_offset_m"]), start_m=start,
                         direction=direction, q_transfer=corners)


    def _leg_problem(self, qa: np.ndarray, qb: np.ndarray, picture: RobotPicture | None) -> str | None:
        """:meth:`_posture_problem` (the finger included) along the joint line ``qa -> qb`` (7,) rad, every
        :data:`TRANSFER_CHECK_RAD`, with how far along the first problem lies; None when clear."""
        delta = qb - qa
        steps = max(1, int(np.ceil(np.max(np.abs(delta)) / TRANSFER_CHECK_RAD)))
        for u in np.linspace(0.0, 1.0, steps + 1)[1:]:
            hit = self._posture_problem(qa + u * delta, picture, finger=True)
            if hit is not None:
                return f"{hit} ({u * 100:.0f} % of the way)"
        return None


def _sample_geom(m: mujoco.MjModel, g: int, spacing_m: float) -> np.ndarray:
    """(k, 3) points of geom ``g``'s convex hull (what MuJoCo collides), in the geom's frame, metres:
    its vertices, its surface about every ``spacing_m`` and a grid inside at that spacing."""
    t = m.geom_type[g]
    size = m.geom_size[g]
    if t == mujoco.mjtGeom.mjGEOM_MESH:
        mid = m.geom_dataid[g]
        verts = m.mesh_vert[m.mesh_vertadr[mid]: m.mesh_vertadr[mid] + m.mesh_vertnum[mid]].astype(float)
    elif t == mujoco.mjtGeom.mjGEOM_CYLINDER:
        verts = trimesh.creation.cylinder(radius=size[0], height=2 * size[1], sections=24).vertices
    elif t == mujoco.mjtGeom.mjGEOM_CAPSULE:
        verts = trimesh.creation.capsule(height=2 * size[1], radius=size[0]).vertices
    elif t == mujoco.mjtGeom.mjGEOM_BOX:
        verts = trimesh.creation.box(extents=2 * size[:3]).vertices
    elif t == mujoco.mjtGeom.mjGEOM_SPHERE:
        verts = trimesh.creation.icosphere(subdivisions=2, radius=size[0]).vertices
    else:
        raise ValueError(f"TouchPlanner: cannot sample arm geom {m.geom(g).name!r} of type {int(t)}")
    hull = trimesh.convex.convex_hull(np.asarray(verts, dtype=float))
    # dense random surface points, thinned to one per cell of half the spacing (about even, deterministic)
    dense, _ = trimesh.sample.sample_surface(hull, max(1, int(np.ceil(8 * hull.area / spacing_m ** 2))), seed=0)
    _, keep = np.unique(np.floor(dense / (spacing_m / 2)).astype(np.int64), axis=0, return_index=True)
    surface = dense[np.sort(keep)]
    lo, hi = hull.bounds
    axes = [np.arange(lo[k] + spacing_m / 2, hi[k], spacing_m) for k in range(3)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    eq = ConvexHull(hull.vertices).equations
    inside = grid[np.all(grid @ eq[:, :3].T + eq[:, 3] <= 0, axis=1)] if len(grid) else grid
    return np.concatenate([hull.vertices, surface, inside])
