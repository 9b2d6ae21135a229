"""Ablation of the completion settings that decide whether touches count (issue "Make touches count").

Runs real episodes (simulator, the shipped or trained checkpoint) for each *variant* of
``igr.completion`` on the same test runs, policies and repetitions, then scores IGR's reconstruction
and the convex hull of the same clouds after every touch, and for Act-VH episodes how well the shape
samples' variance points at voxels where the reconstruction is wrong.

    python benchmarks/bench_touches.py run --variants paper,all --runs 003_cracker_box,035_power_drill
    python benchmarks/bench_touches.py summary            # the tables of what has been run

Variants (``--variants``, comma-separated; each is a set of ``igr.completion`` overrides):

    paper      touch_normals approach, refit_frame false, shape_samples trajectory, 150 steps after a
               touch, episodes.actvh.fallback false (the paper's choices, the project's earlier defaults)
    normals    paper + touch_normals none            frame      paper + refit_frame true
    chains     paper + 3 chains, 100 steps after     estimated  paper + touch_normals estimated
    fallback   paper + episodes.actvh.fallback true
    all        none + refit + chains + fallback, warm-started after a touch (the defaults until warm_start)
    fresh      all + warm_start false: each step after a touch completes from fresh latents, 150 steps
    fresh150   fresh with 150 steps at k = 0 too
    free       all + free space from the finger's path (issue 18): igr.completion.free_space and
               episodes.<policy>.exclude_free_space
    free_completion / free_policy   all + only the completion's / only the policies' free space
    evidence   fresh + episodes.actvh.candidates evidence: Act-VH touches the surface farthest from the
               observed cloud instead of the maximum-variance voxels (the random episodes equal fresh's)
    evidence_free  evidence + the table top counts as observed (evidence_table) + episodes.<policy>.
               exclude_free_space: no candidate where the finger has passed
    evidence_fast  evidence_free without the shape samples (episodes.uncertainty_policies []): one chain,
               as the random policy's episodes

Episodes are written under ``--out`` (default ``results/bench_touches/<variant>/<policy>/<run>/<rep>``)
and are skipped when their ``scores.csv`` exists, so an interrupted run resumes. ``--jobs`` episodes
run side by side, one torch thread each. Every printed time names the CPU's bf16 capability.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import pandas as pd

REPO = Path(__file__).resolve().parents[1]

PAPER = {"touch_normals": "approach", "refit_frame": False, "shape_samples": "trajectory", "steps_after_touch": 150,
         "warm_start": True, "fallback": False}
#: each variant: overrides of igr.completion, and ``fallback`` of episodes.actvh
VARIANTS = {
    "paper": PAPER,
    "normals": {**PAPER, "touch_normals": "none"},
    "estimated": {**PAPER, "touch_normals": "estimated"},
    "frame": {**PAPER, "refit_frame": True},
    "chains": {**PAPER, "shape_samples": "chains", "steps_after_touch": 100},
    "fallback": {**PAPER, "fallback": True},
    "all": {"touch_normals": "none", "refit_frame": True, "shape_samples": "chains", "steps_after_touch": 100,
            "warm_start": True, "fallback": True},
}
VARIANTS["fresh"] = {**VARIANTS["all"], "warm_start": False, "steps_after_touch": 150}
VARIANTS["fresh150"] = {**VARIANTS["all"], "warm_start": False, "steps": 150, "steps_after_touch": 150}
VARIANTS["free"] = {**VARIANTS["all"], "free_space": True, "exclude_free_space": True}
VARIANTS["free_completion"] = {**VARIANTS["all"], "free_space": True}
VARIANTS["free_policy"] = {**VARIANTS["all"], "exclude_free_space": True}
VARIANTS["evidence"] = {**VARIANTS["fresh"], "candidates": "evidence", "evidence_table": False}
VARIANTS["evidence_free"] = {**VARIANTS["evidence"], "evidence_table": True, "exclude_free_space": True}
VARIANTS["evidence_fast"] = {**VARIANTS["evidence_free"], "uncertainty_policies": []}
#: settings of episodes.<policy> (not igr.completion) in a variant
POLICY_KEYS = {"fallback": ("actvh",), "exclude_free_space": ("actvh", "random"), "candidates": ("actvh",),
               "evidence_table": ("actvh",)}
#: settings of episodes: itself in a variant
EPISODE_KEYS = ("uncertainty_policies",)


def cpu_flags() -> str:
    """'amx_bf16', 'avx512_bf16' or 'no bf16 units' from /proc/cpuinfo."""
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return "unknown CPU"
    flags = [f for f in ("amx_bf16", "avx512_bf16") if f in text]
    return "+".join(flags) if flags else "no bf16 units"


def _config(path: Path) -> dict:
    import yaml
    from snakemake.utils import validate

    cfg = yaml.safe_load(path.read_text()) or {}
    validate(cfg, str(REPO / "workflow/schemas/config.schema.yaml"), set_default=True)
    return cfg


def variance_error(ep_dir: Path, k: int, truth_world) -> dict:
    """How the variance of step ``k`` lines up with the reconstruction's error on the same grid.

    error voxel: occupied in the reconstruction and outside the true object, or the other way round
    (voxel centres tested against the true mesh in the world). Returns the Pearson correlation of
    variance and error over the voxels within the reconstruction's or the truth's reach (their
    union dilated by 2 voxels), and the fraction of maximum-variance voxels that are error voxels.
    """
    from scipy import ndimage

    from actvh.data import episode_files as files
    from actvh.shape import uncertainty

    u = np.load(ep_dir / files.uncertainty(k))
    var, occ = u["variance"].astype(float), u["occupied"]
    if not np.isfinite(var).any():
        return {}
    res = var.shape[0]
    bounds = float(u["bounds"])
    idx = np.indices(var.shape).reshape(3, -1).T
    centres_m = uncertainty.voxel_centres(idx, res, bounds) / float(u["scale"]) + u["centre_m"]
    inside = truth_world.contains(centres_m).reshape(var.shape)
    err = occ ^ inside
    region = ndimage.binary_dilation(occ | inside, iterations=2)
    v, e = var[region], err[region].astype(float)
    corr = float(np.corrcoef(v, e)[0, 1]) if v.std() > 0 and e.std() > 0 else float("nan")
    vmax = var.max()
    top = var >= vmax * (1 - 1e-6)
    return {"var_err_corr": corr, "top_var_error_fraction": float(err[top & (vmax > 0)].mean()) if vmax > 0
            else float("nan"), "error_voxels": int(err.sum()), "max_variance": float(vmax)}


def run_one(task: dict) -> str:
    """Run one episode of a variant and score it; returns a one-line report."""
    import torch

    torch.set_num_threads(1)
    import logging

    import trimesh

    from actvh.data import episode_files as files
    from actvh import igr, sim
    from actvh.core import metrics
    from actvh.episode.run import run_episode
    from actvh.core.sample import sample_points
    from actvh.shape.touch_cloud import read_cloud

    logging.basicConfig(level=logging.WARNING)
    out = Path(task["out"])
    if (out / "scores.csv").is_file():
        return f"{out}: done before"
    cfg = task["cfg"]
    igr_cfg = dict(cfg["igr"])
    over = dict(task["overrides"])
    policy_over = {key: over.pop(key) for key in list(over) if key in POLICY_KEYS}
    episode_over = {key: over.pop(key) for key in list(over) if key in EPISODE_KEYS}
    igr_cfg["completion"] = {**igr_cfg["completion"], **over}
    model = igr.load_model(task["model"], igr_cfg)
    obj = task["run"].split("@")[0]
    mesh = trimesh.load(REPO / "results/dataset" / obj / "mesh.ply", force="mesh", process=False)
    scene = sim.build_scene(mesh, task["run"], cfg["sim"], cache_dir=REPO / "results/sim" / obj)
    episodes = dict(cfg["episodes"])  # the config's policies (fallback as it says), then the variant's
    episodes.update(episode_over)
    for key, value in policy_over.items():
        for pol in POLICY_KEYS[key]:
            episodes[pol] = {**episodes.get(pol, {}), key: value}
    t0 = time.perf_counter()
    info = run_episode(scene, model, task["policy"], out, run=task["run"], rep=task["rep"], touches=task["touches"],
                       completion_settings=igr.CompletionSettings.from_config(igr_cfg),
                       settings={k: v for k, v in episodes.items() if k not in ("actvh", "random", "gpis")},
                       policy_params=episodes.get(task["policy"], {}))
    seconds = time.perf_counter() - t0
    truth = trimesh.load(out / files.OBJECT_WORLD, force="mesh", process=False)
    mparams = dict(cfg["metrics"])
    gt_points = sample_points(truth, int(mparams["chamfer_samples"]), 1)
    rows = []
    free = info.get("free_space", {})
    for k in range(task["touches"] + 1):
        pts, _ = read_cloud(out / files.cloud(k))
        recs = {"hull": trimesh.convex.convex_hull(pts)}
        if (out / files.igr_mesh(k)).is_file():
            recs["igr"] = trimesh.load(out / files.igr_mesh(k), force="mesh", process=False)
        for method in ("igr", "hull"):
            row = {"variant": task["variant"], "run": task["run"], "policy": task["policy"], "rep": task["rep"],
                   "k": k, "method": method, "chamfer_mm": np.nan, "jaccard": np.nan,
                   "status": "failed"}
            if method in recs:
                row.update(metrics.evaluate(recs[method], truth, mparams, gt_points=gt_points), status="ok")
            if method == "igr" and task["policy"] == "actvh":
                row.update(variance_error(out, k, truth))
            rows.append(row)
    steps = info["steps"]
    first = steps[0]["seconds_completion"] + steps[0]["seconds_uncertainty"]
    later = [s["seconds_completion"] + s["seconds_uncertainty"] for s in steps[1:]]
    for r in rows:
        r.update(episode_s=seconds, step0_s=first, later_step_s=float(np.median(later)) if later else np.nan,
                 contacts=info["contacts"], free_paths=free.get("paths", np.nan),
                 free_length_m=free.get("length_m", np.nan),
                 attempts=sum(s.get("attempts", 0) for s in steps))
    pd.DataFrame(rows).to_csv(out / "scores.csv", index=False)
    igr5 = [r["chamfer_mm"] for r in rows if r["method"] == "igr"]
    return (f"{task['variant']}/{task['policy']}/{task['run']}/{task['rep']}: {seconds:.0f} s, IGR Chamfer "
            f"{igr5[0]:.1f} -> {igr5[-1]:.1f} mm, {info['contacts']} contacts")


def collect(out_root: Path) -> pd.DataFrame:
    files = sorted(out_root.glob("*/*/*/*/scores.csv"))
    if not files:
        raise SystemExit(f"no scores under {out_root}: run `bench_touches.py run` first")
    return pd.concat([pd.read_csv(f) for f in files], ignore_index=True)


def summary(df: pd.DataFrame, touches: int, baseline: str = "all") -> str:
    """Markdown tables: per variant, IGR and hull Chamfer / Jaccard at k = 0 and k = N for each policy,
    the paired Act-VH minus random difference at k = N, the variance-error statistics and the times."""
    from actvh.analysis.stats import paired_table

    lines = [f"CPU: {cpu_flags()}; episodes one torch thread each", ""]
    lines.append("| variant | method | policy | Chamfer k=0 (mm) | Chamfer k=N | drop | Jaccard k=0 | Jaccard k=N "
                 "| episodes |")
    lines.append("|---|---|---|---|---|---|---|---|---|")
    for (variant, method, policy), g in df.groupby(["variant", "method", "policy"]):
        g0, gn = g[g["k"] == 0], g[g["k"] == touches]
        lines.append(f"| {variant} | {method} | {policy} | {g0['chamfer_mm'].mean():.2f} | "
                     f"{gn['chamfer_mm'].mean():.2f} | "
                     f"{g0['chamfer_mm'].mean() - gn['chamfer_mm'].mean():.2f} | {g0['jaccard'].mean():.3f} | "
                     f"{gn['jaccard'].mean():.3f} | {g0['run'].count()} |")
    lines += ["", f"Paired Act-VH minus random after {touches} touches "
              "(mean, bootstrap 95 % CI, Wilcoxon p, wins):", "",
              "| variant | method | metric | mean diff | 95 % CI | p | wins / pairs |", "|---|---|---|---|---|---|---|"]
    for variant, g in df.groupby("variant"):
        name = variant
        if "random" not in set(g["policy"]) and "actvh" in set(g["policy"]):
            # a variant of the Act-VH policy only (its random episodes are the baseline's, e.g. evidence)
            base = df[(df["variant"] == baseline) & (df["policy"] == "random")]
            if base.empty:
                continue
            g, name = pd.concat([g, base]), f"{variant} (random: {baseline})"
        if not {"actvh", "random"} <= set(g["policy"]):
            continue
        t = paired_table(g, "actvh", "random", touches, ["igr", "hull"], k_col="k")
        for _, r in t.iterrows():
            lines.append(f"| {name} | {r['method']} | {r['metric']} | {r['mean_diff']:+.3f} | "
                         f"[{r['ci_low']:+.3f}, {r['ci_high']:+.3f}] | {r['p_wilcoxon']:.3g} | "
                         f"{r['wins']} / {r['n']} |")
    a = df[(df["policy"] == "actvh") & (df["method"] == "igr") & (df["k"] > 0)]
    if "var_err_corr" in a:
        lines += ["", "Shape-sample variance against the reconstruction's voxel error (Act-VH episodes, k >= 1):", "",
                  "| variant | corr(variance, error) | error fraction of max-variance voxels | max variance |",
                  "|---|---|---|---|"]
        for variant, g in a.groupby("variant"):
            lines.append(f"| {variant} | {g['var_err_corr'].mean():.3f} | {g['top_var_error_fraction'].mean():.3f} | "
                         f"{g['max_variance'].mean():.3f} |")
    lines += variant_pairs(df, touches, baseline)
    t = df[(df["method"] == "igr") & (df["k"] == 0)]
    lines += ["", "| variant | policy | episode s (median) | first step s | later step s (median) | contacts | "
              "attempts | free paths |", "|---|---|---|---|---|---|---|---|"]
    for (variant, policy), g in t.groupby(["variant", "policy"]):
        extra = (f" {g['contacts'].sum()} | {g['attempts'].sum() if 'attempts' in g else float('nan'):.0f} | "
                 f"{g['free_paths'].sum() if 'free_paths' in g else float('nan'):.0f} |")
        lines.append(f"| {variant} | {policy} | {g['episode_s'].median():.1f} | {g['step0_s'].median():.1f} | "
                     f"{g['later_step_s'].median():.1f} |" + extra)
    return "\n".join(lines)


def variant_pairs(df: pd.DataFrame, touches: int, baseline: str = "all") -> list[str]:
    """Markdown: each variant minus ``baseline`` on the same (policy, run, rep), after k = 1..N touches:
    mean difference, bootstrap 95 % CI, Wilcoxon p and wins (Chamfer lower / Jaccard higher)."""
    from actvh.analysis.stats import paired_table

    if baseline not in set(df["variant"]):
        return []
    lines = ["", f"Paired variant minus {baseline} (same policy, run and rep) after k touches (mean, bootstrap "
             "95 % CI, Wilcoxon p, wins):", "",
             "| variant | policy | method | metric | k | mean variant | mean base | mean diff | 95 % CI | p "
             "| wins / pairs |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for variant in sorted(set(df["variant"]) - {baseline}):
        for policy in sorted(set(df["policy"])):
            d = df[(df["policy"] == policy) & df["variant"].isin([variant, baseline])].copy()
            d["policy"] = d["variant"]
            if not {variant, baseline} <= set(d["policy"]):
                continue
            for k in range(1, touches + 1):
                t = paired_table(d, variant, baseline, k, ["igr", "hull"], k_col="k")
                for _, r in t.iterrows():
                    lines.append(f"| {variant} | {policy} | {r['method']} | {r['metric']} | {k} | {r['mean_a']:.3f} | "
                                 f"{r['mean_b']:.3f} | {r['mean_diff']:+.3f} | "
                                 f"[{r['ci_low']:+.3f}, {r['ci_high']:+.3f}] "
                                 f"| {r['p_wilcoxon']:.3g} | {r['wins']} / {r['n']} |")
    return lines


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("action", choices=["run", "summary"])
    ap.add_argument("--config", default=str(REPO / "config/config.yaml"))
    ap.add_argument("--model", default=str(REPO / "models/igr_default/model.pt"))
    ap.add_argument("--variants", default="paper,all")
    ap.add_argument("--runs", default=None, help="comma-separated test runs (default: the config's test_objects)")
    ap.add_argument("--policies", default="actvh,random")
    ap.add_argument("--reps", type=int, default=1)
    ap.add_argument("--touches", type=int, default=5)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", default=str(REPO / "results/bench_touches"))
    ap.add_argument("--markdown", default=None, help="also write the summary here")
    ap.add_argument("--baseline", default="all", help="the variant the others are paired against (default all)")
    args = ap.parse_args(argv)
    out_root = Path(args.out)
    if args.action == "run":
        cfg = _config(Path(args.config))
        runs = args.runs.split(",") if args.runs else list(cfg["test_objects"])
        tasks = []
        for variant in args.variants.split(","):
            if variant not in VARIANTS:
                raise SystemExit(f"unknown variant {variant!r}; known: {sorted(VARIANTS)}")
            for run in runs:
                for rep in range(args.reps):
                    for policy in args.policies.split(","):
                        tasks.append({"variant": variant, "overrides": VARIANTS[variant], "run": run, "rep": rep,
                                      "policy": policy, "touches": args.touches, "cfg": cfg, "model": args.model,
                                      "out": str(out_root / variant / policy / run / str(rep))})
        print(f"{len(tasks)} episodes, {args.jobs} at a time; CPU {cpu_flags()}", flush=True)
        t0 = time.perf_counter()
        with ProcessPoolExecutor(max_workers=args.jobs) as pool:
            for line in pool.map(run_one, tasks):
                print(line, flush=True)
        print(f"all done in {time.perf_counter() - t0:.0f} s", flush=True)
    text = summary(collect(out_root), args.touches, args.baseline)
    print(text)
    if args.markdown:
        Path(args.markdown).write_text(text + "\n")
    return 0


if __name__ == "__main__":
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    sys.path.insert(0, str(REPO))
    raise SystemExit(main())
