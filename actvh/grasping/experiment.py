"""The grasping experiment (paper section IV-C, here in simulation).

For one episode (a test run and repetition of the Act-VH policy) and one reconstruction method,
:func:`grasp_episode` plans grasps on the reconstruction after each configured number of touches
and executes the best reachable one on the true object (``object_world.ply``). One row per
trial: ``object, run, rotation, rep, method, touches, success, reason, quality, grasps,
grasp_index, width_mm, lift_mm, mass_kg, seconds_plan, seconds_execute, seconds``.

``seconds`` is the wall time of the trial: planning plus execution (IK and simulation), without
the one-off scene build; ``cpu_seconds`` the process CPU time of the same (on a shared machine the
better measure of cost).

Reasons (besides those of :mod:`actvh.grasping.execute`): ``no_reconstruction`` when the method
produced no mesh for that cloud (its ``k{k}.failed.json``).
"""

from __future__ import annotations

import logging
import time
from pathlib import Path

import numpy as np
import pandas as pd
import trimesh

from actvh.data import episode_files as files
from actvh.grasping.execute import ExecutionSettings, GraspScene, execute_grasp
from actvh.grasping.objects import DEFAULT_OBJECTS  # noqa: F401  (re-exported)
from actvh.grasping.planner import PlannerSettings, plan_grasps
from actvh.sim import cache_is_fresh, load_or_compute, placement_transform, resolve_sim_config
from actvh.core.seeds import trial_seed  # the grasp trials' seeds (re-exported)

log = logging.getLogger(__name__)

__all__ = ["COLUMNS", "grasp_episode", "collision_parts_for", "trial_seed", "DEFAULT_OBJECTS"]

COLUMNS = ["object", "run", "rotation", "rep", "method", "touches", "success", "reason", "quality",
           "grasps", "grasp_index", "width_mm", "lift_mm", "mass_kg", "seconds_plan", "seconds_execute",
           "seconds", "cpu_seconds"]


def collision_parts_for(object_world: trimesh.Trimesh, mesh_m: trimesh.Trimesh | None, cache_dir,
                        rotation: str, sim_config: dict | None, name: str = "object"):
    """Convex parts of the placed object, world frame, reusing the simulator's cache read-only.

    Parameters
    ----------
    object_world : trimesh.Trimesh
        The true object as placed (``object_world.ply``), metres.
    mesh_m : trimesh.Trimesh or None
        The cleaned mesh in its own frame (``results/dataset/<object>/mesh.ply``); None skips the
        cache and decomposes ``object_world`` in memory.
    cache_dir : path or None
        ``results/sim/<object>`` (``collision.npz``/``collision.json`` of
        :mod:`actvh.sim.collision`); never written here.
    rotation : str
        The test run's rotation label.
    sim_config : dict
        The ``sim:`` block (placement and decomposition settings).

    Returns
    -------
    list of trimesh.Trimesh
        Convex parts in the world frame.
    """
    cfg = resolve_sim_config(sim_config)
    params = cfg["collision"]
    if mesh_m is not None:
        fresh = cache_is_fresh(mesh_m, cache_dir, params)  # a stale cache is not rewritten here
        parts, _ = load_or_compute(mesh_m, cache_dir if fresh else None, params)
        T = placement_transform(mesh_m, rotation, cfg["object"]["xy_m"], cfg["object"]["yaw_deg"])
        placed = mesh_m.copy()
        placed.apply_transform(T)
        gap = np.abs(placed.bounds - object_world.bounds).max()
        if gap < 1e-3:
            out = []
            for p in parts:
                q = p.copy()
                q.apply_transform(T)
                out.append(q)
            return out
        log.warning("%s: the cleaned mesh placed by sim settings is %.1f mm off object_world.ply; "
                    "decomposing object_world.ply instead", name, gap * 1000)
    parts, _ = load_or_compute(object_world, None, params)
    return parts


def _failed_row(base: dict, reason: str) -> dict:
    return {**base, "success": False, "reason": reason, "quality": float("nan"), "grasps": 0,
            "grasp_index": -1, "width_mm": float("nan"), "lift_mm": 0.0, "seconds_plan": 0.0,
            "seconds_execute": 0.0, "seconds": 0.0, "cpu_seconds": 0.0}


