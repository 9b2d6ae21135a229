"""A touch episode: Algorithm 1 of the paper, closed in the simulator.

One episode = one (policy, test run, repetition)::

    capture the camera cloud; estimate its normals (towards the camera)
    for k = 0 .. N:
        complete the cloud with IGR (igr.completion.steps at k = 0, steps_after_touch after, from
        fresh latents or warm-started: warm_start), keep shape samples
        reconstruct the mesh, voxelise the samples and the reconstruction, per-voxel variance
        write cloud_k, touch_points_k, igr_k, uncertainty_k
        if k < N:  the policy proposes touches; try them in order until one makes contact
                   (each attempt is a row of touches.csv); add the 6 mm disc at the perceived contact

``k`` counts touch *steps*: a step whose attempts all fail (no contact, unreachable, no
candidate) is recorded with the reason and the episode goes on, so ``cloud_k{k+1}`` then equals
``cloud_k{k}``. By default (``igr.completion.refit_frame``) the normalised frame is estimated
anew from each step's cloud (bounding box plus a shift along the view axis), so each step's grids
live in that step's frame, recorded in ``uncertainty_k{k}.npz``; with ``refit_frame: false`` the
first completion's frame is kept for the whole episode. Contacts perceived lower than
``table_margin_m`` above the table top (z = 0) are table hits: recorded, not added to the cloud
(the table height is known to the robot).

Each k is one :func:`actvh.episode.step.run_step` (completion, reconstruction, variance, the policy's ranked
touches); the simulator is just the source of the camera cloud and of the contacts, so
``python -m actvh next-touch`` (:mod:`actvh.episode.next_touch`) fed the same cloud and contacts gives the same
touches.

Every attempt that moved the finger (``contact`` or ``no_contact``) also records its free path
(:mod:`actvh.shape.free_space`): the tip sphere's centre from the start pose to the perceived contact, or along
the whole line; ``free_space.npz`` holds them, ``episode.json`` their counts. The completion uses them
with ``igr.completion.free_space``, the policies with ``episodes.<policy>.exclude_free_space``.

Outputs (docs/architecture.md, "episodes"), under ``out_dir``: ``cloud_k{k}.ply``,
``touch_points_k{k}.npy``, ``igr_k{k}.ply`` or ``igr_k{k}.failed.json``, ``uncertainty_k{k}.npz``
for k = 0..N, ``touches.csv``, ``timings.csv``, ``free_space.npz``, ``object_world.ply``,
``episode.json``. The touches table holds no timings (they are in ``timings.csv`` and in
``episode.json``'s steps), so that rerunning an episode rewrites it byte for byte.

Seeds: :func:`episode_seed` mixes the base seed, the run and the repetition with SHA-256 (not
Python's salted ``hash``), and every random draw of the episode derives from it (:func:`sub_seed`), so
rerunning one episode gives the same touches. The policy is not in the seed: the episodes of one (run,
repetition) share the camera cloud and the first completion exactly (a pair starts from the same
reconstruction) and draw the same random numbers after it.
"""

from __future__ import annotations

import csv
import dataclasses
import json
import logging
import itertools
import time
from pathlib import Path
from typing import Any

import numpy as np

from actvh.data import episode_files as files
from actvh import igr, sim
from actvh.data.dataset import require_usable
from actvh.core.files import read_mesh
from actvh.shape.free_space import FreePaths, free_segment
from actvh.episode.object_motion import DEFAULTS as MOTION_DEFAULTS
from actvh.episode.object_motion import ObjectFrame, PosedPlanner, check_settings, displacement_mm
from actvh.policies import BUILTIN_POLICIES, make_policy
from actvh.policies.base import LazyCandidates
from actvh.core.seeds import episode_seed, stable_hash, sub_seed
from actvh.pipeline.memo import Memo
from actvh.episode.step import Camera, Cloud, completion_normals, run_step
from actvh.episode.step import jsonable as _jsonable
from actvh.shape.touch_cloud import DEFAULTS as DISC_DEFAULTS
from actvh.shape.touch_cloud import disc_size

__all__ = ["CSV_COLUMNS", "DEFAULTS", "ObjectNotSeenError", "completion_normals", "episode_seed", "episode_settings",
           "run_episode", "run_episode_from_files", "stable_hash", "sub_seed"]

log = logging.getLogger(__name__)

