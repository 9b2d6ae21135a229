"""The interface every touch policy implements, and the state it sees.

A policy looks at the current step of an episode (:class:`PolicyState`) and proposes touches
(:class:`TouchCandidate`), ranked best first. The episode (:mod:`actvh.episode.run`) executes them
in that order until one makes contact, recording every attempt.

Frames and units: targets are in the world frame, metres; approach directions are unit vectors
of the finger's motion (from its start pose towards the target), so an approach along minus the
outward surface normal moves into the surface. Voxel grids are in the network's normalised frame
of the episode (``x_norm = (x_m - frame.centre_m) * frame.scale``).
"""

from __future__ import annotations

import time
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any, Callable, Protocol, runtime_checkable

import numpy as np

from actvh.shape.free_space import segment_distances, voxels_near_paths


@dataclass
class TouchCandidate:
    """One proposed touch.

    target_m : (3,) float, metres, world frame -- where the surface is expected.
    approach : (3,) float, unit vector, the direction of the finger's motion.
    score : float, the policy's own score (higher is better; only the order matters).
    info : dict, JSON-serialisable details (cluster size, flatness, std, ...).
    """

    target_m: np.ndarray
    approach: np.ndarray
    score: float = 0.0
    info: dict = field(default_factory=dict)

    def __post_init__(self):
        try:
            self.target_m = np.asarray(self.target_m, dtype=float).reshape(3)
            a = np.asarray(self.approach, dtype=float).reshape(3)
            self.score = float(self.score)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"touch candidate: target_m and approach must be three numbers each and score a "
                             f"number ({exc})") from None
        if not np.isfinite(self.target_m).all():
            raise ValueError(f"touch candidate has a non-finite target {self.target_m.tolist()} (metres)")
        n = np.linalg.norm(a)
        if not np.isfinite(n) or n < 1e-12:
            raise ValueError(f"touch candidate at {self.target_m} has a zero or non-finite approach {a}")
        self.approach = a / n
        if not np.isfinite(self.score):
            raise ValueError(f"touch candidate at {self.target_m.tolist()} has a non-finite score {self.score}")


class PolicyError(ValueError):
    """A policy cannot be used: a configuration error (an unknown policy, a module without ``propose``, an
    unknown setting) or a proposal that cannot be executed (:func:`checked_candidates`); the message names
    the policy."""


def checked_candidates(name: str, out: Any) -> tuple[list["TouchCandidate"], dict]:
    """What a policy's ``propose`` returned, checked where it leaves the policy: a list (or tuple, or
    ``(list, info dict)``, or None for none) of :class:`TouchCandidate` whose target, approach and score
    are finite (checked again here: a policy may change a candidate after making it). Returns
    ``(candidates, info)``; anything else raises :class:`PolicyError` naming the policy ``name``. A
    :class:`LazyCandidates` is returned as it is, its candidates checked as they are read."""
    info: dict = {}
    if isinstance(out, tuple) and len(out) == 2 and isinstance(out[1], dict):
        out, info = out
    if out is None:
        return [], info
    if isinstance(out, (TouchCandidate, str, bytes, dict)) or not hasattr(out, "__iter__"):
        raise PolicyError(f"policy {name}: propose returned a {type(out).__name__}; it must return a list of "
                          f"actvh.policies.TouchCandidate (best first), or (list, info dict)")
    def check(i: int, c) -> None:
        if not isinstance(c, TouchCandidate):
            raise PolicyError(f"policy {name}: propose returned a {type(c).__name__} as candidate {i}; it must "
                              f"return actvh.policies.TouchCandidate objects")
        why = _candidate_problem(c)  # the checks of TouchCandidate, without changing the candidate
        if why:
            raise PolicyError(f"policy {name}: candidate {i}: touch candidate {why}")

    if isinstance(out, LazyCandidates):  # checked as it is read (the ones read already, now)
        out.set_check(check)
        return out, info
    candidates = list(out)
    for i, c in enumerate(candidates):
        check(i, c)
    return candidates, info


def _candidate_problem(c: "TouchCandidate") -> str | None:
    try:
        t = np.asarray(c.target_m, dtype=float).reshape(3)
        a = np.asarray(c.approach, dtype=float).reshape(3)
        score = float(c.score)
    except (TypeError, ValueError):
        return "has a target or approach that is not three numbers, or a score that is not a number"
    if not np.isfinite(t).all():
        return f"has a non-finite target {t.tolist()} (metres)"
    if not np.isfinite(a).all() or np.linalg.norm(a) < 1e-12:
        return f"at {t.tolist()} has a zero or non-finite approach {a.tolist()}"
    if not np.isfinite(score):
        return f"at {t.tolist()} has a non-finite score {score}"
    return None


