"""A touch episode: Algorithm 1 of the paper, closed in the simulator.

One episode = one (policy, test run, repetition)::

    capture the camera cloud; estimate its normals (towards the camera)
    for k = 0 .. N:
        complete the cloud with IGR (igr.completion.steps at k = 0, steps_after_touch warm-started
        after), keep shape samples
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

Outputs (docs/architecture.md, "episodes"), under ``out_dir``: ``cloud_k{k}.ply``,
``touch_points_k{k}.npy``, ``igr_k{k}.ply`` or ``igr_k{k}.failed.json``, ``uncertainty_k{k}.npz``
for k = 0..N, ``touches.csv``, ``timings.csv``, ``object_world.ply``, ``episode.json``. The
touches table holds no timings (they are in ``timings.csv`` and in ``episode.json``'s steps), so
that rerunning an episode rewrites it byte for byte.

Seeds: :func:`episode_seed` mixes the base seed, the run, the policy and the repetition with
SHA-256 (not Python's salted ``hash``), and every random draw of the episode derives from it
(:func:`sub_seed`), so rerunning one episode gives the same touches.
"""

from __future__ import annotations

import csv
import hashlib
import json
import logging
import time
from pathlib import Path
from typing import Any

import numpy as np

from actvh import episode_files, uncertainty
from actvh.policies import PolicyState, make_policy
from actvh.touch_cloud import DEFAULTS as DISC_DEFAULTS
from actvh.touch_cloud import disc_size, touch_disc, write_cloud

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
    "uncertainty_policies": ["actvh"],
}

#: Columns of ``touches.csv``: one row per attempt, what was tried and what happened (no timings).
CSV_COLUMNS = [
    "k", "attempt", "target_x_m", "target_y_m", "target_z_m", "approach_x", "approach_y", "approach_z",
    "perceived_x_m", "perceived_y_m", "perceived_z_m", "true_x_m", "true_y_m", "true_z_m", "error_mm",
    "outcome", "touched", "added", "reason", "score",
]
#: Columns of ``timings.csv``: the same rows' wall-clock seconds (per-step phases on attempt 0 only).
TIMING_COLUMNS = ["k", "attempt", "seconds_completion", "seconds_uncertainty", "seconds_policy", "seconds_touch"]
#: Every file name (glob) an episode writes in its folder (actvh.episode_files).
OUTPUT_PATTERNS = episode_files.PATTERNS


class ObjectNotSeenError(RuntimeError):
    """The camera sees (almost) nothing of the object."""


def stable_hash(*parts: Any) -> int:
    """A 63-bit integer from the string forms of ``parts`` (SHA-256; stable across processes)."""
    text = "\x1f".join(str(p) for p in parts)
    return int.from_bytes(hashlib.sha256(text.encode()).digest()[:8], "little") >> 1


def episode_seed(base_seed: int, run: str, policy: str, rep: int) -> int:
    """The seed of one episode, from the config's base seed, the run, the policy and the repetition."""
    return stable_hash("episode", int(base_seed), run, policy, int(rep))


def sub_seed(seed: int, *label: Any) -> int:
    """A 31-bit seed for one random draw of an episode (``label`` e.g. ``("touch", k, attempt)``)."""
    return stable_hash(seed, *label) % (2**31 - 1)


def episode_settings(params: dict | None) -> dict:
    """:data:`DEFAULTS` updated by ``params`` (the ``episodes:`` block); unknown keys raise ValueError.

    Policy sub-blocks (``actvh``, ``random``, ``gpis``) and the job resources (``threads``,
    ``mem_mb``, ``runtime_min``) pass through untouched.
    """
    params = dict(params or {})
    passthrough = {"actvh", "random", "gpis", "threads", "mem_mb", "runtime_min"}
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
    return out