#: Settings of the ``episodes:`` config block (besides the per-policy sub-blocks), schema defaults.
DEFAULTS: dict[str, Any] = {
    "seed": 0,
    "max_attempts": 5,
    "resolution": 40,
    "bounds": 1.2,
    "min_camera_points": 50,
    "table_margin_m": 0.008,
    "touch_disc": {k: DISC_DEFAULTS[k] for k in ("radius_m", "rings", "fraction", "noise_m")},
    # policies whose episodes compute the shape samples' occupancy variance (the others record NaN)
    "uncertainty_policies": [],
    # a touch may move a free object (sim.object.free): whether the robot looks again, and what it does
    "object_motion": dict(MOTION_DEFAULTS),
}

#: Columns of ``touches.csv``: one row per attempt, what was tried and what happened (no timings).
CSV_COLUMNS = [
    "k", "attempt", "target_x_m", "target_y_m", "target_z_m", "approach_x", "approach_y", "approach_z",
    "perceived_x_m", "perceived_y_m", "perceived_z_m", "true_x_m", "true_y_m", "true_z_m", "error_mm",
    "outcome", "touched", "added", "reason", "score",
    # the finger tip's free motion (actvh.shape.free_space): from the start pose to where it stopped; NaN when
    # the finger did not move (unreachable, timeout, no candidate)
    "path_start_x_m", "path_start_y_m", "path_start_z_m", "path_end_x_m", "path_end_y_m", "path_end_z_m",
]
#: Columns of ``timings.csv``: the same rows' wall-clock seconds (per-step phases on attempt 0 only).
TIMING_COLUMNS = ["k", "attempt", "seconds_completion", "seconds_uncertainty", "seconds_policy", "seconds_touch"]
#: Every file name (glob) an episode writes in its folder (actvh.data.episode_files).
OUTPUT_PATTERNS = files.PATTERNS


class ObjectNotSeenError(RuntimeError):
    """The camera sees (almost) nothing of the object."""


def episode_settings(params: dict | None) -> dict:
    """:data:`DEFAULTS` updated by ``params`` (the ``episodes:`` block); unknown keys raise ValueError.

    Policy sub-blocks (``actvh``, ``random``, ``gpis``) pass through untouched.
    """
    params = dict(params or {})
    passthrough = set(BUILTIN_POLICIES)
    unknown = set(params) - set(DEFAULTS) - passthrough
    if unknown:
        known = sorted(set(DEFAULTS) | passthrough)
        raise ValueError(f"episodes: unknown setting(s) {sorted(unknown)}; known: {known}")
    out = {**DEFAULTS, **params}
    disc = dict(DEFAULTS["touch_disc"])
    bad = set(params.get("touch_disc", {})) - set(disc)
    if bad:
        raise ValueError(f"episodes.touch_disc: unknown setting(s) {sorted(bad)}; known: {sorted(disc)}")
    disc.update(params.get("touch_disc", {}))
    out["touch_disc"] = disc
    out["object_motion"] = check_settings(params.get("object_motion", {}))
    return out


def clear_outputs(out_dir: str | Path) -> None:
    """Remove the files of an earlier run of this episode (only the names this module writes,
    :data:`OUTPUT_PATTERNS`), so that a run that fails leaves none of them behind."""
    out_dir = Path(out_dir)
    for pattern in OUTPUT_PATTERNS:
        for f in out_dir.glob(pattern):
            f.unlink()


def _vec(v, n=3):
    return [float("nan")] * n if v is None else [float(x) for x in np.asarray(v, dtype=float).reshape(n)]