@dataclass
class PolicyState:
    """What a policy may look at before touch ``k + 1``.

    k : int, touches made so far (contacts added to the cloud).
    points_m : (n, 3) float, metres, world frame -- the current cloud (camera + touch discs).
    normals_m : (n, 3) float, unit outward normals of ``points_m``.
    touch_mask : (n,) bool, which points came from touches.
    camera_position_m : (3,) float, metres.
    view_direction : (3,) float, unit vector from the camera towards the object.
    frame : object with ``centre_m (3,)`` and ``scale`` (the episode's normalised frame).
    bounds : float, half-side of the voxel grids in the normalised frame.
    mesh_m : trimesh.Trimesh or None -- the current IGR reconstruction, metres, world frame
        (None when the SDF had no surface).
    occupied : (R, R, R) bool or None -- the reconstruction's occupancy grid.
    variance : (R, R, R) float or None -- per-voxel variance of the shape samples' occupancy.
    touches_m : (t, 3) float, metres -- contact points of earlier touches (perceived).
    reachable : callable ``(target_m, approach) -> bool`` or None (None: everything is reachable).
    free_paths : :class:`actvh.shape.free_space.FreePaths` or None -- the finger's free paths of earlier
        attempts (metres; a voxel within ``free_paths.radius_m`` of one was passed through).
    ground_truth_mesh_m : trimesh.Trimesh or None -- the true object mesh, metres, world frame: set by
        the simulated episode only for policies with ``uses_ground_truth = True``; for scoring/analysis
        only (a robot has no such mesh).
    trial_touch : callable ``(target_m, approach) -> float`` or None -- also only for those policies:
        the Chamfer distance (mm, against the true mesh) of the completion the next step would make if
        a touch at ``target_m`` along ``approach`` were added to the cloud (its disc, its seed, its
        settings; :func:`actvh.episode.step.run_step`), so an analysis policy can pick the touch that helps most.
    """

    k: int
    points_m: np.ndarray
    normals_m: np.ndarray
    touch_mask: np.ndarray
    camera_position_m: np.ndarray
    view_direction: np.ndarray
    frame: Any
    bounds: float = 1.2
    mesh_m: Any = None
    occupied: np.ndarray | None = None
    variance: np.ndarray | None = None
    touches_m: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    reachable: Callable[[np.ndarray, np.ndarray], bool] | None = None
    free_paths: Any = None
    ground_truth_mesh_m: Any = None
    trial_touch: Callable[[np.ndarray, np.ndarray], float] | None = None

    def free_voxels(self, mask: np.ndarray) -> np.ndarray:
        """(R, R, R) bool: the voxels of ``mask`` the finger passed through (within its radius of a free
        path; :func:`actvh.shape.free_space.voxels_near_paths`), all False without free paths."""
        return voxels_near_paths(mask, self.frame, self.bounds, self.free_paths)

    def on_free_path(self, target_m: np.ndarray) -> bool:
        """Whether ``target_m`` (3,) metres lies within the finger radius of a free path (the finger was there)."""
        if self.free_paths is None or len(self.free_paths) == 0:
            return False
        d = segment_distances(np.asarray(target_m, dtype=float)[None], self.free_paths.segments_m)[0]
        return bool(d <= self.free_paths.radius_m)

    def failed_paths_m(self, min_height_m: float) -> np.ndarray:
        """(f, 2, 3) metres: the free paths of earlier attempts that found no object to add -- swept
        without a contact, or stopped with the tip (the segment's end plus the tip radius along the
        motion) lower than ``min_height_m`` above the table top (a table hit). Empty without free paths."""
        paths = self.free_paths
        if paths is None or len(paths) == 0:
            return np.zeros((0, 2, 3))
        seg = paths.segments_m
        d = seg[:, 1] - seg[:, 0]
        n = np.linalg.norm(d, axis=1, keepdims=True)
        tip = seg[:, 1] + paths.radius_m * np.divide(d, n, out=np.zeros_like(d), where=n > 0)
        return seg[~paths.contact | (tip[:, 2] < float(min_height_m))]

    def is_reachable(self, target_m: np.ndarray, approach: np.ndarray) -> bool:
        """``reachable(target_m, approach)``, True when no reachability check is set."""
        return True if self.reachable is None else bool(self.reachable(target_m, approach))


