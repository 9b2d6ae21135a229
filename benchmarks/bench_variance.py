"""Does the shape samples' variance sit where the reconstruction is wrong? Chains against a trajectory.

For each Act-VH episode of a finished run and each chosen k, the episode's own cloud (``cloud_k{k}.ply``,
touch mask, camera) is completed twice from the same random seed -- with ``shape_samples: chains``
(3 independent chains, the default) and with ``shape_samples: trajectory`` (the paper: one chain's latent
every 50 steps) -- 300 steps each, everything else as configured. For both, the per-voxel occupancy
variance is compared with the voxel error of that completion's reconstruction against the true object
(``object_world.ply``): the Pearson correlation over the voxels near either surface, and the fraction of
maximum-variance voxels that are wrong (:func:`bench_touches.variance_error`).

    python benchmarks/bench_variance.py --episodes results/episodes/actvh --reps 0 --ks 1,3

Prints a table per mode and the paired difference (chains minus trajectory) with its bootstrap interval
and Wilcoxon p over the (run, k) pairs.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(REPO / "benchmarks"))


def one(ep_dir: Path, k: int, model, cfg: dict, mode: str) -> dict:
    import trimesh

    from actvh import igr, uncertainty
    from actvh.episode import completion_normals, sub_seed
    from actvh.touch_cloud import read_cloud
    from actvh import episode_files as files
    from bench_touches import variance_error

    info = json.loads((ep_dir / files.EPISODE_JSON).read_text())
    pts, nrm = read_cloud(ep_dir / files.cloud(k))
    mask = np.load(ep_dir / files.touch_mask(k))
    comp = igr.completion_config(model)
    nrm_c, w = completion_normals(pts, nrm, mask, comp["touch_normals"])
    t0 = time.process_time()
    c = igr.complete(model, pts, nrm_c, steps=int(comp["steps"]), seed=sub_seed(info["seed"], "complete", k),
                     normal_weights=w, view_direction=np.asarray(info["view_direction"]),
                     camera_position_m=np.asarray(info["camera_position_m"]), shape_samples=mode)
    res, bounds = int(info["resolution"]), float(info["bounds"])
    vol = igr.sdf_grid(model, c.latent, res, bounds)
    grids = igr.occupancy_grids(model, c.shape_samples, res, bounds, offsets_norm=c.sample_offsets_norm)
    var = uncertainty.occupancy_variance(grids)
    cpu = time.process_time() - t0
    truth = trimesh.load(ep_dir / files.OBJECT_WORLD, force="mesh", process=False)
    with tempfile.TemporaryDirectory() as tmp:
        np.savez(Path(tmp) / files.uncertainty(k), variance=var, occupied=vol < 0, centre_m=c.frame.centre_m,
                 scale=c.frame.scale, bounds=bounds)
        stats = variance_error(Path(tmp), k, truth)
    return {"run": info["run"], "rep": info["rep"], "k": k, "mode": mode, "samples": len(c.shape_samples),
            "cpu_s": cpu, **stats}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--episodes", default=str(REPO / "results/episodes/actvh"))
    ap.add_argument("--model", default=str(REPO / "results/igr/model.pt"))
    ap.add_argument("--config", default=str(REPO / "config/config.yaml"))
    ap.add_argument("--reps", default="0")
    ap.add_argument("--ks", default="1,3")
    ap.add_argument("--out", default=None, help="write the rows as CSV here")
    args = ap.parse_args(argv)
    import torch
    import yaml
    from snakemake.utils import validate

    from actvh import igr
    from actvh.stats import paired_comparison

    torch.set_num_threads(1)
    cfg = yaml.safe_load(Path(args.config).read_text())
    validate(cfg, str(REPO / "workflow/schemas/config.schema.yaml"), set_default=True)
    model = igr.load_model(args.model, cfg["igr"])
    reps = set(args.reps.split(","))
    dirs = sorted(d for d in Path(args.episodes).glob("*/*") if d.name in reps and (d / "episode.json").is_file())
    rows = []
    for d in dirs:
        for k in [int(x) for x in args.ks.split(",")]:
            if not (d / f"cloud_k{k}.ply").is_file():
                continue
            for mode in ("chains", "trajectory"):
                r = one(d, k, model, cfg, mode)
                rows.append(r)
                print(f"{r['run']} rep {r['rep']} k={k} {mode:10s}: corr {r.get('var_err_corr', np.nan):.3f}, "
                      f"wrong among max-variance voxels {r.get('top_var_error_fraction', np.nan):.3f} "
                      f"({r['cpu_s']:.1f} CPU s)", flush=True)
    df = pd.DataFrame(rows)
    if args.out:
        df.to_csv(args.out, index=False)
    print(df.groupby("mode")[["var_err_corr", "top_var_error_fraction", "max_variance", "cpu_s"]].mean().round(3)
          .to_string())
    a = df[df["mode"] == "chains"].set_index(["run", "rep", "k"])
    b = df[df["mode"] == "trajectory"].set_index(["run", "rep", "k"])
    idx = a.index.intersection(b.index)
    for col in ("var_err_corr", "top_var_error_fraction"):
        r = paired_comparison(a.loc[idx, col].to_numpy(), b.loc[idx, col].to_numpy(), lower_is_better=False)
        print(f"chains minus trajectory, {col}: {r['mean_diff']:+.3f} [{r['ci_low']:+.3f}, {r['ci_high']:+.3f}], "
              f"Wilcoxon p = {r['p_wilcoxon']:.3g}, chains higher in {r['wins']} of {r['n']}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
