"""The cloud stage (``sim.cloud``) tuned for a camera: each setting's cloud against the true surface, and the
first completion from it (run by hand, on the validation split).

    python benchmarks/cloud_stage.py --config config/config.yaml config/validation.yaml \\
        config/studies/realistic_camera_validation.yaml --results <run>/results --model <run>/results/igr/model.pt \\
        [--voxels 0.002,0.003,0.005] [--stds 1,2,3] [--crops 0,0.003,0.005,0.008] [--complete 0.003/2/0.005 ...]
        [--runs R1,R2] [--jobs 2] [--csv out.csv]

Per test run (the config's ``test_objects``, or ``--runs``) the camera of the merged config (its ``sim.noise``
and ``sim.segmentation``) looks once with the episode's capture seed (repetition 0) and no cloud stage; every
setting (voxel size, statistical outlier removal's std ratio with the config's neighbours, table crop) then
filters the same raw points with :func:`actvh.sim.camera.filter_cloud`. Scored against the simulator's true
object (for scoring only): points kept, their distance to the true surface (median and the share farther than
3 mm), and the coverage: the share of a perfect camera's cloud (no noise, exact segmentation, the default
stage) with a kept point within 3 mm. Settings named in ``--complete`` (``voxel/std/crop``) are also
completed as an episode's first step (:func:`actvh.episode.step.run_step`, k = 0, the config's completion)
and IGR's mesh scored with the config's metrics. Medians over runs, and object means, are printed; one
torch thread per job.
"""

from __future__ import annotations

import argparse
import itertools
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

#: a point farther than this from the true surface is counted as wrong; coverage uses the same radius
NEAR_M = 0.003


def _label(voxel: float, std: float, crop: float) -> str:
    return f"{voxel:g}/{std:g}/{crop:g}"


def _numbers(text: str, what: str) -> list[float]:
    """``"0.002,0.003"`` -> [0.002, 0.003]; a ValueError naming ``what`` for anything else."""
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        raise ValueError(f"{what}: {text!r} is not a comma-separated list of numbers") from None
    if any(v < 0 for v in values):
        raise ValueError(f"{what}: {text!r} has a negative value")
    return values


def _setting(text: str) -> tuple[float, float, float]:
    """``"0.003/2/0.005"`` -> (voxel_m, outlier_std, table_crop_m); a ValueError naming ``--complete`` else."""
    parts = text.split("/")
    if len(parts) != 3:
        raise ValueError(f"--complete: {text!r} is not voxel_m/outlier_std/table_crop_m (e.g. 0.003/2/0.005)")
    return tuple(_numbers(",".join(parts), f"--complete {text!r}"))