def grasp_episode(recon_dir, object_world_path, *, run: str, rep: int | str, method: str, touches,
                  planner: dict | None = None, execution: dict | None = None, sim_config: dict | None = None,
                  collision_parts=None, out_csv=None) -> pd.DataFrame:
    """Plan and execute one grasp per touch count on one episode's reconstructions.

    Parameters
    ----------
    recon_dir : path
        ``results/reconstructions/<policy>/<run>/<rep>/<method>`` holding ``k{k}.ply`` or
        ``k{k}.failed.json``.
    object_world_path : path
        The true object as placed, ``results/episodes/<policy>/<run>/<rep>/object_world.ply``.
    run, rep, method : labels of the trial (``run`` may carry ``@rotation``).
    touches : iterable of int
        The touch counts k to grasp after.
    planner, execution : dict
        The ``grasping.planner`` and ``grasping.execution`` config blocks.
    sim_config : dict
        The ``sim:`` block (table, robot base, decomposition).
    collision_parts : list of trimesh.Trimesh, optional
        Convex parts of the true object in the world frame (default: decompose ``object_world``).
    out_csv : path, optional
        Where to write the rows.

    Returns
    -------
    pandas.DataFrame with :data:`COLUMNS`, one row per touch count.
    """
    recon_dir = Path(recon_dir)
    obj, _, rotation = run.partition("@")
    rotation = rotation or "r0"
    p_settings = PlannerSettings.from_config(planner)
    e_settings = ExecutionSettings.from_config(execution)
    true_mesh = trimesh.load(object_world_path, force="mesh")
    if not isinstance(true_mesh, trimesh.Trimesh) or len(true_mesh.faces) == 0:
        raise ValueError(f"grasp_episode({run}/{rep}): {object_world_path} holds no mesh")
    scene = GraspScene(true_mesh, e_settings, sim_config=sim_config, collision_parts=collision_parts,
                       name=f"{run}/{rep}")
    p_settings.table_z_m = 0.0  # the world frame's table top
    p_settings.pregrasp_m = e_settings.pregrasp_m  # the planner sweeps the approach the arm will take
    rows = []
    for k in touches:
        base = {"object": obj, "run": run, "rotation": rotation, "rep": int(rep), "method": method,
                "touches": int(k), "mass_kg": scene.object_mass_kg}
        rows.append(_trial(scene, p_settings, recon_dir, base))
    table = pd.DataFrame(rows, columns=COLUMNS)
    if out_csv is not None:
        Path(out_csv).parent.mkdir(parents=True, exist_ok=True)
        table.to_csv(out_csv, index=False)
    return table


def _trial(scene: GraspScene, p_settings: PlannerSettings, recon_dir: Path, base: dict) -> dict:
    """One trial's row: the grasps planned on ``recon_dir``'s mesh after ``base["touches"]`` touches, executed
    on the true object in ``scene``; a failed row where that reconstruction failed or is empty."""
    run, rep, method, k = base["run"], base["rep"], base["method"], base["touches"]
    ply = recon_dir / files.method_mesh(k)
    if not ply.is_file():
        if (recon_dir / files.method_failed(k)).is_file():
            log.info("%s/%s %s k=%d: no reconstruction", run, rep, method, k)
            return _failed_row(base, "no_reconstruction")
        raise FileNotFoundError(f"grasp_episode({run}/{rep}, {method}): neither {ply} nor "
                                f"{files.method_failed(k)} exists "
                                "(is grasping.touches within the episode's touches?)")
    recon = trimesh.load(ply, force="mesh")
    if not isinstance(recon, trimesh.Trimesh) or len(recon.faces) == 0:
        return _failed_row(base, "no_reconstruction")
    seed = trial_seed(run, rep, method, k)
    t0, c0 = time.perf_counter(), time.process_time()
    grasps = plan_grasps(recon, p_settings, seed=seed, name=f"{run}/{rep}/{method}/k{k}")
    t_plan = time.perf_counter() - t0
    outcome = execute_grasp(scene, grasps, seed=seed)
    cpu = time.process_time() - c0
    executed = grasps[outcome.grasp_index] if outcome.grasp_index >= 0 else None
    log.info("%s/%s %s k=%d: %s (quality %.4f, %d grasps) in %.1f s", run, rep, method, k,
             outcome.reason, outcome.quality, len(grasps), t_plan + outcome.seconds)
    return {**base, "success": bool(outcome.success), "reason": outcome.reason,
            "quality": outcome.quality, "grasps": len(grasps), "grasp_index": outcome.grasp_index,
            "width_mm": executed.width_m * 1000 if executed else float("nan"),
            "lift_mm": outcome.lift_height_m * 1000, "seconds_plan": t_plan,
            "seconds_execute": outcome.seconds, "seconds": t_plan + outcome.seconds,
            "cpu_seconds": cpu}
