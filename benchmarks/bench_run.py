"""Where a workflow run spent its time, from Snakemake's benchmark files (run by hand, not a test).

    python benchmarks/bench_run.py summary [--results results] [--wall-s 8400] [--cores 2]
        one row per rule: jobs, summed / median / max wall seconds, summed CPU seconds, peak RSS;
        the jobs' summed wall against the run's wall time on ``--cores`` cores.

    python benchmarks/bench_run.py overhead [--results results]
        for the episode and evaluation jobs, the job's wall time (benchmark file) minus the time
        its work took by its own log (episode.json "seconds"; the per-method lines of the evaluation
        log): start-up, model and scene loading and Snakemake's wrapper, per job and in all.

    python benchmarks/bench_run.py startup [--results results] [--repeats 3]
        the start-up of each kind of job (a fresh Python importing what the job imports before its
        work begins), its median over ``--repeats`` tries, times the number of such jobs, and its
        share of the jobs' summed wall time.

    python benchmarks/bench_run.py steps [--results results] [--limit-s 5]
        the touch steps of the finished episodes (episode.json, not the long explorations): per
        policy, the first step (k = 0) and the steps after a touch, wall and CPU seconds of a step
        (completion + uncertainty + choice + simulated touch) and of each phase, the median and max,
        and how many steps took longer than ``--limit-s`` (the issue "Fast on every CPU": 5 s).

    python benchmarks/bench_run.py phases [--results results]
        the whole run's CPU time by phase, from its own records: each episode's completion,
        uncertainty, policy and touch simulation (episode.json, CPU seconds) and the rest of its job
        (start-up, scene, camera, files: the job's CPU by its benchmark file minus those), each method's
        reconstruction in the evaluation jobs (metrics.csv ``seconds``, wall: these jobs run one
        thread) and the rest of those jobs (Chamfer, Jaccard, start-up, files), and every other rule's
        jobs; the completions' share of it all first.

    python benchmarks/bench_run.py growth [--results results]
        how an episode's cost grows with its touches, from the long explorations: the touch steps' median
        CPU seconds per phase by the touches before them (k = 0, 1-4, 5-19, 20-49), with the cloud's size,
        and the CPU seconds of an episode of 5, 20 and 50 touches (its first steps).

Benchmark files live under ``results/benchmarks/`` (see the ``benchmark:`` line of each rule).
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from actvh.analysis.run_account import (  # noqa: E402
    STEP_PHASES, completions_headline, cost_by_touches, finished_episodes, phase_account, read_benchmarks,
    rule_summary)

#: What each kind of job imports before it does any work (its adapter's and the library's imports).
STARTUP_IMPORTS = {
    "prepare_object": "import trimesh, actvh.data.dataset",
    "sample_object": "import trimesh, actvh.data.dataset",
    "dataset_manifest": "import pandas, actvh.data.dataset",
    "train_igr": "import torch, actvh.igr, actvh.igr.train",
    "sim_collision": "import mujoco, trimesh, coacd, actvh.sim",
    "sim_scene": "import mujoco, trimesh, actvh.sim",
    "episode": "import torch, open3d, mujoco, mink, actvh.episode.run, actvh.igr, actvh.sim, actvh.policies",
    "long_episode": "import torch, open3d, mujoco, mink, actvh.episode.run, actvh.igr, actvh.sim, actvh.policies",
    "reconstruct_episode": "import open3d, actvh.methods, actvh.shape.gpis",
    "reconstruct_long_episode": "import open3d, actvh.methods",
    "grasp_episode": "import mujoco, mink, trimesh, actvh.grasping",
    "figures": "import matplotlib.pyplot, pandas, trimesh, actvh.analysis.figures",
}


def job_overheads(results: Path, long_folder: str = "actvh_long") -> pd.DataFrame:
    """Per episode and evaluation job: rule, wall s (benchmark), work s (own log), overhead s."""
    import re

    bench = results / "benchmarks"
    rows = [{"rule": "long_episode" if policy == long_folder else "episode", "wall_s": float(last["s"]),
             "work_s": float(info["seconds"])} for policy, _, _, info, last in finished_episodes(results)]
    line = re.compile(r": (\w+): \d+ clouds, \d+ ok, ([0-9.]+) s$")
    for log in sorted((results / "logs" / "reconstructions").glob("*/*/*.log")):
        policy, run = log.parts[-3:-1]
        b = bench / "reconstructions" / policy / run / f"{log.stem}.tsv"
        if not b.exists():
            continue
        work = sum(float(m.group(2)) for m in map(line.search, log.read_text().splitlines()) if m)
        wall = float(pd.read_csv(b, sep="\t").iloc[-1]["s"])
        rule = "reconstruct_long_episode" if policy == long_folder else "reconstruct_episode"
        rows.append({"rule": rule, "wall_s": wall, "work_s": work})
    out = pd.DataFrame(rows)
    out["overhead_s"] = out.wall_s - out.work_s
    return out


def step_times(results: Path, long_folder: str = "actvh_long") -> pd.DataFrame:
    """One row per touch step of every finished episode (``results/episodes/<policy>/<run>/<rep>/episode.json``,
    the long explorations left out): policy, run, rep, k, ``first`` (k == 0), wall and CPU seconds of each
    phase (:data:`STEP_PHASES`) and of the step. The last record of an episode (its completion after the
    last touch, no choice and no touch) is not a touch step and is left out."""
    import json

    rows = []
    for ep in sorted((results / "episodes").glob("*/*/*/episode.json")):
        policy, run, rep = ep.parts[-4:-1]
        if policy == long_folder:
            continue
        info = json.loads(ep.read_text())
        for rec in info["steps"]:
            if "seconds_touch" not in rec:  # the completion after the last touch
                continue
            row = {"policy": policy, "run": run, "rep": int(rep), "k": int(rec["k"]), "first": int(rec["k"]) == 0}
            for phase in STEP_PHASES:
                row[f"{phase}_s"] = float(rec.get(f"seconds_{phase}", 0.0))
                row[f"{phase}_cpu_s"] = float(rec.get(f"cpu_seconds_{phase}", 0.0))
            row["step_s"] = sum(row[f"{p}_s"] for p in STEP_PHASES)
            row["step_cpu_s"] = sum(row[f"{p}_cpu_s"] for p in STEP_PHASES)
            rows.append(row)
    if not rows:
        raise SystemExit(f"no finished episodes under {results / 'episodes'}")
    return pd.DataFrame(rows)


def steps_summary(steps: pd.DataFrame, limit_s: float = 5.0) -> pd.DataFrame:
    """Per policy and step kind (first, after a touch): steps, median and max of the step's wall and CPU
    seconds, how many took longer than ``limit_s`` (wall), and each phase's median wall seconds."""
    out = []
    for (policy, first), g in steps.groupby(["policy", "first"], sort=True):
        row = {"policy": policy, "step": "first" if first else "after a touch", "steps": len(g),
               "median_s": g.step_s.median(), "max_s": g.step_s.max(),
               "median_cpu_s": g.step_cpu_s.median(), "max_cpu_s": g.step_cpu_s.max(),
               f"over_{limit_s:g}s": int((g.step_s > limit_s).sum())}
        row.update({f"{p}_s": g[f"{p}_s"].median() for p in STEP_PHASES})
        out.append(row)
    return pd.DataFrame(out).set_index(["policy", "step"])