@runtime_checkable
class Policy(Protocol):
    """A touch policy: ``propose(state, rng)`` returns candidates ranked best first.

    Implementations return at most their ``max_candidates`` setting, already filtered for
    reachability (``state.is_reachable``) where the policy's definition asks for it; an empty
    list means the policy found nothing to touch (the reason goes in ``last_info``). The built-in
    policies return a :class:`LazyCandidates`, which checks reachability as the episode reads it;
    a list is as good (the episode reads both the same way).

    needs_variance : bool -- the policy reads ``state.variance`` (the shape samples' occupancy
        variance), so its episode must compute it even when the policy is not listed in
        ``episodes.uncertainty_policies``; False for policies that never look at it.
    uses_ground_truth : bool -- the policy reads ``state.ground_truth_mesh_m`` (the true mesh): an
        analysis policy (the ceiling, :mod:`.oracle`), never a robot's; only a simulated episode can
        run it. False for every other policy.
    """

    name: str
    last_info: dict
    needs_variance: bool
    uses_ground_truth: bool

    def propose(self, state: PolicyState, rng: np.random.Generator) -> list[TouchCandidate]:
        ...


class PolicyBase:
    """Shared set-up of the built-in policies: settings checked against the class's ``defaults``."""

    name = ""
    defaults: dict = {}
    #: the policy reads ``state.variance`` (see :class:`Policy`)
    needs_variance = False
    #: the policy reads ``state.ground_truth_mesh_m``, the true mesh (see :class:`Policy`)
    uses_ground_truth = False

    def __init__(self, **params):
        self.params = check_params(self.name, params, self.defaults)
        self.last_info: dict = {}

    def __init_subclass__(cls, **kwargs):
        """Every subclass's ``propose`` returns :func:`checked_candidates` (finite targets, approaches and
        scores), whoever wrote it."""
        super().__init_subclass__(**kwargs)
        if "propose" in cls.__dict__ and not getattr(cls.__dict__["propose"], "_checked", False):
            cls.propose = _checking(cls.__dict__["propose"])


def _checking(propose):
    import functools

    @functools.wraps(propose)
    def checked(self, state, rng, *args, **kwargs):
        candidates, _ = checked_candidates(self.name or type(self).__name__, propose(self, state, rng, *args, **kwargs))
        return candidates

    checked._checked = True
    return checked


def far_from_touches(target_m: np.ndarray, touches_m: np.ndarray, min_distance_m: float) -> bool:
    """True when ``target_m`` (3,) is at least ``min_distance_m`` from every earlier touch (t, 3)."""
    touches_m = np.asarray(touches_m, dtype=float).reshape(-1, 3)
    if len(touches_m) == 0 or min_distance_m <= 0:
        return True
    return bool(np.linalg.norm(touches_m - target_m, axis=1).min() >= min_distance_m)


#: with ``retry_distance_m``, the reachable candidates a policy gathers before :func:`spread_candidates`,
#: per candidate it returns
RETRY_GATHER_FACTOR = 3


def spread_candidates(candidates: list[TouchCandidate], failed_m: np.ndarray, distance_m: float,
                      max_n: int) -> list[TouchCandidate]:
    """The first ``max_n`` of ``candidates`` reordered so that a retry goes elsewhere: taken in their
    order, a candidate comes first when it lies at least ``distance_m`` from every failed path
    ``failed_m`` (f, 2, 3; :meth:`PolicyState.failed_paths_m`) and from the candidates already taken
    this way; the others follow in their order. ``distance_m <= 0`` keeps the order. Metres.
    (:class:`LazyCandidates` read to its end, so the two cannot differ.)"""
    return list(LazyCandidates(candidates, failed_m, distance_m, max_n, len(candidates)))


def _apart(target_m: np.ndarray, failed_m: np.ndarray, taken: list[TouchCandidate], distance_m: float) -> bool:
    """:func:`spread_candidates`'s test for one candidate: at least ``distance_m`` from every failed path and
    from the candidates ``taken`` first before it (always true with ``distance_m <= 0``)."""
    if distance_m <= 0:
        return True
    off = bool(segment_distances(target_m[None], failed_m)[0] >= distance_m)
    return off and far_from_touches(target_m, [o.target_m for o in taken], distance_m)