def run_episode(scene, model, policy_name: str, out_dir: str | Path, *, run: str, rep: int, touches: int,
                completion_settings: igr.CompletionSettings, settings: dict | None = None,
                policy_params: dict | None = None,
                policy_packages: list[str] | tuple = (), memo=None) -> dict:
    """Run one episode and write every output into ``out_dir``.

    Parameters
    ----------
    scene : :class:`actvh.sim.Scene` of the test run (capture, touch, reachable, object_mesh_world;
        ``config["robot"]["finger_radius_m"]`` is the finger's radius for the free paths).
    model : :class:`actvh.igr.IGRModel` (the weights and how to evaluate them).
    completion_settings : :class:`actvh.igr.CompletionSettings`, ``igr.completion`` (``steps`` for k = 0,
        ``steps_after_touch`` after, ``sample_every``, ``free_space``, ...).
    policy_name : ``"actvh"``, ``"random"``, ``"gpis"`` or a module of ``policy_packages``
        (:func:`actvh.policies.make_policy`); policy_params : its settings.
    run : test run name (``"021_bleach_cleanser@y90"``), rep : repetition (0, 1, ...).
    touches : N, the number of touch steps.
    settings : the ``episodes:`` block (:data:`DEFAULTS`).
    memo : an :class:`actvh.pipeline.memo.Memo` (the workflow's ``results/memo``) or None: the first
        completion, the same for every policy, is read from it when another episode kept it there.

    Returns the ``episode.json`` record. Raises :class:`ObjectNotSeenError` naming the run when
    the camera sees fewer than ``min_camera_points`` points.
    """
    t_start = time.perf_counter()
    s = episode_settings(settings)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    clear_outputs(out_dir)
    seed = episode_seed(s["seed"], run, rep)
    policy = make_policy(policy_name, policy_params, policy_packages)
    bounds = float(s["bounds"])
    disc = s["touch_disc"]
    where = f"{policy_name}/{run}/{rep}"

    scene.reset_object()  # a free object starts where it first came to rest (frame 0)
    scene.object_mesh_world.export(out_dir / files.OBJECT_WORLD)
    camera = _first_view(scene, s, seed, where, run)
    n_cam = len(camera.points_m)
    view = Camera.towards_cloud(camera.points_m, camera.camera_position_m)  # what it sees, not the true centre
    cloud = Cloud.from_camera(camera.points_m, camera.camera_position_m)
    n_disc = disc_size(n_cam, disc["fraction"], disc["rings"] + 1)
    log.info("episode %s/%s/%s: seed %d, %d camera points, %d points per touch, %d touches",
             policy_name, run, rep, seed, n_cam, n_disc, touches)

    log.info("network without autograd: %s; SDF grid: igr.grid: %s", model.blas_why, model.grid)

    with_variance = policy_name in s["uncertainty_policies"] or bool(getattr(policy, "needs_variance", False))
    motion = ObjectFrame(np.asarray(camera.points_m, dtype=float), s["object_motion"])
    steps, rows, contacts, free, frame = _episode_steps(
        scene, model, policy, cloud, view, out_dir, completion_settings=completion_settings, settings=s,
        touches=touches, seed=seed, with_variance=with_variance, n_disc=n_disc, policy_name=policy_name, run=run,
        rep=rep, motion=motion, memo=memo)
    if memo:
        log.info("first completion: %s (%s)", "read from the memo" if memo.hits else "computed, kept in the memo",
                 memo.root)

    _write_csv(out_dir / files.TOUCHES_CSV, rows, CSV_COLUMNS)
    _write_csv(out_dir / files.TIMINGS_CSV, rows, TIMING_COLUMNS)
    free.save(out_dir / files.FREE_SPACE_NPZ)
    n_contacts = len(contacts)

    status = "ok" if n_contacts == touches else ("partial" if n_contacts else "no_contact")
    if motion.stopped:
        status = "object_moved"
    info = {
        "policy": policy_name, "run": run, "rep": int(rep), "seed": seed, "touches": int(touches),
        "contacts": n_contacts, "status": status, "camera_points": n_cam, "points_per_touch": n_disc,
        "camera_position_m": view.camera_position_m, "view_direction": view.view_direction,
        "uses_ground_truth": bool(getattr(policy, "uses_ground_truth", False)),
        "frame": {"centre_m": frame.centre_m, "scale": frame.scale}, "resolution": int(s["resolution"]),
        "bounds": bounds, "settings": s, "policy_params": policy.params, "steps": steps,
        "free_space": free.summary(), "object_motion": _motion_summary(scene, motion, steps),
        "seconds": time.perf_counter() - t_start,
        # the whole process's CPU so far (imports, model, scene and the steps): the job's own account
        "cpu_seconds_process": _process_cpu_seconds(),
        "bf16": igr.precision.bf16_evidence(str(model.device)),
        "completion": _completion_record(model, completion_settings),
    }
    (out_dir / files.EPISODE_JSON).write_text(json.dumps(_jsonable(info), indent=2))
    log.info("episode %s/%s/%s done: %d of %d touches made contact, %.1f s", policy_name, run, rep,
             n_contacts, touches, info["seconds"])
    return info


