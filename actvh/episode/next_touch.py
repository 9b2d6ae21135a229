"""Act-VH on a real robot, without ROS: the next touch from a point cloud and the touches so far.

One call is one step of Algorithm 1 (:func:`actvh.episode.step.run_step`, the code path of the simulated
episodes): the camera cloud (PLY, metres) with its camera position, the contacts made so far (CSV),
the IGR checkpoint, the config and the previous call's state file go in; the next touch (target,
approach, start pose, score, ranked alternatives) comes out as JSON, with the current reconstruction
(PLY mesh) and the state file for the next call. ``python -m actvh next-touch`` (:mod:`actvh.cli`) is
the command; :func:`next_touch` the Python API underneath it.

The cloud is built as an episode builds it: normals estimated on the camera points and oriented
towards the camera, then for every contact a touch disc (``episodes.touch_disc``) drawn with
``sub_seed(seed, "disc", k)``, ``k`` the step whose proposal the touch executed. The step ``k`` of a
call is one more than the state file's (0 without a state file), so a simulated episode replayed call
by call gets the same seeds, the same touches and the same meshes (tested).

Frames and units: one world frame for everything, metres, with the table top at z = 0 (the policies
skip targets lower than ``min_height_m`` above it and contacts lower than ``episodes.table_margin_m``
are table hits, kept out of the cloud). The approach is the direction of the finger's motion.
Every input is checked before anything runs (:func:`cloud_problem`, :func:`check_touch_rows`): the cloud
holds one object's points in metres, at most :data:`actvh.data.dataset.MAX_SIZE_M` across (the dataset
stage's rule; a cloud in millimetres is told to scale by 0.001), within :data:`MAX_CAMERA_DISTANCE_M` of
the camera and in front of it, not degenerate; every contact and free path lies within
:data:`MAX_TOUCH_DISTANCE_M` of it. Files are read completely (:mod:`actvh.core.files`).

Touches CSV (``--touches``), one row per touch attempt, in the order they were made:

=========================================== =========================================================
column                                      meaning
=========================================== =========================================================
``contact_x_m, contact_y_m, contact_z_m``   the perceived contact (finger tip), metres; empty when
                                            the attempt met nothing
``approach_x, approach_y, approach_z``      direction of the finger's motion (normalised here)
``k`` (optional)                            the step (call) whose proposal the attempt executed;
                                            default: the row's index (one attempt per step)
``attempt`` (optional)                      the attempt within its step (recorded only)
``path_start_x_m, ..._y_m, ..._z_m``        (optional) the finger tip at the start of its straight
                                            motion: the attempt's free path starts here
``path_end_x_m, ..._y_m, ..._z_m``          (optional) where the tip's free motion ended; default:
                                            the contact (needed for a row without contact)
=========================================== =========================================================

A row with a free path adds it to :class:`actvh.shape.free_space.FreePaths` (the tip sphere's centre,
``sim.robot.finger_radius_m``): the completion uses them with ``igr.completion.free_space``, the
policies with ``episodes.<policy>.exclude_free_space`` and ``retry_distance_m``.

Reachability: ``robot="kinova_gen3"`` (``--robot kinova_gen3``) plans every candidate with the simulated
episodes' own planner (:class:`actvh.sim.planning.TouchPlanner`: the Kinova Gen3 with its finger and the
table of the config's ``sim`` block) against the robot's picture of the object (the cloud and the
reconstruction's occupied voxels), exactly as a simulated episode does, so a replayed episode proposes the
same touches. ``workspace_m`` (a box, metres) keeps targets and start poses inside it; with neither, every
target counts as reachable. A policy that reads the true mesh (``oracle``) is refused: a robot has none.
"""

from __future__ import annotations