def _one(task: dict) -> list[dict]:
    import torch

    from actvh import igr, sim
    from actvh.core import metrics as M
    from actvh.core.files import read_mesh
    from actvh.core.sample import sample_points, sample_surface
    from actvh.core.seeds import episode_seed, sub_seed
    from actvh.data.dataset import split_run
    from actvh.episode.run import episode_settings
    from actvh.episode.step import Camera, Cloud, run_step
    from actvh.pipeline.config_check import load_config
    from actvh.sim.camera import filter_cloud

    torch.set_num_threads(1)
    cfg = load_config(task["config"])
    run, results = task["run"], Path(task["results"])
    obj, _ = split_run(run)
    mesh = read_mesh(results / "dataset" / obj / "mesh.ply")
    s = episode_settings(cfg["episodes"])
    seed = episode_seed(s["seed"], run, 0)
    raw_sim = {**cfg["sim"], "cloud": {**cfg["sim"]["cloud"], "voxel_m": 0.0, "outlier_neighbours": 0,
                                       "table_crop_m": 0.0}}
    scene = sim.build_scene(mesh, run, raw_sim, cache_dir=results / "sim")
    raw = scene.capture(seed=sub_seed(seed, "capture"))
    perfect_sim = {**cfg["sim"], "noise": {**cfg["sim"]["noise"], "enabled": False},
                   "segmentation": {**cfg["sim"]["segmentation"], "leak_px": 0, "thin_px": 0},
                   "cloud": dict(cfg["sim"]["cloud"], table_crop_m=0.0)}
    perfect = sim.build_scene(mesh, run, perfect_sim, cache_dir=results / "sim").capture(seed=sub_seed(seed, "capture"))
    truth = scene.object_mesh_world
    surface = sample_surface(truth, 200_000, seed=0)[0]
    metrics = M.metric_params(cfg.get("metrics"))  # the truth's Chamfer samples and voxels, once per run
    truth_points, truth_voxels = sample_points(truth, metrics["chamfer_samples"], metrics["seed"] + 1), {}
    model = settings = None
    if task["complete"]:
        model = igr.load_model(task["model"], cfg["igr"])
        settings = igr.CompletionSettings.from_config(cfg["igr"])
    rows = []
    for voxel, std, crop in task["grid"]:
        cloud_cfg = {**cfg["sim"]["cloud"], "voxel_m": voxel, "outlier_std": std, "table_crop_m": crop}
        pts = filter_cloud(raw.points_m, cloud_cfg)
        err = M.nearest_distances(pts, surface) if len(pts) else np.array([np.nan])
        cover = M.nearest_distances(perfect.points_m, pts) if len(pts) else np.array([np.inf])
        row = {"run": run, "setting": _label(voxel, std, crop), "voxel_m": voxel, "outlier_std": std,
               "table_crop_m": crop, "points": len(pts), "error_median_mm": float(np.median(err) * 1000),
               "wrong_share": float(np.mean(err > NEAR_M)), "coverage": float(np.mean(cover <= NEAR_M))}
        if _label(voxel, std, crop) in task["complete"] and len(pts) >= int(s["min_camera_points"]):
            view = Camera.towards_cloud(pts, raw.camera_position_m)
            step = run_step(model, Cloud.from_camera(pts, raw.camera_position_m), view, k=0, seed=seed,
                            settings=s, completion_settings=settings, previous=None, with_variance=False,
                            free_paths=None)
            if step.mesh is None:
                row.update(chamfer_mm=np.nan, jaccard=np.nan, status="failed")
            else:
                scores = M.evaluate(step.mesh, truth, metrics, truth_points, truth_voxels)
                row.update(chamfer_mm=scores["chamfer_mm"], jaccard=scores["jaccard"], status="ok")
        rows.append(row)
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--config", nargs="+", required=True, help="config files, merged in order")
    ap.add_argument("--results", required=True, help="a run's results/ (its dataset meshes and sim caches)")
    ap.add_argument("--model", help="the IGR checkpoint (needed with --complete)")
    ap.add_argument("--voxels", default="0.002,0.003,0.005", help="sim.cloud.voxel_m values (metres)")
    ap.add_argument("--stds", default="1,2,3", help="sim.cloud.outlier_std values")
    ap.add_argument("--crops", default="0,0.003,0.005,0.008", help="sim.cloud.table_crop_m values (metres)")
    ap.add_argument("--complete", nargs="*", default=[], help="settings voxel/std/crop to complete as step 0")
    ap.add_argument("--runs", default=None, help="comma-separated test runs (default: the config's test_objects)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--csv", default=None)
    args = ap.parse_args(argv)

    import pandas as pd

    from actvh.analysis.stats import object_of
    from actvh.igr.precision import TIMING_FLAGS, cpu_flags
    from actvh.pipeline.config_check import load_config

    cfg = load_config(args.config)
    runs = args.runs.split(",") if args.runs else list(cfg["test_objects"])
    try:
        axes = [sorted(set(_numbers(text, flag))) for text, flag in
                ((args.voxels, "--voxels"), (args.stds, "--stds"), (args.crops, "--crops"))]
        chosen = [_setting(c) for c in args.complete]
    except ValueError as err:
        ap.error(str(err))
    if chosen and not args.model:
        ap.error("--complete needs --model")
    grid = list(itertools.product(*axes))
    grid += [c for c in chosen if c not in grid]
    complete = [_label(*c) for c in chosen]
    tasks = [{"config": args.config, "results": args.results, "model": args.model, "run": r, "grid": grid,
              "complete": complete} for r in runs]
    rows = []
    with ProcessPoolExecutor(args.jobs) as pool:
        for i, out in enumerate(pool.map(_one, tasks)):
            rows += out
            print(f"# run {i + 1} of {len(tasks)}: {tasks[i]['run']}", file=sys.stderr, flush=True)
    table = pd.DataFrame(rows)
    if args.csv:
        table.to_csv(args.csv, index=False)
    table["object"] = table["run"].map(object_of)
    cols = [c for c in ("points", "error_median_mm", "wrong_share", "coverage", "chamfer_mm", "jaccard")
            if c in table]
    per_object = table.groupby(["setting", "object"])[cols].mean().groupby("setting").mean()
    flags = " ".join(sorted(cpu_flags(names=TIMING_FLAGS))) or "none of " + " ".join(TIMING_FLAGS)
    print(f"# {len(runs)} runs ({table['object'].nunique()} objects), {len(grid)} settings "
          f"(voxel_m/outlier_std/table_crop_m); object means; CPU flags: {flags}")
    print(per_object.round(3).to_markdown())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