def _episode_steps(scene, model, policy, cloud: Cloud, view: Camera, out_dir: Path, *,
                   completion_settings: igr.CompletionSettings, settings: dict, touches: int, seed: int,
                   with_variance: bool, n_disc: int, policy_name: str, run: str, rep: int, motion: ObjectFrame,
                   memo=None):
    """Steps k = 0..N of an episode (each written into ``out_dir``), the touch after every step but the
    last (none after ``motion`` stopped the episode). Everything is kept in frame 0 (the first look):
    with an estimate of the object's motion the planner and the touch work in the world through it
    (:mod:`actvh.episode.object_motion`). Returns (the steps' records, the touch rows, the contacts, the free
    paths, the last frame)."""
    s, bounds, disc = settings, float(settings["bounds"]), settings["touch_disc"]
    where = f"{policy_name}/{run}/{rep}"
    truth = scene.object_mesh_world if getattr(policy, "uses_ground_truth", False) else None
    free = FreePaths(_finger_radius_m(scene))
    rows: list[dict] = []
    steps: list[dict] = []
    contacts: list[np.ndarray] = []
    previous = None
    for k in range(touches + 1):
        last = k == touches
        touching = not last and not motion.stopped
        planner = PosedPlanner(scene.planner, motion.pose) if motion.moved_estimate else scene.planner
        try:
            step = run_step(model, cloud, view, k=k, seed=seed, settings=s, completion_settings=completion_settings,
                            previous=previous, with_variance=with_variance, policy=policy if touching else None,
                            contacts_m=np.asarray(contacts).reshape(-1, 3), free_paths=free,
                            planner=planner, ground_truth_mesh_m=truth, memo=memo)
        except ValueError as exc:  # e.g. a cloud smaller than a completion mini-batch
            raise ValueError(f"episode {where}, step k = {k}: {exc}") from exc
        previous = step.state()
        frame = step.frame
        step.write(out_dir, cloud, bounds)
        record = _step_record(step, len(cloud.points_m), with_variance, len(free))
        if last:
            steps.append(record)
            break
        if not touching:
            record.update(outcome="stopped", reason="the object moved: no more touches (episodes.object_motion)",
                          attempts=0)
            steps.append(record)
            continue
        log.info("touch %d of %d (%s, %s rep %s)", k + 1, touches, policy_name, run, rep)
        added, free, shift_mm = _touch_step(scene, step, record, rows, free, k=k, seed=seed, settings=s,
                                            planner=planner)
        if scene.free or motion.checks:
            record["object_motion"] = _look_again(scene, motion, shift_mm, seed=seed, k=k)
        if added is not None:
            cloud = cloud.with_touch(added.perceived_m, added.approach, n_disc, sub_seed(seed, "disc", k), disc)
            contacts.append(np.asarray(added.perceived_m, dtype=float))
        else:
            log.warning("touch %d of %d: no contact: %s", k + 1, touches, record["reason"])
        steps.append(record)
    return steps, rows, contacts, free, frame


def _process_cpu_seconds() -> float:
    """User + system CPU seconds of this process since it started (its threads included)."""
    import resource

    ru = resource.getrusage(resource.RUSAGE_SELF)
    return float(ru.ru_utime + ru.ru_stime)


def _completion_record(model, completion_settings: igr.CompletionSettings) -> dict:
    """``igr.completion`` with its defaults (steps, gradient, free_space, ...), ``precision_used``, what
    its ``precision`` (e.g. ``auto``) resolved to on this CPU, ``blas_used``, what ``igr.blas`` resolved to
    (the manual gradient's and the grid's products), and ``grid`` (``igr.grid``)."""
    cfg = completion_settings.record()
    used, _ = igr.precision.resolve_precision(str(cfg["precision"]), str(model.device), "igr.completion.precision")
    return {**cfg, "precision_used": used, "blas_used": model.blas_used, "grid": model.grid}


def _first_view(scene, s: dict, seed: int, where: str, run: str):
    """The camera's one view of the object (``scene.capture``); :class:`ObjectNotSeenError` when it
    sees fewer than ``episodes.min_camera_points`` points."""
    camera = scene.capture(seed=sub_seed(seed, "capture"))
    n_cam = len(camera.points_m)
    if n_cam < int(s["min_camera_points"]):
        raise ObjectNotSeenError(
            f"episode {where}: the camera sees {n_cam} points of object {run!r} "
            f"(raw pixels {getattr(camera, 'raw_points', '?')}), fewer than episodes.min_camera_points = "
            f"{s['min_camera_points']}; check sim.camera and sim.object placement")
    return camera


