"""Free space from the finger's path (issue 18): paired episodes with it off and on.

Each test run, policy and repetition is run twice with the same seed (the episode seed depends on
``episodes.seed``, the run, the policy and the repetition only, so both see the same camera cloud and
the same first completion): *off* is the configuration as given (free space off by default), *on*
adds ``igr.completion.free_space`` and ``episodes.<policy>.exclude_free_space``. Every cloud of both
episodes is then reconstructed and scored with the pipeline's own evaluation
(:func:`actvh.methods.evaluate_episode_methods`, the config's ``method_params`` and ``metrics``),
by default for IGR, the convex hull and GPIS; the summary pairs *on* against *off* after every
k = 1..N touches (:func:`actvh.analysis.stats.paired_comparison`: mean difference, bootstrap 95 % CI,
Wilcoxon p, wins).

    python benchmarks/bench_free_space.py run --runs 003_cracker_box,035_power_drill --touches 5
    python benchmarks/bench_free_space.py run --long          # the long exploration (config long_exploration)
    python benchmarks/bench_free_space.py summary [--long]    # the tables of what has been run

Variants (``--variants``, comma-separated): ``off``; ``on`` (completion and policy); ``completion``
(only ``igr.completion.free_space``); ``policy`` (only ``exclude_free_space``). ``--long`` runs the
config's ``long_exploration`` (its runs, touches, repetitions and policy; ``--touches``/``--runs``/
``--reps`` override them) and scores IGR only unless ``--methods`` says otherwise; the paper's
Jaccard fell after 25 of 50 touches (Fig. 8), so its summary also gives k = 10, 25 and N.

Episodes go to ``--out`` (default ``results/bench_free_space[_long]/<variant>/<policy>/<run>/<rep>``,
reconstructions in ``.../recon/<method>/``) and are skipped when their ``scores.csv`` exists, so an
interrupted run resumes. The object meshes and collision caches are read from ``results/dataset``
and ``results/sim`` (``--results`` to read another checkout's). ``--jobs`` episodes run side by
side with one torch thread each.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import pandas as pd

REPO = Path(__file__).resolve().parents[1]

#: each variant: (igr.completion.free_space, episodes.<policy>.exclude_free_space)
VARIANTS = {"off": (False, False), "on": (True, True), "completion": (True, False), "policy": (False, True)}


def run_one(task: dict) -> str:
    """Run one episode of a variant, reconstruct and score every cloud; returns a one-line report."""
    import torch

    torch.set_num_threads(1)
    import logging

    import trimesh

    from actvh import igr, sim
    from actvh.data.dataset import split_run
    from actvh.episode.run import run_episode
    from actvh.methods import evaluate_episode_methods, get_method

    logging.basicConfig(level=logging.WARNING)
    out = Path(task["out"])
    if (out / "scores.csv").is_file():
        return f"{out}: done before"
    cfg, policy = task["cfg"], task["policy"]
    completion_free, policy_free = VARIANTS[task["variant"]]
    igr_cfg = dict(cfg["igr"])
    igr_cfg["completion"] = {**igr_cfg["completion"], "free_space": completion_free}
    episodes = dict(cfg["episodes"])
    if policy in ("actvh", "random"):
        episodes[policy] = {**episodes.get(policy, {}), "exclude_free_space": policy_free}
    model = igr.load_model(task["model"], igr_cfg)
    obj, rotation = split_run(task["run"])
    results = Path(task["results"])
    mesh = trimesh.load(results / "dataset" / obj / "mesh.ply", force="mesh", process=False)
    scene = sim.build_scene(mesh, task["run"], cfg["sim"], cache_dir=results / "sim" / obj)
    t0 = time.perf_counter()
    info = run_episode(scene, model, policy, out, run=task["run"], rep=task["rep"], touches=task["touches"],
                       completion_settings=igr.CompletionSettings.from_config(igr_cfg),
                       settings={k: v for k, v in episodes.items() if k not in ("actvh", "random", "gpis")},
                       policy_params=episodes.get(policy, {}))
    seconds = time.perf_counter() - t0
    methods = [get_method(m, cfg["method_params"].get(m, {}), cfg.get("method_packages", [])) for m in task["methods"]]
    table = evaluate_episode_methods(out, methods, out / "recon", cfg["metrics"],
                                     ids={"policy": policy, "run": task["run"], "object": obj, "rotation": rotation,
                                          "rep": task["rep"]}, seed=int(cfg["metrics"].get("seed", 0)))
    free = info.get("free_space", {})
    table = table.assign(variant=task["variant"], episode_s=seconds, contacts=info["contacts"],
                         attempts=sum(s.get("attempts", 0) for s in info["steps"]),
                         free_paths=free.get("paths", 0), free_length_m=free.get("length_m", 0.0))
    table.to_csv(out / "scores.csv", index=False)
    igr_rows = table[table["method"] == table["method"].iloc[0]]
    return (f"{task['variant']}/{policy}/{task['run']}/{task['rep']}: {seconds:.0f} s, {info['contacts']} contacts, "
            f"{free.get('paths', 0)} free paths; {igr_rows['method'].iloc[0]} Chamfer "
            f"{igr_rows['chamfer_mm'].iloc[0]:.1f} -> {igr_rows['chamfer_mm'].iloc[-1]:.1f} mm")


def collect(out_root: Path) -> pd.DataFrame:
    files = sorted(out_root.glob("*/*/*/*/scores.csv"))
    if not files:
        raise SystemExit(f"no scores under {out_root}: run `bench_free_space.py run` first")
    df = pd.concat([pd.read_csv(f, dtype={"rep": str, "reason": str}) for f in files], ignore_index=True)
    return df.rename(columns={"touches": "k"})


def _fmt(r) -> str:
    return (f"{r['mean_a']:.3f} | {r['mean_b']:.3f} | {r['mean_diff']:+.3f} | "
            f"[{r['ci_low']:+.3f}, {r['ci_high']:+.3f}] "
            f"| {r['p_wilcoxon']:.3g} | {r['wins']} / {r['n']} |")


def summary(df: pd.DataFrame, ks: list[int], baseline: str = "off") -> str:
    """Markdown: mean Chamfer / Jaccard per variant, method and k; each variant minus ``baseline`` on
    the same (policy, run, rep) after each k (paired); the touches and times per variant."""
    from actvh.analysis.stats import paired_table

    methods = list(dict.fromkeys(df["method"]))
    variants = [v for v in VARIANTS if v in set(df["variant"])]
    lines = ["Mean over the episodes (status ok only):", "",
             "| variant | policy | method | " + " | ".join(f"Chamfer k={k}" for k in [0] + ks) + " | "
             + " | ".join(f"Jaccard k={k}" for k in [0] + ks) + " | episodes |",
             "|---" * (4 + 2 * (len(ks) + 1)) + "|"]
    ok = df.copy()
    ok.loc[ok["status"] != "ok", ["chamfer_mm", "jaccard"]] = np.nan
    for policy in sorted(set(df["policy"])):
        for method in methods:
            for variant in variants:
                g = ok[(ok["variant"] == variant) & (ok["policy"] == policy) & (ok["method"] == method)]
                if g.empty:
                    continue
                ch = [g[g["k"] == k]["chamfer_mm"].mean() for k in [0] + ks]
                ja = [g[g["k"] == k]["jaccard"].mean() for k in [0] + ks]
                lines.append(f"| {variant} | {policy} | {method} | " + " | ".join(f"{c:.2f}" for c in ch) + " | "
                             + " | ".join(f"{j:.3f}" for j in ja) + f" | {g[g['k'] == 0]['run'].count()} |")
    for variant in [v for v in variants if v != baseline]:
        lines += ["", f"Paired {variant} minus {baseline} (same policy, run, rep) after k touches: mean {variant}, "
                  f"mean {baseline}, mean difference, bootstrap 95 % CI, Wilcoxon p, wins of {variant} "
                  "(Chamfer lower, Jaccard higher) / pairs:", "",
                  "| policy | method | metric | k | mean a | mean b | diff | 95 % CI | p | wins / pairs |",
                  "|---|---|---|---|---|---|---|---|---|---|"]
        for policy in sorted(set(df["policy"])):
            d = df[(df["policy"] == policy) & df["variant"].isin([variant, baseline])].copy()
            d["policy"] = d["variant"]
            if not {variant, baseline} <= set(d["policy"]):
                continue
            for method in methods:
                for k in ks:
                    t = paired_table(d, variant, baseline, k, [method], keys=("run", "rep"), k_col="k")
                    for _, r in t.iterrows():
                        lines.append(f"| {policy} | {method} | {r['metric']} | {k} | " + _fmt(r))
    t = df[(df["k"] == 0) & (df["method"] == methods[0])]
    lines += ["", "| variant | policy | episodes | contacts | attempts | free paths | free length m (mean) | "
              "episode s (median) |", "|---|---|---|---|---|---|---|---|"]
    for (variant, policy), g in t.groupby(["variant", "policy"], sort=False):
        lines.append(f"| {variant} | {policy} | {len(g)} | {g['contacts'].sum()} | {g['attempts'].sum()} | "
                     f"{g['free_paths'].sum()} | {g['free_length_m'].mean():.3f} | {g['episode_s'].median():.0f} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    from actvh.pipeline.config_check import load_config

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("action", choices=["run", "summary"])
    ap.add_argument("--config", default=str(REPO / "config/config.yaml"))
    ap.add_argument("--model", default=str(REPO / "models/igr_default/model.pt"))
    ap.add_argument("--variants", default="off,on", help=f"comma-separated, of {', '.join(VARIANTS)}")
    ap.add_argument("--runs", default=None, help="comma-separated test runs (default: the config's test_objects)")
    ap.add_argument("--policies", default="actvh", help="comma-separated policies (default actvh)")
    ap.add_argument("--reps", type=int, default=None, help="repetitions (default 1; --long: the config's)")
    ap.add_argument("--touches", type=int, default=None, help="touches per episode (default 5; --long: the config's)")
    ap.add_argument("--methods", default=None, help="comma-separated methods (default igr,hull,gpis; --long: igr)")
    ap.add_argument("--long", action="store_true", help="the long exploration (config long_exploration)")
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--results", default=str(REPO / "results"), help="where results/dataset and results/sim are")
    ap.add_argument("--out", default=None)
    ap.add_argument("--markdown", default=None, help="also write the summary here")
    ap.add_argument("--baseline", default="off", help="the variant the others are paired against (default off; "
                    "policy on top of the default config, whose Act-VH already excludes free space)")
    args = ap.parse_args(argv)
    cfg = load_config(args.config)
    long = cfg["long_exploration"]
    out_root = Path(args.out or REPO / ("results/bench_free_space_long" if args.long else "results/bench_free_space"))
    touches = args.touches if args.touches is not None else (int(long["touches"]) if args.long else 5)
    if args.action == "run":
        runs = args.runs.split(",") if args.runs else list(long["runs"] if args.long else cfg["test_objects"])
        reps = args.reps if args.reps is not None else (int(long["repetitions"]) if args.long else 1)
        policies = [long["policy"]] if args.long and args.policies == "actvh" else args.policies.split(",")
        methods = (args.methods or ("igr" if args.long else "igr,hull,gpis")).split(",")
        unknown = [v for v in args.variants.split(",") if v not in VARIANTS]
        if unknown:
            raise SystemExit(f"unknown variant(s) {unknown}; known: {list(VARIANTS)}")
        tasks = [{"variant": v, "run": run, "rep": rep, "policy": p, "touches": touches, "cfg": cfg,
                  "model": args.model, "methods": methods, "results": args.results,
                  "out": str(out_root / v / p / run / str(rep))}
                 for run in runs for rep in range(reps) for p in policies for v in args.variants.split(",")]
        print(f"{len(tasks)} episodes ({touches} touches), {args.jobs} at a time", flush=True)
        t0 = time.perf_counter()
        with ProcessPoolExecutor(max_workers=args.jobs) as pool:
            for line in pool.map(run_one, tasks):
                print(line, flush=True)
        print(f"all done in {time.perf_counter() - t0:.0f} s", flush=True)
    df = collect(out_root)
    ks = sorted({k for k in (1, 2, 3, 4, 5, 10, 25, touches) if 1 <= k <= touches} if args.long or touches > 5
                else range(1, touches + 1))
    text = summary(df, ks, args.baseline)
    print(text)
    if args.markdown:
        Path(args.markdown).write_text(text + "\n")
    return 0


if __name__ == "__main__":
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    sys.path.insert(0, str(REPO))
    raise SystemExit(main())