import csv
import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from actvh import igr
from actvh.pipeline.config_check import load_config
from actvh.data.dataset import MAX_SIZE_M, SIZE_RTOL
from actvh.episode.run import episode_settings
from actvh.core.files import DamagedFile, read_cloud, read_npz
from actvh.shape.free_space import FreePaths, free_segment, unit
from actvh.policies import BUILTIN_POLICIES, make_policy, policy_settings
from actvh.core.seeds import episode_seed, sub_seed
from actvh.sim.camera import filter_cloud as filter_camera_cloud
from actvh.sim.planning import TouchPlanner
from actvh.episode.step import Camera, Cloud, CompletionState, StepResult, jsonable as _jsonable, run_step
from actvh.shape.touch_cloud import disc_size, write_cloud

#: the files one ``next-touch`` call writes into its output folder
OUTPUT_FILES = {"touch": "next_touch.json", "mesh": "reconstruction.ply", "mesh_failed": "reconstruction.failed.json",
                "state": "state.npz", "cloud": "cloud.ply"}

_XYZ = ("x", "y", "z")


class InputError(ValueError):
    """A user-given file is missing or malformed; the message names the file (and the row or key)."""


@dataclass
class TouchRow:
    """One touch attempt from the touches CSV (metres, world frame).

    k : the step whose proposal it executed; attempt : its index within that step.
    contact_m : (3,) or None; approach : (3,) as given; path_start_m, path_end_m : (3,) or None.
    """

    k: int
    attempt: int
    approach: np.ndarray
    contact_m: np.ndarray | None = None
    path_start_m: np.ndarray | None = None
    path_end_m: np.ndarray | None = None


def _float(text: str | None) -> float:
    if text is None or str(text).strip() == "":
        return math.nan
    return float(text)


def read_touches_csv(path: str | Path) -> list[TouchRow]:
    """The touch attempts of a touches CSV (see the module docstring); errors name the file and row."""
    path = Path(path)
    if not path.is_file():
        raise InputError(f"touches file {path} does not exist (leave --touches out before the first touch)")
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        cols = set(reader.fieldnames or [])
        need = [f"approach_{a}" for a in _XYZ] + [f"contact_{a}_m" for a in _XYZ]
        missing = [c for c in need if c not in cols]
        if missing:
            raise InputError(f"touches file {path}: missing column(s) {missing}; found {sorted(cols)}")
        rows_in = list(reader)
    out: list[TouchRow] = []
    per_k: dict[int, int] = {}
    for i, r in enumerate(rows_in):
        where = f"touches file {path}, row {i + 2}"  # row 1 is the header
        try:
            vec = {name: np.array([_float(r.get(f"{name}_{a}{suffix}")) for a in _XYZ])
                   for name, suffix in (("contact", "_m"), ("approach", ""), ("path_start", "_m"), ("path_end", "_m"))}
            k = int(r["k"]) if "k" in cols and str(r["k"]).strip() != "" else i
            attempt_text = r.get("attempt", "")
        except ValueError as exc:
            raise InputError(f"{where}: {exc}") from exc
        for name in ("contact", "path_start", "path_end"):
            v = vec[name]
            if np.isnan(v).any() and not np.isnan(v).all():
                raise InputError(f"{where}: {name} has {int(np.isnan(v).sum())} empty coordinate(s); "
                                 "give all three or none")
            if not np.isnan(v).all() and not np.isfinite(v).all():
                raise InputError(f"{where}: {name} is not finite: {v.tolist()}")
        try:
            unit(vec["approach"])
        except ValueError as exc:
            raise InputError(f"{where}: {exc}") from exc
        contact = None if np.isnan(vec["contact"]).all() else vec["contact"]
        start = None if np.isnan(vec["path_start"]).all() else vec["path_start"]
        end = None if np.isnan(vec["path_end"]).all() else vec["path_end"]
        if contact is None and start is None:
            raise InputError(f"{where}: neither a contact nor a free path (path_start_*_m): the row says nothing")
        if start is not None and end is None and contact is None:
            raise InputError(f"{where}: a free path without contact needs path_end_x_m, path_end_y_m, path_end_z_m")
        if k < 0:
            raise InputError(f"{where}: k = {k} must be >= 0")
        if out and k < out[-1].k:
            raise InputError(f"{where}: k = {k} after k = {out[-1].k}; rows must be in the order the touches were made")
        attempt = int(attempt_text) if str(attempt_text).strip() != "" else per_k.get(k, 0)
        per_k[k] = per_k.get(k, 0) + 1
        out.append(TouchRow(k=k, attempt=attempt, approach=vec["approach"], contact_m=contact, path_start_m=start,
                            path_end_m=end if end is not None else (contact if start is not None else None)))
    return out