def _step_record(step, n_points: int, with_variance: bool, n_free_paths: int) -> dict:
    """episode.json's record of one step before its touch: cloud size, times, frame, completion."""
    frame = step.frame
    return {"k": step.k, "points": int(n_points), "seconds_completion": step.seconds_completion,
            "seconds_uncertainty": step.seconds_uncertainty,
            "cpu_seconds_completion": step.cpu_seconds_completion,
            "cpu_seconds_uncertainty": step.cpu_seconds_uncertainty, "shape_samples": step.n_samples,
            "max_variance": float(np.nanmax(step.variance)) if with_variance else None,
            "frame": {"centre_m": frame.centre_m, "scale": frame.scale},
            "completion": dict(step.completion.info),
            "reconstruction": "ok" if step.mesh is not None else step.failure,
            "free_paths": n_free_paths}


def _look_again(scene, motion: ObjectFrame, shift_mm: float, *, seed: int, k: int) -> dict:
    """After touch k: the simulator's record of how far the object moved (``true_shift_mm``, ``shift_mm``,
    the touch's attempts summed; ``true_offset_mm``, from frame 0; for scoring only) and, when the robot checks
    (``episodes.object_motion.handling``), its second look (:meth:`actvh.episode.object_motion.ObjectFrame.look`)
    and how far its estimate then lies from the truth (``estimate_error_mm``)."""
    out = {"true_shift_mm": float(shift_mm),
           "true_offset_mm": displacement_mm(scene.object_pose(), np.eye(4), motion.reference_m)}
    if motion.checks:
        look = scene.capture(seed=sub_seed(seed, "look", k))
        out.update(motion.look(look.points_m), look_points=len(look.points_m))
        out["estimate_error_mm"] = displacement_mm(scene.object_pose(), motion.pose, motion.reference_m)
        if out["moved"]:
            log.info("  the second look: the object moved %.1f mm (%s)", out["look_shift_mm"], out["action"])
    return out


def _motion_summary(scene, motion: ObjectFrame, steps: list[dict]) -> dict:
    """episode.json's ``object_motion``: the handling, whether the object is free, the touches after which
    it truly moved by more than the threshold (the simulator's) and those after which the robot saw it move."""
    looked = [(st["k"], st["object_motion"]) for st in steps if st.get("object_motion")]
    looks = [m for _, m in looked]
    thr = float(motion.settings["threshold_mm"])
    return {"handling": motion.settings["handling"], "free_object": bool(scene.free),
            "moved_after": [k + 1 for k, m in looked if m["true_shift_mm"] > thr],
            "seen_moving_after": [k + 1 for k, m in looked if m.get("moved")],
            "stopped": bool(motion.stopped), "final_offset_mm": looks[-1]["true_offset_mm"] if looks else 0.0,
            "final_estimate_error_mm": looks[-1].get("estimate_error_mm") if looks else None}


def _in_frame0(res, planner: PosedPlanner):
    """A touch result made through ``planner`` (the object believed at its pose), with its points
    (perceived, true, the free path) and approach moved into frame 0."""
    def pt(v):
        return None if v is None else planner.frame0_point(v)

    return dataclasses.replace(res, perceived_m=pt(res.perceived_m), true_m=pt(res.true_m),
                               target_m=pt(res.target_m), start_m=pt(res.start_m), path_end_m=pt(res.path_end_m),
                               approach=None if res.approach is None else planner.frame0_direction(res.approach))