def completion_normals(points_m: np.ndarray, normals_m: np.ndarray, touch_mask: np.ndarray,
                       touch_normals: str) -> tuple[np.ndarray, np.ndarray | None]:
    """Normals (n, 3) and per-point normal weights (n,) or None that the completion gets for a cloud.

    points_m, normals_m : (n, 3) the episode's cloud (metres) and its normals (camera points: estimated
    towards the camera; touch points: minus the approach). touch_mask : (n,) bool, touch points.
    touch_normals (``igr.completion.touch_normals``): ``approach`` -- as they are, weight 1 (the paper);
    ``none`` -- weight 0 on touch points (position only); ``estimated`` -- touch points get normals
    estimated on the merged cloud (Open3D, 30 neighbours), oriented to agree with minus the approach.
    """
    mask = np.asarray(touch_mask, dtype=bool)
    if touch_normals == "approach" or not mask.any():
        return normals_m, None
    if touch_normals == "none":
        return normals_m, np.where(mask, 0.0, 1.0)
    if touch_normals == "estimated":
        from actvh import igr

        pts = np.asarray(points_m, dtype=float)
        # orientation is fixed below; any viewpoint keeps Open3D from the slow consistent propagation
        est = igr.estimate_normals(pts, camera_position_m=pts.mean(axis=0) + 10.0, knn=30)
        flip = np.einsum("ij,ij->i", est, normals_m) < 0
        est[flip] = -est[flip]
        out = np.array(normals_m, dtype=float, copy=True)
        out[mask] = est[mask]
        return out, None
    raise ValueError(f"igr.completion.touch_normals must be none, approach or estimated, got {touch_normals!r}")


def clear_outputs(out_dir: str | Path) -> None:
    """Remove the files of an earlier run of this episode (only the names this module writes,
    :data:`OUTPUT_PATTERNS`), so that a run that fails leaves none of them behind."""
    out_dir = Path(out_dir)
    for pattern in OUTPUT_PATTERNS:
        for f in out_dir.glob(pattern):
            f.unlink()


def _vec(v, n=3):
    return [float("nan")] * n if v is None else [float(x) for x in np.asarray(v, dtype=float).reshape(n)]


def _jsonable(x):
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return _jsonable(x.tolist())
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, (np.floating, float)):
        return None if not np.isfinite(x) else float(x)
    if isinstance(x, (np.bool_,)):
        return bool(x)
    return x


class _Step:
    """Completion, reconstruction and uncertainty of one k (timed)."""

    def __init__(self, model, points, normals, mask, k, settings, completion_cfg, seed, previous, camera,
                 with_variance: bool = True):
        from actvh import igr

        res, bounds = int(settings["resolution"]), float(settings["bounds"])
        cfg = igr.completion_config(model)
        cfg.update({key: v for key, v in completion_cfg.items() if v is not None})
        t0, c0 = time.perf_counter(), time.process_time()
        steps = cfg["steps"] if k == 0 else cfg["steps_after_touch"]
        normals_c, weights = completion_normals(points, normals, mask, cfg["touch_normals"])
        kwargs = dict(steps=int(steps), sample_every=cfg["sample_every"], seed=sub_seed(seed, "complete", k),
                      normal_weights=weights, camera_position_m=camera.camera_position_m)
        if not with_variance:  # a policy that does not look at the variance: the reconstruction's chain only
            kwargs["chains"] = 1
        if previous is not None:
            kwargs["init_latent"] = previous.chain_latents
        if k == 0 or bool(cfg["refit_frame"]):
            kwargs["view_direction"] = camera.view_direction
            if previous is not None:
                kwargs["init_centres_m"] = previous.chain_centres_m
        else:
            kwargs.update(frame=previous.frame, init_offsets=previous.chain_offsets_norm,
                          view_direction=camera.view_direction)
        self.completion = igr.complete(model, points, normals_c, **kwargs)
        self.frame = self.completion.frame
        self.mesh, self.failure = None, None
        vol = igr.sdf_grid(model, self.completion.latent, res, bounds)  # fp32: the mesh and its occupancy
        try:
            self.mesh = igr.mesh_from_sdf(vol, self.frame, bounds)
        except igr.NoSurfaceError as exc:
            self.failure = str(exc)
        self.seconds_completion = time.perf_counter() - t0
        self.cpu_seconds_completion = time.process_time() - c0

        t0, c0 = time.perf_counter(), time.process_time()
        self.occupied = vol < 0
        samples = self.completion.shape_samples
        offsets = self.completion.sample_offsets_norm
        if len(samples) == 0:
            samples, offsets = self.completion.latent[None], np.zeros((1, 3))
        if not with_variance:  # a policy that does not look at the variance (episodes.uncertainty_policies)
            samples, offsets = samples[:0], offsets[:0]
        # a sample equal to the final latent in the same frame has the reconstruction's grid already
        same = [bool(np.array_equal(z, self.completion.latent) and not np.any(o)) for z, o in zip(samples, offsets)]
        others = [i for i, s_ in enumerate(same) if not s_]
        grids = (igr.occupancy_grids(model, samples[others], res, bounds, offsets_norm=offsets[others]) if others
                 else np.zeros((0,) + vol.shape, dtype=bool))
        if len(others) < len(samples):
            grids = np.concatenate([grids, np.repeat(self.occupied[None], len(samples) - len(others), axis=0)])
        self.variance = (uncertainty.occupancy_variance(grids) if len(grids)
                         else np.full(vol.shape, np.nan, dtype=np.float32))
        self.n_samples = len(samples)
        self.seconds_uncertainty = time.perf_counter() - t0
        self.cpu_seconds_uncertainty = time.process_time() - c0

    def write(self, out_dir: Path, k: int, points, normals, mask, bounds) -> None:
        write_cloud(out_dir / f"cloud_k{k}.ply", points, normals)
        np.save(out_dir / f"touch_points_k{k}.npy", np.asarray(mask, dtype=bool))
        if self.mesh is not None:
            self.mesh.export(out_dir / f"igr_k{k}.ply")
        else:
            (out_dir / f"igr_k{k}.failed.json").write_text(json.dumps(
                {"k": k, "status": "failed", "reason": self.failure}, indent=2))
        np.savez_compressed(out_dir / f"uncertainty_k{k}.npz", variance=self.variance.astype(np.float32),
                            occupied=self.occupied, centre_m=self.frame.centre_m, scale=self.frame.scale,
                            bounds=bounds, n_samples=self.n_samples)