def read_camera_cloud(path: str | Path) -> np.ndarray:
    """Points (n, 3) metres of a point-cloud PLY, read completely (:func:`actvh.core.files.read_cloud`: a
    truncated file is an error, not half a cloud); any normals in it are ignored: they are re-estimated
    towards the camera, as the episodes do."""
    path = Path(path)
    if not path.is_file():
        raise InputError(f"cloud file {path} does not exist")
    try:
        pts, _ = read_cloud(path, normals=False, fix=None)
    except DamagedFile as exc:
        raise InputError(f"cloud file {path} {exc.problem} (a whole PLY point cloud, metres, is expected)") from None
    if len(pts) == 0:
        raise InputError(f"cloud file {path} holds no points (a PLY point cloud, metres, is expected)")
    return pts


#: The farthest a camera point may lie from the camera, metres (a RealSense D4xx: up to about 3 m).
MAX_CAMERA_DISTANCE_M = 3.0
#: The farthest a touch row's points (contact, free path) may lie from the cloud's bounding box, metres.
MAX_TOUCH_DISTANCE_M = 1.0


def cloud_problem(points_m: np.ndarray, camera: Camera) -> str | None:
    """Why a camera cloud (n, 3) cannot be the robot's view of one object in metres, or None: the dataset
    stage's size rule (its longest side at most :data:`actvh.data.dataset.MAX_SIZE_M`, with the scale to apply
    when millimetres or centimetres would explain it), points farther than :data:`MAX_CAMERA_DISTANCE_M`
    from the camera or behind it (depth along the view direction <= 0), and a degenerate cloud (fewer
    than three distinct points, or all on one line)."""
    pts = np.asarray(points_m, dtype=float)
    bad = ~np.isfinite(pts).all(axis=1)
    if bad.any():
        return f"{int(bad.sum())} of its {len(pts)} points are NaN/inf"
    ext = pts.max(axis=0) - pts.min(axis=0)
    longest = float(ext.max())
    if longest > MAX_SIZE_M * (1 + SIZE_RTOL):
        hints = [f"this looks like {unit}: scale it by {f:g}" for f, unit in ((0.001, "millimetres"),
                                                                              (0.01, "centimetres"))
                 if longest * f <= MAX_SIZE_M]
        return (f"the cloud spans {longest:.4g} m (extents {' x '.join(f'{e:.4g}' for e in ext)}), more than the "
                f"{MAX_SIZE_M:g} m of the largest object; clouds must be in metres and hold the object's points only"
                + ("; " + hints[0] if hints else ""))
    distinct = np.unique(pts, axis=0)
    if len(distinct) < 3:
        return f"the cloud is degenerate: its {len(pts)} points are {len(distinct)} distinct point(s)"
    sv = np.linalg.svd(distinct - distinct.mean(axis=0), compute_uv=False)
    if sv[1] <= 1e-9 * max(sv[0], 1e-12):
        return f"the cloud is degenerate: its {len(distinct)} distinct points lie on one line"
    rel = pts - camera.camera_position_m
    dist = np.linalg.norm(rel, axis=1)
    if dist.max() > MAX_CAMERA_DISTANCE_M:
        return (f"{int((dist > MAX_CAMERA_DISTANCE_M).sum())} of its {len(pts)} points lie farther than "
                f"{MAX_CAMERA_DISTANCE_M:g} m from the camera at {camera.camera_position_m.tolist()} (up to "
                f"{dist.max():.3g} m): is the camera position in the cloud's frame, in metres?")
    view = camera.view_direction / np.linalg.norm(camera.view_direction)
    behind = rel @ view <= 0
    if behind.any():
        return (f"{int(behind.sum())} of its {len(pts)} points lie behind the camera (at or behind its position "
                f"{camera.camera_position_m.tolist()} along the view direction {view.round(4).tolist()}): check "
                "the camera position and view direction")
    return None