def _touch_step(scene, step, record: dict, rows: list[dict], free: FreePaths, *, k: int, seed: int,
                settings: dict, planner=None):
    """Try the step's candidates in order (at most ``episodes.max_attempts``) until one makes contact
    above the table; append one ``touches.csv`` row per attempt to ``rows`` (a ``no_candidate`` row when
    the policy proposed none) and the step's outcome, attempts and touch times to ``record``. With a
    :class:`actvh.episode.object_motion.PosedPlanner` as ``planner`` (an estimate of the object's motion) the
    candidates (frame 0) are executed through it and the results moved back into frame 0.

    Returns ``(result, free, shift_mm)``: the touch result that made contact (None when none did), the free
    paths with every attempt's motion added, and how far the attempts moved a free object (the
    simulator's ``object_shift_mm`` summed, for scoring only; 0 for a welded one)."""
    s = settings
    cands = step.candidates
    per_step = {"seconds_completion": step.seconds_completion, "seconds_uncertainty": step.seconds_uncertainty,
                "seconds_policy": step.seconds_policy}
    # the candidates are read one attempt at a time: a LazyCandidates checks the reachability of the next
    # one only when an attempt needs it (that time is the policy's, recorded after the attempts)
    attempts = itertools.islice(cands, int(s["max_attempts"]))
    first_row = len(rows)
    if step.cpu_seconds_trials:  # an analysis policy's trial completions, part of its policy time
        record.update(seconds_trials=step.seconds_trials, cpu_seconds_trials=step.cpu_seconds_trials)
    added = None
    reasons = []
    seconds_touch = cpu_touch = shift_mm = 0.0
    for attempt, cand in enumerate(attempts):
        t0, c0 = time.perf_counter(), time.process_time()
        if isinstance(planner, PosedPlanner):
            target, approach = planner.world_request(cand.target_m, cand.approach)
            res = scene.touch(target, approach, seed=sub_seed(seed, "touch", k, attempt),
                              picture=planner.world_picture(step.picture))
            res = _in_frame0(res, planner)
        else:
            res = scene.touch(cand.target_m, cand.approach, seed=sub_seed(seed, "touch", k, attempt),
                              picture=step.picture)
        shift_mm += float(res.extras.get("object_shift_mm", 0.0))
        seconds_touch += time.perf_counter() - t0
        cpu_touch += time.process_time() - c0
        ok, reason = _usable_contact(res, float(s["table_margin_m"]))
        path_start, path_end = _free_motion(res)
        if path_start is not None:
            free = free.add(free_segment(path_start, path_end, res.approach, free.radius_m), k, attempt,
                            res.outcome == "contact")
        rows.append({
            "k": k, "attempt": attempt, **_xyz("target", "_m", cand.target_m),
            **_xyz("approach", "", cand.approach),
            **_xyz("perceived", "_m", res.perceived_m), **_xyz("true", "_m", res.true_m),
            "error_mm": res.error_mm, "outcome": res.outcome, "touched": res.touched or "",
            "added": ok, "reason": reason, "score": cand.score,
            **(per_step if attempt == 0 else {key: 0.0 for key in per_step}), "seconds_touch": res.seconds,
            **_xyz("path_start", "_m", path_start), **_xyz("path_end", "_m", path_end)})
        log.info("  attempt %d: %s (%s) %.1f s", attempt, res.outcome, reason, res.seconds)
        if ok:
            added = res
            break
        reasons.append(f"attempt {attempt}: {res.outcome} ({reason})")
    seconds_policy, cpu_policy = step.policy_seconds()  # what the attempts read is the policy's too
    record.update(seconds_policy=seconds_policy, cpu_seconds_policy=cpu_policy, policy_info=step.policy_counts(),
                  candidates=cands.read if isinstance(cands, LazyCandidates) else len(cands))
    if len(rows) > first_row:  # the step's first attempt carries the step's times
        rows[first_row]["seconds_policy"] = seconds_policy
    if not cands:
        why = step.policy_info.get("reason", "the policy proposed no touch")
        rows.append({"k": k, "attempt": -1, **_xyz("target", "_m", None), **_xyz("approach", "", None),
                     **_xyz("perceived", "_m", None), **_xyz("true", "_m", None), "error_mm": float("nan"),
                     "outcome": "no_candidate", "touched": "", "added": False, "reason": why,
                     "score": float("nan"), **per_step, "seconds_touch": 0.0, **_xyz("path_start", "_m", None),
                     **_xyz("path_end", "_m", None)})
        reasons.append(why)
    if added is not None:
        record.update(outcome="contact", contact_m=added.perceived_m, error_mm=added.error_mm)
    else:
        record.update(outcome="no_contact", reason="; ".join(reasons))
    record["attempts"] = sum(1 for r in rows if r["k"] == k and r["attempt"] >= 0)
    record.update(seconds_touch=seconds_touch, cpu_seconds_touch=cpu_touch)
    return added, free, shift_mm