def startup_seconds(code: str, repeats: int = 3) -> float:
    """Median wall seconds of a fresh ``python -c code``."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-c", code], check=True)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="what", required=True)
    for name in ("summary", "startup", "overhead", "steps", "phases", "growth"):
        s = sub.add_parser(name)
        s.add_argument("--results", default="results")
        s.add_argument("--long-folder", default="actvh_long")
    sub.choices["summary"].add_argument("--wall-s", type=float, help="the run's wall time, seconds")
    sub.choices["summary"].add_argument("--cores", type=int, default=2)
    sub.choices["startup"].add_argument("--repeats", type=int, default=3)
    sub.choices["steps"].add_argument("--limit-s", type=float, default=5.0)
    args = ap.parse_args(argv)
    pd.set_option("display.width", 160)
    if args.what == "steps":
        steps = step_times(Path(args.results), args.long_folder)
        print(steps_summary(steps, args.limit_s).round(2).to_string())
        print(f"\n{len(steps)} touch steps of {steps.groupby(['policy', 'run', 'rep']).ngroups} episodes; "
              "seconds are wall (CPU where named); phases: medians of the wall seconds")
        return
    if args.what == "growth":
        by_k, by_n = cost_by_touches(Path(args.results), long_folder=args.long_folder)
        print("touch steps of the long explorations by the touches before them (median CPU seconds; "
              "n_points: the cloud)")
        print(by_k.round(2).to_string())
        print("\nan episode of n touches (its first n steps and the completion after them), CPU seconds")
        print(by_n.round(3).to_string())
        return
    if args.what == "phases":
        out = phase_account(Path(args.results), args.long_folder)
        print(completions_headline(out) + "; the rest by phase:")
        print(out.round({"cpu_s": 0, "share": 3}).to_string())
        print("\nepisodes: CPU seconds of the phases and of the whole process (episode.json; the rest is the "
              "difference); evaluation: the methods' reconstruction seconds (metrics.csv, wall, one thread) and "
              "the process's CPU (its log) minus them; other: each rule's jobs' CPU by their benchmark files, "
              "which Snakemake samples (short jobs undercounted); records: jobs or files counted")
        return
    if args.what == "overhead":
        jobs = job_overheads(Path(args.results), args.long_folder)
        g = jobs.groupby("rule")
        out = pd.DataFrame({"jobs": g.size(), "median_wall_s": g.wall_s.median(),
                            "median_overhead_s": g.overhead_s.median(), "sum_overhead_s": g.overhead_s.sum(),
                            "share": g.overhead_s.sum() / g.wall_s.sum()})
        print(out.round(3).to_string())
        print(f"\nall: {jobs.overhead_s.sum():.0f} s of {jobs.wall_s.sum():.0f} s "
              f"({jobs.overhead_s.sum() / jobs.wall_s.sum():.1%})")
        return
    table = read_benchmarks(Path(args.results), args.long_folder)
    per_rule = rule_summary(table)
    if args.what == "summary":
        print(per_rule.round(1).to_string())
        total = table.s.sum()
        print(f"\n{len(table)} jobs, summed wall {total:.0f} s ({total / 3600:.2f} h of one core)")
        if args.wall_s:
            print(f"run wall {args.wall_s:.0f} s ({args.wall_s / 3600:.2f} h); summed job wall / "
                  f"({args.cores} cores x run wall) = {total / (args.cores * args.wall_s):.2f}")
        return
    rows = []
    for rule, n in per_rule.jobs.items():
        code = STARTUP_IMPORTS.get(rule)
        if code is None:
            continue
        s = startup_seconds(code, args.repeats)
        rows.append({"rule": rule, "jobs": int(n), "startup_s": s, "startup_total_s": s * n,
                     "job_sum_s": per_rule.sum_s[rule], "share": s * n / per_rule.sum_s[rule]})
    out = pd.DataFrame(rows).set_index("rule").sort_values("startup_total_s", ascending=False)
    print(out.round(3).to_string())
    print(f"\nstart-up {out.startup_total_s.sum():.0f} s of {per_rule.sum_s.sum():.0f} s summed job wall "
          f"({out.startup_total_s.sum() / per_rule.sum_s.sum():.1%})")


if __name__ == "__main__":
    main()