def check_touch_rows(touches: list[TouchRow], points_m: np.ndarray) -> None:
    """InputError for a touch row whose contact or free path lies more than :data:`MAX_TOUCH_DISTANCE_M`
    from the cloud's bounding box: contacts are metres in the cloud's frame (a row in millimetres says so)."""
    lo, hi = np.min(points_m, axis=0), np.max(points_m, axis=0)
    for i, row in enumerate(touches):
        for name in ("contact_m", "path_start_m", "path_end_m"):
            v = getattr(row, name)
            if v is None:
                continue
            far = float(np.linalg.norm(np.maximum(0.0, np.maximum(lo - v, v - hi))))
            if far > MAX_TOUCH_DISTANCE_M:
                hint = ("; it looks like millimetres: divide by 1000" if far > 100 * MAX_TOUCH_DISTANCE_M
                        and float(np.linalg.norm(np.maximum(0.0, np.maximum(lo - v / 1000, v / 1000 - hi))))
                        <= MAX_TOUCH_DISTANCE_M else "")
                raise InputError(f"touch row {i + 1}: {name[:-2].replace('_', ' ')} {np.round(v, 4).tolist()} lies "
                                 f"{far:.4g} m from the cloud (more than {MAX_TOUCH_DISTANCE_M:g} m); touches are "
                                 f"metres in the cloud's frame{hint}")


def read_state(path: str | Path) -> CompletionState:
    """The previous call's ``state.npz`` (:meth:`CompletionState.load`), read completely; a damaged
    or foreign file is an :class:`InputError` naming it."""
    try:
        read_npz(path, fix=None)  # complete, every member's CRC
        return CompletionState.load(path)
    except FileNotFoundError as exc:
        raise InputError(str(exc)) from None
    except DamagedFile as exc:
        raise InputError(f"state file {path} {exc.problem}: pass the state.npz the previous call wrote, as it was "
                         "written (or leave --state out to start again at k = 0)") from None
    except (ValueError, KeyError, TypeError) as exc:
        raise InputError(f"state file {path}: {exc}") from None


def read_camera_json(path: str | Path) -> dict:
    """``camera_position_m`` (required) and ``view_direction`` or ``look_at_m`` (optional) of a JSON sidecar."""
    path = Path(path)
    if not path.is_file():
        raise InputError(f"camera file {path} does not exist")
    try:
        data = json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise InputError(f"camera file {path} is not JSON: {exc}") from exc
    if not isinstance(data, dict) or "camera_position_m" not in data:
        raise InputError(f"camera file {path} needs a key camera_position_m ([x, y, z] metres)")
    out = {}
    for key in ("camera_position_m", "view_direction", "look_at_m"):
        if data.get(key) is not None:
            v = np.asarray(data[key], dtype=float).reshape(-1)
            if v.shape != (3,) or not np.isfinite(v).all():
                raise InputError(f"camera file {path}: {key} must be three finite numbers, got {data[key]!r}")
            out[key] = v
    return out


def camera_from(points_m: np.ndarray, camera_position_m, view_direction=None, look_at_m=None) -> Camera:
    """The :class:`Camera`: the view direction as given (the completion normalises it), else the unit
    vector towards ``look_at_m`` (as the simulator's camera), else towards the cloud's centroid."""
    pos = np.asarray(camera_position_m, dtype=float).reshape(3)
    if view_direction is not None:
        v = np.asarray(view_direction, dtype=float).reshape(3)
        if not np.isfinite(np.linalg.norm(v)) or np.linalg.norm(v) < 1e-9:
            raise InputError(f"camera: the view direction {v.tolist()} is zero or not finite")
        return Camera(pos, v)
    if look_at_m is None:  # towards what it sees, as the simulated episodes do
        try:
            return Camera.towards_cloud(points_m, pos)
        except ValueError as exc:
            raise InputError(str(exc)) from exc
    v = np.asarray(look_at_m, dtype=float).reshape(3) - pos
    n = np.linalg.norm(v)
    if not np.isfinite(n) or n < 1e-9:
        raise InputError(f"camera: the camera position {pos.tolist()} coincides with the point it looks at")
    return Camera(pos, v / n)