def _usable_contact(res, table_margin_m: float) -> tuple[bool, str]:
    """(whether a touch result goes into the cloud, its reason): a contact whose perceived point lies
    under ``episodes.table_margin_m`` is the table, not the object."""
    ok = res.outcome == "contact" and res.perceived_m is not None
    reason = res.reason
    if ok and res.perceived_m[2] < table_margin_m:
        ok = False
        reason = (f"contact perceived at z = {res.perceived_m[2] * 1000:.1f} mm, under "
                  f"episodes.table_margin_m: the table, not added ({res.reason})")
    return ok, reason


def _finger_radius_m(scene) -> float:
    """The finger tip's radius (``sim.robot.finger_radius_m``) of a scene, metres."""
    return float(scene.config["robot"]["finger_radius_m"])


def _free_motion(res) -> tuple[np.ndarray | None, np.ndarray | None]:
    """(start, end) of the finger tip's free motion in a touch result, or (None, None) when it did not move
    freely (unreachable, timeout, or a result without the path, e.g. a test double)."""
    if res.outcome not in ("contact", "no_contact") or getattr(res, "start_m", None) is None \
            or getattr(res, "path_end_m", None) is None:
        return None, None
    return np.asarray(res.start_m, dtype=float), np.asarray(res.path_end_m, dtype=float)


def _xyz(prefix: str, suffix: str, v) -> dict:
    x, y, z = _vec(v)
    return {f"{prefix}_x{suffix}": x, f"{prefix}_y{suffix}": y, f"{prefix}_z{suffix}": z}


def _write_csv(path: Path, rows: list[dict], columns: list[str]) -> None:
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=columns)
        w.writeheader()
        for r in rows:
            w.writerow({c: r.get(c, "") for c in columns})


def run_episode_from_files(mesh_path, model_path, out_dir, *, run: str, policy: str, rep: int, touches: int,
                           igr_config: dict, sim_config: dict | None, episodes: dict | None,
                           sim_cache_dir=None, info_path=None, memo_dir=None) -> dict:
    """Load the object's mesh and the IGR checkpoint, build the scene, run :func:`run_episode`.

    mesh_path : ``results/dataset/<object>/mesh.ply`` (metres); model_path : ``results/igr/model.pt``.
    info_path : the object's ``results/dataset/<object>/info.json``: an object that cleaning
    excluded (not watertight, not in metres, ...) is refused with the manifest's reason
    (:class:`actvh.data.dataset.ObjectError`) before anything is loaded, so it has no episode to score.
    episodes : the block :func:`actvh.pipeline.provenance.episode_params` gives: the shared settings, the
    policy's own settings as ``episodes[policy]`` (a built-in's ``episodes.<policy>``, a user policy's
    ``policy_params.<policy>``) and, for a user policy, ``episodes["policy_packages"]``.
    memo_dir : the run's ``results/memo`` (:mod:`actvh.pipeline.memo`), or None to compute everything here.
    """
    # the previous run's files go first: a failure below (a bad checkpoint, an unusable mesh)
    # must not leave its igr_k*.ply and clouds looking like this run's
    clear_outputs(out_dir)
    if info_path is not None:
        require_usable(Path(info_path).parent, use=f"test_objects (run {run!r})")
    if not Path(mesh_path).is_file():
        raise FileNotFoundError(f"episode {policy}/{run}/{rep}: object mesh {mesh_path} does not exist")
    mesh = read_mesh(mesh_path)  # read completely: a damaged mesh.ply is named (actvh.core.files)
    # Denormals are flushed to zero only inside the network's own work (igr.denormals_flushed in
    # complete, sdf, sign_sdf): scipy's KD-trees and the policies' geometry run in the default mode.
    model = igr.load_model(model_path, igr_config)
    completion_settings = igr.CompletionSettings.from_config(igr_config)
    scene = sim.build_scene(mesh, run, sim_config, cache_dir=sim_cache_dir)
    episodes = dict(episodes or {})
    packages = episodes.pop("policy_packages", [])
    own = episodes.pop(policy, {})
    return run_episode(scene, model, policy, out_dir, run=run, rep=rep, touches=touches,
                       completion_settings=completion_settings,
                       settings={k: v for k, v in episodes.items() if k not in BUILTIN_POLICIES},
                       policy_params=own, policy_packages=packages, memo=Memo(memo_dir) if memo_dir else None)