class LazyCandidates(Sequence):
    """A policy's ranked candidates, checked for reachability only as far as they are read.

    ``stream`` yields the policy's usable (reachable) candidates in its order, doing the expensive checks as
    it goes. The sequence is :func:`spread_candidates` of the first ``wanted`` of them, cut to ``max_n``:
    the same candidates in the same order as the list gathered in full, because that function decides each
    candidate from the ones before it only. It reads the stream until the candidate asked for is settled,
    so an episode whose first attempt makes contact pays for the checks up to the first usable candidate,
    not for all ``wanted`` (about 30 candidates with ``retry_distance_m``, 90 reachability checks a step).
    ``len``, equality, slices and negative indices read the stream to its end. ``check(i, candidate)``
    (:meth:`set_check`) is called on every candidate as it is read (:func:`checked_candidates`'s checks);
    ``read_seconds`` and ``read_cpu_seconds`` sum the time spent reading after :meth:`mark`, the part of the
    policy's time spent after ``propose`` returned. ``info`` is the policy's ``last_info`` when its stream keeps its
    counts up to date as it is read (the episode records it after the step's attempts), else None.
    """

    def __init__(self, stream: Iterable[TouchCandidate], failed_m: np.ndarray, distance_m: float, max_n: int,
                 wanted: int, info: dict | None = None):
        self.info = info
        self._stream: Iterator[TouchCandidate] | None = iter(stream)
        self._failed = np.asarray(failed_m, dtype=float).reshape(-1, 2, 3)
        self._distance = float(distance_m)
        self._max_n = int(max_n)
        self._wanted = max(int(wanted), self._max_n)
        self._read: list[TouchCandidate] = []  # the stream's candidates read so far (at most wanted)
        self._first: list[TouchCandidate] = []  # of those, the ones spread_candidates puts first, in order
        self.check: Callable[[int, TouchCandidate], None] | None = None
        self.read_seconds = self.read_cpu_seconds = 0.0
        self._timing = False

    @property
    def complete(self) -> bool:
        """Whether the stream has been read to its end (or to ``wanted``): the sequence is then fixed."""
        return self._stream is None

    @property
    def read(self) -> int:
        """How many usable candidates have been read from the stream so far."""
        return len(self._read)

    def set_check(self, check: Callable[[int, TouchCandidate], None]) -> None:
        """Call ``check(i, candidate)`` on the candidates read so far and on every one read from now on."""
        for i, c in enumerate(self._read):
            check(i, c)
        self.check = check

    def mark(self) -> None:
        """Count the reading time from now on in ``read_seconds`` / ``read_cpu_seconds``."""
        self._timing = True

    def _pull(self) -> bool:
        """Read one more candidate; False when the stream is done."""
        if self._stream is None:
            return False
        t0, c0 = time.perf_counter(), time.process_time()
        c = next(self._stream, None) if len(self._read) < self._wanted else None
        if c is None:
            self._stream = None
        else:
            if self.check is not None:
                self.check(len(self._read), c)
            if _apart(c.target_m, self._failed, self._first, self._distance):
                self._first.append(c)
            self._read.append(c)
        if self._timing:
            self.read_seconds += time.perf_counter() - t0
            self.read_cpu_seconds += time.process_time() - c0
        return c is not None

    def _all(self) -> list[TouchCandidate]:
        while self._pull():
            pass
        taken = {id(c) for c in self._first}
        return (self._first + [c for c in self._read if id(c) not in taken])[: self._max_n]

    def __getitem__(self, i):
        if isinstance(i, slice) or i < 0:
            return self._all()[i]
        if i < self._max_n:
            while len(self._first) <= i and self._pull():
                pass
            if i < len(self._first):
                return self._first[i]
        return self._all()[i]

    def __len__(self) -> int:
        return len(self._all())

    def __iter__(self):
        i = 0
        while True:
            try:
                yield self[i]
            except IndexError:
                return
            i += 1

    def __bool__(self) -> bool:
        return bool(self._read) or self._pull()

    def __eq__(self, other):
        if isinstance(other, (list, tuple, LazyCandidates)):
            return self._all() == list(other)
        return NotImplemented

    def __repr__(self) -> str:
        return f"LazyCandidates({self._read!r}{'' if self.complete else ', ...'})"


def check_params(name: str, params: dict, defaults: dict) -> dict:
    """Defaults updated by ``params``; unknown keys raise ValueError naming ``policies.<name>``."""
    params = dict(params or {})
    unknown = set(params) - set(defaults)
    if unknown:
        raise ValueError(f"episodes.{name}: unknown setting(s) {sorted(unknown)}; known: {sorted(defaults)}")
    return {**defaults, **params}