def workspace_reachable(lo_m, hi_m, start_offset_m: float):
    """``reachable(target_m, approach)``: the target and the start pose ``target - start_offset_m *
    approach`` lie inside the box [lo_m, hi_m] (metres)."""
    lo, hi = np.asarray(lo_m, dtype=float).reshape(3), np.asarray(hi_m, dtype=float).reshape(3)
    if not (np.isfinite(lo).all() and np.isfinite(hi).all() and (lo < hi).all()):
        raise InputError(f"workspace: the box's low corner {lo.tolist()} must lie below its high corner {hi.tolist()}")

    def reachable(target_m, approach) -> bool:
        t = np.asarray(target_m, dtype=float)
        s = t - float(start_offset_m) * unit(approach)
        return bool(((t >= lo) & (t <= hi) & (s >= lo) & (s <= hi)).all())

    return reachable


@dataclass
class NextTouch:
    """The result of :func:`next_touch`.

    k : this step; seed : the episode seed; cloud : the :class:`Cloud` completed; step : the
    :class:`StepResult` (completion, mesh, variance, ranked ``candidates``); contacts_m : (t, 3) the
    contacts in the cloud; free_paths : :class:`FreePaths`; table_hits : rows not added (under
    ``table_margin_m``); state : the :class:`CompletionState` for the next call.
    """

    k: int
    seed: int
    cloud: Cloud
    step: StepResult
    contacts_m: np.ndarray
    free_paths: FreePaths
    table_hits: int
    state: CompletionState
    seconds: float = 0.0
    meta: dict = field(default_factory=dict)

    @property
    def candidates(self):
        return self.step.candidates


def build_cloud(points_m: np.ndarray, camera: Camera, touches: list[TouchRow], *, seed: int, k: int,
                settings: dict, finger_radius_m: float) -> tuple[Cloud, np.ndarray, FreePaths, int]:
    """The cloud of step ``k`` as an episode builds it: the camera cloud, then one disc per contact in
    the rows' order (``sub_seed(seed, "disc", row.k)``), contacts under ``table_margin_m`` left out.

    Returns ``(cloud, contacts_m (t, 3), free_paths, table_hits)``. A row of step ``k`` or later, or a
    second added contact of one step, raises :class:`InputError`.
    """
    disc = settings["touch_disc"]
    n_disc = disc_size(len(points_m), disc["fraction"], disc["rings"] + 1)
    cloud = Cloud.from_camera(points_m, camera.camera_position_m)
    free = FreePaths(finger_radius_m)
    contacts, added_k, table_hits = [], set(), 0
    for i, row in enumerate(touches):
        if row.k >= k:
            raise InputError(f"touch row {i + 1} has k = {row.k}, but this is step k = {k}: a touch comes after the "
                             "step that proposed it (pass the state file of the step before, or fix the rows' k)")
        a = unit(row.approach)  # the direction the finger moved along (as the simulator normalises it)
        if row.path_start_m is not None:
            free = free.add(free_segment(row.path_start_m, row.path_end_m, a, finger_radius_m), row.k, row.attempt,
                            row.contact_m is not None)
        if row.contact_m is None:
            continue
        if row.contact_m[2] < float(settings["table_margin_m"]):
            table_hits += 1
            continue
        if row.k in added_k:
            raise InputError(f"touch row {i + 1}: a second contact of step k = {row.k}; a step adds one touch "
                             "(give the other contact its own k)")
        added_k.add(row.k)
        cloud = cloud.with_touch(row.contact_m, a, n_disc, sub_seed(seed, "disc", row.k), disc)
        contacts.append(np.asarray(row.contact_m, dtype=float))
    return cloud, np.asarray(contacts, dtype=float).reshape(-1, 3), free, table_hits