def run_episode(scene, model, policy_name: str, out_dir: str | Path, *, run: str, rep: int, touches: int,
                settings: dict | None = None, policy_params: dict | None = None) -> dict:
    """Run one episode and write every output into ``out_dir``.

    Parameters
    ----------
    scene : :class:`actvh.sim.Scene` of the test run (capture, touch, reachable, object_mesh_world).
    model : :class:`actvh.igr.IGRModel`; its ``config["completion"]`` gives the completion settings
        (``steps`` for k = 0, ``steps_after_touch`` after, ``sample_every``, ...).
    policy_name : ``"actvh"``, ``"random"`` or ``"gpis"``; policy_params : its settings.
    run : test run name (``"021_bleach_cleanser@y90"``), rep : repetition (0, 1, ...).
    touches : N, the number of touch steps.
    settings : the ``episodes:`` block (:data:`DEFAULTS`).

    Returns the ``episode.json`` record. Raises :class:`ObjectNotSeenError` naming the run when
    the camera sees fewer than ``min_camera_points`` points.
    """
    from actvh import igr

    t_start = time.perf_counter()
    s = episode_settings(settings)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    clear_outputs(out_dir)
    seed = episode_seed(s["seed"], run, policy_name, rep)
    policy = make_policy(policy_name, policy_params)
    completion_cfg = dict(model.config.get("completion", {}) or {})
    bounds = float(s["bounds"])
    disc = s["touch_disc"]

    scene.object_mesh_world.export(out_dir / "object_world.ply")
    camera = scene.capture(seed=sub_seed(seed, "capture"))
    n_cam = len(camera.points_m)
    if n_cam < int(s["min_camera_points"]):
        raise ObjectNotSeenError(
            f"episode {policy_name}/{run}/{rep}: the camera sees {n_cam} points of object {run!r} "
            f"(raw pixels {getattr(camera, 'raw_points', '?')}), fewer than episodes.min_camera_points = "
            f"{s['min_camera_points']}; check sim.camera and sim.object placement")
    points = np.asarray(camera.points_m, dtype=float)
    normals = igr.estimate_normals(points, camera.camera_position_m)
    mask = np.zeros(len(points), dtype=bool)
    n_disc = disc_size(n_cam, disc["fraction"], disc["rings"] + 1)
    log.info("episode %s/%s/%s: seed %d, %d camera points, %d points per touch, %d touches",
             policy_name, run, rep, seed, n_cam, n_disc, touches)

    with_variance = policy_name in s["uncertainty_policies"]
    rows: list[dict] = []
    steps: list[dict] = []
    contacts: list[np.ndarray] = []
    previous = None
    for k in range(touches + 1):
        try:
            step = _Step(model, points, normals, mask, k, s, completion_cfg, seed, previous, camera, with_variance)
        except ValueError as exc:  # e.g. a cloud smaller than a completion mini-batch
            raise ValueError(f"episode {policy_name}/{run}/{rep}, step k = {k}: {exc}") from exc
        previous = step.completion
        frame = step.frame
        step.write(out_dir, k, points, normals, mask, bounds)
        record = {"k": k, "points": int(len(points)), "seconds_completion": step.seconds_completion,
                  "seconds_uncertainty": step.seconds_uncertainty,
                  "cpu_seconds_completion": step.cpu_seconds_completion,
                  "cpu_seconds_uncertainty": step.cpu_seconds_uncertainty, "shape_samples": step.n_samples,
                  "max_variance": float(np.nanmax(step.variance)) if with_variance else None,
                  "frame": {"centre_m": frame.centre_m, "scale": frame.scale},
                  "completion": dict(step.completion.info),
                  "reconstruction": "ok" if step.mesh is not None else step.failure}
        if k == touches:
            steps.append(record)
            break
        log.info("touch %d of %d (%s, %s rep %s)", k + 1, touches, policy_name, run, rep)
        t0, c0 = time.perf_counter(), time.process_time()
        state = PolicyState(
            k=len(contacts), points_m=points, normals_m=normals, touch_mask=mask,
            camera_position_m=np.asarray(camera.camera_position_m, float),
            view_direction=np.asarray(camera.view_direction, float), frame=frame, bounds=bounds,
            mesh_m=step.mesh, occupied=step.occupied, variance=step.variance if with_variance else None,
            touches_m=np.asarray(contacts).reshape(-1, 3), reachable=scene.reachable)
        cands = policy.propose(state, np.random.default_rng(sub_seed(seed, "policy", k)))
        seconds_policy = time.perf_counter() - t0
        cpu_policy = time.process_time() - c0
        per_step = {"seconds_completion": step.seconds_completion, "seconds_uncertainty": step.seconds_uncertainty,
                    "seconds_policy": seconds_policy}
        record.update(seconds_policy=seconds_policy, cpu_seconds_policy=cpu_policy,
                      policy_info=dict(policy.last_info), candidates=len(cands))
        added = None
        reasons = []
        seconds_touch = cpu_touch = 0.0
        for attempt, cand in enumerate(cands[: int(s["max_attempts"])]):
            t0, c0 = time.perf_counter(), time.process_time()
            res = scene.touch(cand.target_m, cand.approach, seed=sub_seed(seed, "touch", k, attempt))
            seconds_touch += time.perf_counter() - t0
            cpu_touch += time.process_time() - c0
            ok = res.outcome == "contact" and res.perceived_m is not None
            reason = res.reason
            if ok and res.perceived_m[2] < float(s["table_margin_m"]):
                ok = False
                reason = (f"contact perceived at z = {res.perceived_m[2] * 1000:.1f} mm, under "
                          f"episodes.table_margin_m: the table, not added ({res.reason})")
            rows.append({
                "k": k, "attempt": attempt, **_xyz("target", "_m", cand.target_m),
                **_xyz("approach", "", cand.approach),
                **_xyz("perceived", "_m", res.perceived_m), **_xyz("true", "_m", res.true_m),
                "error_mm": res.error_mm, "outcome": res.outcome, "touched": res.touched or "",
                "added": ok, "reason": reason, "score": cand.score,
                **(per_step if attempt == 0 else {key: 0.0 for key in per_step}), "seconds_touch": res.seconds})
            log.info("  attempt %d: %s (%s) %.1f s", attempt, res.outcome, reason, res.seconds)
            if ok:
                added = res
                break
            reasons.append(f"attempt {attempt}: {res.outcome} ({reason})")
        if not cands:
            why = policy.last_info.get("reason", "the policy proposed no touch")
            rows.append({"k": k, "attempt": -1, **_xyz("target", "_m", None), **_xyz("approach", "", None),
                         **_xyz("perceived", "_m", None), **_xyz("true", "_m", None), "error_mm": float("nan"),
                         "outcome": "no_candidate", "touched": "", "added": False, "reason": why, "score": float("nan"),
                         **per_step, "seconds_touch": 0.0})
            reasons.append(why)
        if added is not None:
            pts, nrm = touch_disc(added.perceived_m, added.approach, n_disc,
                                  np.random.default_rng(sub_seed(seed, "disc", k)),
                                  radius_m=disc["radius_m"], rings=disc["rings"], noise_m=disc["noise_m"])
            points = np.vstack([points, pts])
            normals = np.vstack([normals, nrm])
            mask = np.concatenate([mask, np.ones(len(pts), dtype=bool)])
            contacts.append(np.asarray(added.perceived_m, dtype=float))
            record.update(outcome="contact", contact_m=added.perceived_m, error_mm=added.error_mm)
        else:
            record.update(outcome="no_contact", reason="; ".join(reasons))
            log.warning("touch %d of %d: no contact: %s", k + 1, touches, "; ".join(reasons))
        record["attempts"] = sum(1 for r in rows if r["k"] == k and r["attempt"] >= 0)
        record.update(seconds_touch=seconds_touch, cpu_seconds_touch=cpu_touch)
        steps.append(record)

    _write_csv(out_dir / "touches.csv", rows, CSV_COLUMNS)
    _write_csv(out_dir / "timings.csv", rows, TIMING_COLUMNS)
    n_contacts = len(contacts)
    status = "ok" if n_contacts == touches else ("partial" if n_contacts else "no_contact")
    info = {
        "policy": policy_name, "run": run, "rep": int(rep), "seed": seed, "touches": int(touches),
        "contacts": n_contacts, "status": status, "camera_points": n_cam, "points_per_touch": n_disc,
        "camera_position_m": camera.camera_position_m, "view_direction": camera.view_direction,
        "frame": {"centre_m": frame.centre_m, "scale": frame.scale}, "resolution": int(s["resolution"]),
        "bounds": bounds, "settings": s, "policy_params": policy.params, "steps": steps,
        "seconds": time.perf_counter() - t_start,
        "bf16": dict(zip(("fast", "why"), igr.precision.bf16_is_fast(str(model.device)))),
    }
    (out_dir / "episode.json").write_text(json.dumps(_jsonable(info), indent=2))
    log.info("episode %s/%s/%s done: %d of %d touches made contact, %.1f s", policy_name, run, rep,
             n_contacts, touches, info["seconds"])
    return info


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
                           sim_cache_dir=None, info_path=None) -> dict:
    """Load the object's mesh and the IGR checkpoint, build the scene, run :func:`run_episode`.

    mesh_path : ``results/dataset/<object>/mesh.ply`` (metres); model_path : ``results/igr/model.pt``.
    info_path : the object's ``results/dataset/<object>/info.json``: an object that cleaning
    excluded (not watertight, not in metres, ...) is refused with the manifest's reason
    (:class:`actvh.dataset.ObjectError`) before anything is loaded, so it has no episode to score.
    The policy's settings are ``episodes[policy]``.
    """
    import trimesh

    from actvh import igr, sim
    from actvh.dataset import require_usable

    # the previous run's files go first: a failure below (a bad checkpoint, an unusable mesh)
    # must not leave its igr_k*.ply and clouds looking like this run's
    clear_outputs(out_dir)
    if info_path is not None:
        require_usable(Path(info_path).parent, use=f"test_objects (run {run!r})")
    if not Path(mesh_path).is_file():
        raise FileNotFoundError(f"episode {policy}/{run}/{rep}: object mesh {mesh_path} does not exist")
    mesh = trimesh.load(mesh_path, force="mesh", process=False)
    # Denormals are flushed to zero only inside the network's own work (igr.denormals_flushed in
    # complete, sdf, sign_sdf): scipy's KD-trees and the policies' geometry run in the default mode.
    model = igr.load_model(model_path, igr_config)
    scene = sim.build_scene(mesh, run, sim_config, cache_dir=sim_cache_dir)
    episodes = dict(episodes or {})
    return run_episode(scene, model, policy, out_dir, run=run, rep=rep, touches=touches,
                       settings={k: v for k, v in episodes.items() if k not in ("actvh", "random", "gpis")},
                       policy_params=episodes.get(policy, {}))
