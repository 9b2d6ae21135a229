"""Grasping without episodes: grasps planned on the true mesh and on the convex hull of the
single camera view, executed on the true object (a check of the planner and the simulator,
and the two ends of the experiment: a perfect reconstruction and the hull before any touch).

    OMP_NUM_THREADS=1 python benchmarks/bench_grasping.py --out results/grasping/benchmark.csv
        [--objects 004_sugar_box 014_lemon ...] [--repetitions 3] [--preshape 0.01]

One CPU core, a few minutes for the ten default objects (``actvh.grasping.objects.DEFAULT_OBJECTS``)
x 3 repetitions. Needs the cleaned meshes ``results/dataset/<object>/mesh.ply``. The convex
decompositions are cached in ``--cache-dir`` (default ``results/grasping/benchmark_cache/<object>``),
never in the simulator's folder. docs/grasping.md quotes the tables.
"""

from __future__ import annotations

import argparse
import logging
import time
from pathlib import Path

import pandas as pd
import trimesh

from actvh.grasping.execute import ExecutionSettings, GraspScene, execute_grasp
from actvh.grasping.experiment import DEFAULT_OBJECTS, trial_seed
from actvh.grasping.planner import PlannerSettings, plan_grasps
from actvh.sim import build_scene, load_or_compute

REPO = Path(__file__).resolve().parents[1]
log = logging.getLogger("bench_grasping")


def benchmark(objects, dataset_dir="results/dataset", cache_dir="results/grasping/benchmark_cache",
              repetitions: int = 3, planner: dict | None = None, execution: dict | None = None,
              sim_config: dict | None = None) -> pd.DataFrame:
    """One row per (run, recon in {true, hull_k0}, rep): ``success, reason, quality, grasps,
    grasp_index, lift_mm, mass_kg, seconds_plan, seconds_execute, seconds, cpu_seconds``."""
    rows = []
    for run in objects:
        obj = run.partition("@")[0]
        mesh = trimesh.load(Path(dataset_dir) / obj / "mesh.ply", force="mesh")
        scene = build_scene(mesh, run, sim_config, cache_dir=Path(cache_dir) / obj)
        cloud = scene.capture(seed=0).points_m
        parts, _ = load_or_compute(mesh, Path(cache_dir) / obj, scene.config["collision"])
        world_parts = [p.copy().apply_transform(scene.transform) for p in parts]
        grasp_scene = GraspScene(scene.object_mesh_world, ExecutionSettings.from_config(execution),
                                 sim_config=sim_config, collision_parts=world_parts, name=run)
        recons = {"true": scene.object_mesh_world, "hull_k0": trimesh.convex.convex_hull(cloud)}
        for recon_name, recon in recons.items():
            for rep in range(repetitions):
                seed = trial_seed(run, rep, recon_name, 0)
                c0, t0 = time.process_time(), time.perf_counter()
                grasps = plan_grasps(recon, PlannerSettings.from_config(planner), seed=seed, name=run)
                t_plan = time.perf_counter() - t0
                out = execute_grasp(grasp_scene, grasps, seed=seed)
                rows.append({"run": run, "recon": recon_name, "rep": rep, "success": out.success,
                             "reason": out.reason, "quality": out.quality, "grasps": len(grasps),
                             "grasp_index": out.grasp_index, "lift_mm": out.lift_height_m * 1000,
                             "mass_kg": grasp_scene.object_mass_kg, "seconds_plan": t_plan,
                             "seconds_execute": out.seconds, "seconds": t_plan + out.seconds,
                             "cpu_seconds": time.process_time() - c0, "cloud_points": len(cloud)})
                log.info("%s %s rep %d: %s", run, recon_name, rep, out.reason)
    return pd.DataFrame(rows)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--objects", nargs="*", default=DEFAULT_OBJECTS)
    ap.add_argument("--repetitions", type=int, default=3)
    ap.add_argument("--preshape", type=float, default=0.0, help="planner preshape_margin_m")
    ap.add_argument("--dataset-dir", default=str(REPO / "results/dataset"))
    ap.add_argument("--cache-dir", default=str(REPO / "results/grasping/benchmark_cache"))
    ap.add_argument("--out", required=True)
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(message)s")
    table = benchmark(args.objects, args.dataset_dir, args.cache_dir, args.repetitions,
                      planner={"preshape_margin_m": args.preshape})
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    table.to_csv(args.out, index=False)
    for recon, g in table.groupby("recon"):
        print(f"{recon}: {int(g.success.sum())}/{len(g)} held; {g.seconds.mean():.1f} s wall, "
              f"{g.cpu_seconds.mean():.1f} s CPU per trial")


if __name__ == "__main__":
    main()