def next_touch(model, points_m: np.ndarray, camera: Camera, touches: list[TouchRow] | None, *, seed: int,
               settings: dict, completion_settings: igr.CompletionSettings, policy,
               previous: CompletionState | None = None, finger_radius_m: float = 0.006,
               reachable=None, planner=None) -> NextTouch:
    """One step of Algorithm 1 on a given cloud: the ranked next touches.

    model : :class:`actvh.igr.IGRModel`. completion_settings : :class:`actvh.igr.CompletionSettings`
    (``igr.completion``).
    points_m : (n, 3) the camera cloud, metres. camera : :class:`Camera` (position, view direction).
    touches : the attempts so far (:func:`read_touches_csv`), or None.
    seed : the episode seed (:func:`actvh.core.seeds.episode_seed`). settings : the resolved ``episodes:``
    block (:func:`actvh.episode.run.episode_settings`). policy : an :class:`actvh.policies.Policy`.
    previous : the state of the step before (None: this is step 0). finger_radius_m : the finger tip's
    radius (``sim.robot.finger_radius_m``). reachable : ``(target_m, approach) -> bool`` or None.
    planner : the robot's touch planner (:class:`actvh.sim.planning.TouchPlanner`) or None.
    """
    if getattr(policy, "uses_ground_truth", False):
        raise InputError(f"policy {policy.name} reads the true object's mesh (an analysis policy of the "
                         "simulated study); a robot has no true mesh: choose another policy")
    t0 = time.perf_counter()
    pts = np.asarray(points_m, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 3 or len(pts) < int(settings["min_camera_points"]):
        raise InputError(f"the camera cloud has {len(pts)} points, fewer than episodes.min_camera_points = "
                         f"{settings['min_camera_points']}")
    meta = {"seed": int(seed), "policy": policy.name, "camera_points": int(len(pts))}
    if previous is not None:
        for key in ("seed", "policy", "camera_points"):
            if key in previous.meta and previous.meta[key] != meta[key]:
                raise InputError(f"the state file was written for {key} = {previous.meta[key]!r}, this call has "
                                 f"{meta[key]!r}: use the same seed/run, policy and camera cloud in every call")
        if np.asarray(previous.chain_latents).shape[-1] != model.latent_size:
            raise InputError(f"the state file's latents have {np.asarray(previous.chain_latents).shape[-1]} values, "
                             f"the checkpoint's latent has {model.latent_size}")
    why = cloud_problem(pts, camera)
    if why:
        raise InputError(f"the camera cloud: {why}")
    check_touch_rows(list(touches or []), pts)
    k = 0 if previous is None else int(previous.k) + 1
    cloud, contacts, free, table_hits = build_cloud(pts, camera, list(touches or []), seed=seed, k=k,
                                                    settings=settings, finger_radius_m=finger_radius_m)
    with_variance = policy.name in settings["uncertainty_policies"] or bool(getattr(policy, "needs_variance", False))
    step = run_step(model, cloud, camera, k=k, seed=seed, settings=settings,
                    completion_settings=completion_settings, previous=previous,
                    with_variance=with_variance, policy=policy, contacts_m=contacts, free_paths=free,
                    reachable=reachable, planner=planner)
    len(step.candidates)  # the robot is given the whole ranking: read it now (a LazyCandidates checks as it reads)
    return NextTouch(k=k, seed=int(seed), cloud=cloud, step=step, contacts_m=contacts, free_paths=free,
                     table_hits=table_hits, state=step.state(meta), seconds=time.perf_counter() - t0, meta=meta)


def _touch_json(cand, start_offset_m: float, beyond_m: float) -> dict:
    a = np.asarray(cand.approach, dtype=float)
    t = np.asarray(cand.target_m, dtype=float)
    return {"target_m": t.tolist(), "approach": a.tolist(), "start_m": (t - start_offset_m * a).tolist(),
            "end_m": (t + beyond_m * a).tolist(), "score": float(cand.score), "info": _jsonable(cand.info)}


def write_outputs(result: NextTouch, out_dir: str | Path, *, start_offset_m: float, beyond_m: float,
                  inputs: dict | None = None) -> dict:
    """Write ``next_touch.json``, ``reconstruction.ply`` (or ``reconstruction.failed.json``), ``state.npz`` and
    ``cloud.ply`` (the merged cloud with normals) into ``out_dir``; returns the JSON record.

    The touch: ``target_m``, unit ``approach`` (direction of motion), ``start_m = target_m - start_offset_m *
    approach`` (where the straight motion starts), ``end_m = target_m + beyond_m * approach`` (how far it may
    go without contact), ``score``; ``alternatives`` are the next candidates in rank order (try them when a
    touch meets nothing or cannot be made).
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    for name in OUTPUT_FILES.values():
        (out / name).unlink(missing_ok=True)
    step = result.step
    if step.mesh is not None:
        step.mesh.export(out / OUTPUT_FILES["mesh"])
    else:
        (out / OUTPUT_FILES["mesh_failed"]).write_text(json.dumps(
            {"k": result.k, "status": "failed", "reason": step.failure}, indent=2))
    result.state.save(out / OUTPUT_FILES["state"])
    write_cloud(out / OUTPUT_FILES["cloud"], result.cloud.points_m, result.cloud.normals_m)
    cands = [_touch_json(c, start_offset_m, beyond_m) for c in step.candidates]
    seconds_policy = step.policy_seconds()[0]
    record: dict[str, Any] = {
        "k": result.k, "seed": result.seed, "policy": result.meta.get("policy"),
        "units": "metres, the cloud's world frame (table top at z = 0); approach: unit direction of motion",
        "next_touch": cands[0] if cands else None, "alternatives": cands[1:],
        "reason": None if cands else step.policy_info.get("reason", "the policy proposed no touch"),
        "policy_info": _jsonable(step.policy_counts()),
        "reconstruction": OUTPUT_FILES["mesh"] if step.mesh is not None else None,
        "reconstruction_failure": step.failure, "state": OUTPUT_FILES["state"], "cloud": OUTPUT_FILES["cloud"],
        "camera_points": result.meta.get("camera_points"), "cloud_points": int(len(result.cloud.points_m)),
        "contacts": int(len(result.contacts_m)), "table_hits": int(result.table_hits),
        "free_space": result.free_paths.summary(),
        "frame": {"centre_m": step.frame.centre_m.tolist(), "scale": float(step.frame.scale)},
        "max_variance": None if not np.isfinite(step.variance).any() else float(np.nanmax(step.variance)),
        "completion": _jsonable(step.completion.info),
        "seconds": {"completion": step.seconds_completion, "uncertainty": step.seconds_uncertainty,
                    "policy": seconds_policy, "total": result.seconds},
        "inputs": _jsonable(inputs or {}),
    }
    (out / OUTPUT_FILES["touch"]).write_text(json.dumps(_jsonable(record), indent=2))
    return record


def next_touch_from_files(cloud_path, checkpoint_path, out_dir, *, config_path=None, camera_path=None,
                          camera_position_m=None, view_direction=None, look_at_m=None, touches_path=None,
                          state_path=None, policy: str = "actvh", run: str | None = None, rep: int = 0,
                          seed: int | None = None, workspace_m=None, robot: str = "none",
                          filter_cloud: bool = False) -> dict:
    """:func:`next_touch` from files, writing :func:`write_outputs` into ``out_dir``; returns the JSON record.

    cloud_path : PLY, metres. checkpoint_path : an IGR ``model.pt``. config_path : a config YAML
    (validated against the workflow's schema; None: its defaults). Camera: ``camera_path`` (JSON sidecar)
    or ``camera_position_m`` (plus ``view_direction`` or ``look_at_m``; default: towards the cloud's
    centroid). touches_path : the touches CSV (None: no touches yet). state_path : the previous call's
    ``state.npz`` (None: the first call, k = 0). The seed: ``seed``, else ``episode_seed(episodes.seed,
    run, rep)`` (the same for every policy). workspace_m : ``(lo (3,), hi (3,))`` metres or None (everything reachable).
    robot : ``"none"`` or ``"kinova_gen3"``: plan each candidate with the simulator's robot (module docstring).
    filter_cloud : first give the cloud the simulated camera's cloud stage (the config's ``sim.cloud``:
    voxel downsampling, then statistical outlier removal; :func:`actvh.sim.camera.filter_cloud`), for a raw
    camera cloud; the simulated episodes' clouds have had it already.
    """
    cfg = load_config(config_path, workflow=False)
    points = read_camera_cloud(cloud_path)
    raw_points = len(points)
    if filter_cloud:
        points = filter_camera_cloud(points, cfg["sim"]["cloud"])
    cam_args = {"camera_position_m": camera_position_m, "view_direction": view_direction, "look_at_m": look_at_m}
    if camera_path is not None:
        if camera_position_m is not None:
            raise InputError("give the camera either as a JSON file or as a position, not both")
        for key, value in read_camera_json(camera_path).items():
            if cam_args[key] is not None:
                raise InputError(f"camera file {camera_path} gives {key}, and so does the call: give it once")
            cam_args[key] = value
    if cam_args["camera_position_m"] is None:
        raise InputError("the camera position is needed (a JSON file with camera_position_m, or the position)")
    if cam_args["view_direction"] is not None and cam_args["look_at_m"] is not None:
        raise InputError("give the camera's view direction or its look-at point, not both")
    camera = camera_from(points, **cam_args)
    if seed is None:
        if run is None:
            raise InputError("a seed or a run name is needed (the episode seed derives from the run and rep)")
        seed = episode_seed(cfg["episodes"]["seed"], run, rep)
    episodes = dict(cfg["episodes"])
    settings = episode_settings({k: v for k, v in episodes.items() if k not in BUILTIN_POLICIES})
    pol = make_policy(policy, policy_settings(policy, episodes, cfg.get("policy_params")),
                      cfg.get("policy_packages", []))
    try:
        completion_settings = igr.CompletionSettings.from_config(cfg["igr"])
        model = igr.load_model(checkpoint_path, cfg["igr"])
    except DamagedFile as exc:
        raise InputError(f"checkpoint {checkpoint_path} {exc.problem}: copy it again (an IGR model.pt)") from None
    except ValueError as exc:  # a checkpoint of another network
        raise InputError(str(exc)) from None
    previous = read_state(state_path) if state_path is not None else None
    touches = read_touches_csv(touches_path) if touches_path is not None else []
    touch_cfg = cfg["sim"]["touch"]
    reachable = None
    if workspace_m is not None:
        reachable = workspace_reachable(workspace_m[0], workspace_m[1], touch_cfg["start_offset_m"])
    planner = None
    if robot == "kinova_gen3":
        planner = TouchPlanner(cfg["sim"])
    elif robot != "none":
        raise InputError(f"robot {robot!r}: 'none' or 'kinova_gen3'")
    result = next_touch(model, points, camera, touches, seed=int(seed), settings=settings,
                        completion_settings=completion_settings, policy=pol,
                        previous=previous, finger_radius_m=float(cfg["sim"]["robot"]["finger_radius_m"]),
                        reachable=reachable, planner=planner)
    inputs = {"cloud": str(cloud_path), "checkpoint": str(checkpoint_path), "config": str(config_path),
              "touches": None if touches_path is None else str(touches_path),
              "state": None if state_path is None else str(state_path), "run": run, "rep": rep,
              "camera_position_m": camera.camera_position_m, "view_direction": camera.view_direction,
              "workspace_m": None if workspace_m is None else [list(map(float, w)) for w in workspace_m],
              "robot": robot, "filter_cloud": bool(filter_cloud), "raw_cloud_points": raw_points}
    return write_outputs(result, out_dir, start_offset_m=float(touch_cfg["start_offset_m"]),
                         beyond_m=float(touch_cfg["beyond_m"]), inputs=inputs)
