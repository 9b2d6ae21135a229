"""Where a workflow run spent its time, from its own records (the run-cost table of rule run_cost and
``benchmarks/bench_run.py``).

- Per rule: Snakemake's benchmark file of every job (``results/benchmarks/``, the ``benchmark:`` line of
  each rule): jobs, summed / median / max wall seconds, summed CPU seconds, peak RSS.
- By phase: each episode's completion, uncertainty, policy and touch simulation (``episode.json``, CPU
  seconds) and the rest of its job (start-up, scene, camera, files: the process's CPU minus those), each
  method's reconstruction in the evaluation jobs (``metrics.csv`` ``seconds``, wall: these jobs run one
  thread) and the rest of those jobs (Chamfer, Jaccard, start-up, files), and every other rule's jobs.
- Per policy: its episode jobs' wall and CPU seconds, the figure that sizes a study (cost per row).

Snakemake samples a job's CPU time; very short jobs are undercounted.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pandas as pd

#: the phases of a touch step as ``episode.json`` records them (``seconds_<phase>``, ``cpu_seconds_<phase>``)
STEP_PHASES = ("completion", "uncertainty", "policy", "touch")
#: the phase of an analysis policy's trial completions (``episode.json`` ``cpu_seconds_trials``, a part of
#: its policy time): completions of clouds with a trial touch, meshed and scored
TRIALS_PHASE = "completion: trials of the oracle"


def rule_of(path: Path, bench: Path, long_folder: str) -> str:
    """The rule that wrote benchmark file ``path`` (relative to ``bench``)."""
    parts = path.relative_to(bench).parts
    top = parts[0]
    if top == "dataset":
        if path.name == "manifest.tsv":
            return "dataset_manifest"
        return "prepare_object" if path.name.endswith(".prepare.tsv") else "sample_object"
    if top == "sim":
        if path.name.endswith(".collision.tsv"):
            return "sim_collision"
        return "sim_scene" if path.name.endswith(".scene.tsv") else "sim_checks"
    if top == "episodes":
        return "long_episode" if parts[1] == long_folder else "episode"
    if top == "reconstructions":
        return "reconstruct_long_episode" if parts[1] == long_folder else "reconstruct_episode"
    if top == "grasping":
        return "grasping_table" if path.name == "table.tsv" else "grasp_episode"
    if top == "figures":
        return "figures"
    return path.stem  # train_igr, metrics_table


def read_benchmarks(results: Path, long_folder: str = "actvh_long") -> pd.DataFrame:
    """One row per benchmark file: rule, file, s (wall), cpu_time, max_rss (MB)."""
    bench = results / "benchmarks"
    rows = []
    for path in sorted(bench.rglob("*.tsv")):
        table = pd.read_csv(path, sep="\t")
        if table.empty:
            continue
        last = table.iloc[-1]
        rows.append({"rule": rule_of(path, bench, long_folder), "file": str(path.relative_to(bench)),
                     "s": float(last["s"]), "cpu_s": float(last.get("cpu_time", float("nan"))),
                     "max_rss_mb": float(last.get("max_rss", float("nan")))})
    if not rows:
        raise FileNotFoundError(f"{bench}: no benchmark files (has a workflow run finished here?)")
    return pd.DataFrame(rows)


def rule_summary(table: pd.DataFrame) -> pd.DataFrame:
    """Per rule: jobs, sum/median/max wall s, sum CPU s, peak RSS MB; sorted by summed wall."""
    g = table.groupby("rule")
    out = pd.DataFrame({"jobs": g.size(), "sum_s": g.s.sum(), "median_s": g.s.median(), "max_s": g.s.max(),
                        "cpu_s": g.cpu_s.sum(), "peak_rss_mb": g.max_rss_mb.max()})
    return out.sort_values("sum_s", ascending=False)


def finished_episodes(results: Path):
    """``(policy, run, rep, record, benchmark)`` of every episode with a benchmark file: its
    ``episode.json`` as a dict and the last row of its benchmark file (wall ``s``, ``cpu_time``)."""
    bench = results / "benchmarks" / "episodes"
    for ep in sorted((results / "episodes").glob("*/*/*/episode.json")):
        policy, run, rep = ep.parts[-4:-1]
        b = bench / policy / run / f"{rep}.tsv"
        if b.exists():
            yield policy, run, rep, json.loads(ep.read_text()), pd.read_csv(b, sep="\t").iloc[-1]


def job_cpu_seconds(record: dict, benchmark) -> float:
    """An episode job's CPU seconds: the process's own (``episode.json``), else the benchmark's sample."""
    return float(record.get("cpu_seconds_process", benchmark["cpu_time"]))


def phase_account(results: Path, long_folder: str = "actvh_long") -> pd.DataFrame:
    """The run's CPU seconds by phase (module docstring): one row per (stage, phase) with
    ``cpu_s`` and ``share`` of the total, and the jobs counted."""
    bench = results / "benchmarks"
    jobs = read_benchmarks(results, long_folder)
    rows = []
    episode_rules = {"episode", "long_episode"}
    eval_rules = {"reconstruct_episode", "reconstruct_episode_few_methods", "reconstruct_long_episode"}
    for _, _, _, info, last in finished_episodes(results):
        job_cpu = job_cpu_seconds(info, last)
        steps = info["steps"]
        parts = {phase: sum(float(r.get(f"cpu_seconds_{phase}", 0.0)) for r in steps) for phase in STEP_PHASES}
        # an analysis policy's trial completions (the oracle's look-ahead) are completions, not choosing
        trials = sum(float(r.get("cpu_seconds_trials", 0.0)) for r in steps)
        for phase, v in parts.items():
            rows.append({"stage": "episodes", "phase": phase, "cpu_s": v - (trials if phase == "policy" else 0.0)})
        if trials:
            rows.append({"stage": "episodes", "phase": TRIALS_PHASE, "cpu_s": trials})
        rows.append({"stage": "episodes", "phase": "start-up, scene, camera, files",
                     "cpu_s": max(0.0, job_cpu - sum(parts.values()))})
    for m in sorted((results / "reconstructions").glob("*/*/*/*/metrics.csv")):
        method = m.parent.name
        t = pd.read_csv(m)
        rows.append({"stage": "evaluation", "phase": f"reconstruction: {method}", "cpu_s": float(t["seconds"].sum())})
    cpu_line = re.compile(r"process CPU ([0-9.]+) s")
    for b in sorted((bench / "reconstructions").glob("*/*/*.tsv")):
        policy, run = b.parts[-3:-1]
        log = results / "logs" / "reconstructions" / policy / run / f"{b.stem}.log"
        found = [m for m in map(cpu_line.search, log.read_text().splitlines() if log.exists() else []) if m]
        job = float(found[-1].group(1)) if found else float(pd.read_csv(b, sep="\t").iloc[-1]["cpu_time"])
        done = sum(float(pd.read_csv(m)["seconds"].sum())
                   for m in (results / "reconstructions" / policy / run / b.stem).glob("*/metrics.csv"))
        rows.append({"stage": "evaluation", "phase": "Chamfer, Jaccard, start-up, files",
                     "cpu_s": max(0.0, job - done)})
    other = jobs[~jobs.rule.isin(episode_rules | eval_rules)]
    for rule, g in other.groupby("rule"):
        rows += [{"stage": "other", "phase": rule, "cpu_s": float(v)} for v in g.cpu_s]
    out = pd.DataFrame(rows).groupby(["stage", "phase"], sort=False).cpu_s.agg(["sum", "size"])
    out.columns = ["cpu_s", "records"]
    out["share"] = out.cpu_s / out.cpu_s.sum()
    return out


#: the bins of ``k`` in :func:`cost_by_touches`'s per-step table (a step's cost against the touches before it)
K_BINS = ((0, 0), (1, 4), (5, 19), (20, 49), (50, 10 ** 9))


def cost_by_touches(results: Path, touches=(5, 20, 50), long_folder: str = "actvh_long"
                    ) -> tuple[pd.DataFrame, pd.DataFrame]:
    """How an episode's cost grows with its touches, from the long explorations (``results/episodes/
    <long_folder>/<run>/<rep>/episode.json``): ``(steps, episodes)``.

    ``steps``: per ``k`` bin (:data:`K_BINS`), the touch steps (k, not the completion after the last touch),
    the median CPU seconds of each phase (:data:`STEP_PHASES`) and of the step, and the median cloud size
    (``n_points``, episode.json ``points``). ``episodes``: per run and each ``n`` of ``touches`` not beyond
    the episode's, the CPU seconds of an episode of ``n`` touches: its steps ``k < n`` and the completion
    (and grids) after the ``n``-th touch -- the same steps as an ``n``-touch episode's, whose seeds do not
    depend on the count -- and the share of it spent in completions. Raises ``FileNotFoundError`` without
    long explorations."""
    rows, totals = [], []
    for ep in sorted((results / "episodes" / long_folder).glob("*/*/episode.json")):
        run, rep = ep.parts[-3:-1]
        steps = json.loads(ep.read_text())["steps"]
        for rec in steps:
            if "seconds_touch" in rec:
                rows.append({"k": int(rec["k"]), "n_points": float(rec.get("points", float("nan"))),
                             **{p: float(rec.get(f"cpu_seconds_{p}", 0.0)) for p in STEP_PHASES}})
        by_k = {int(r["k"]): r for r in steps}
        for n in touches:
            if n not in by_k or any(k not in by_k for k in range(n)):
                continue
            done = [by_k[k] for k in range(n)]
            cpu = {p: sum(float(r.get(f"cpu_seconds_{p}", 0.0)) for r in done) for p in STEP_PHASES}
            for p in ("completion", "uncertainty"):
                cpu[p] += float(by_k[n].get(f"cpu_seconds_{p}", 0.0))
            total = sum(cpu.values())
            totals.append({"run": run, "rep": int(rep), "touches": n, "cpu_s": total,
                           "per_touch_cpu_s": total / n, "completion_share": cpu["completion"] / total})
    if not rows:
        raise FileNotFoundError(f"no long-exploration episodes under {results / 'episodes' / long_folder}")
    steps = pd.DataFrame(rows)
    steps["step"] = steps[list(STEP_PHASES)].sum(axis=1)
    out = []
    for lo, hi in K_BINS:
        g = steps[(steps.k >= lo) & (steps.k <= hi)]
        if len(g):
            out.append({"k": f"{lo}" if lo == hi else f"{lo}-{min(hi, int(g.k.max()))}", "steps": len(g),
                        **{f"{p}_cpu_s": g[p].median() for p in (*STEP_PHASES, "step")},
                        "n_points": g.n_points.median()})
    return pd.DataFrame(out).set_index("k"), pd.DataFrame(totals).set_index(["run", "rep", "touches"])


def policy_costs(results: Path, long_folder: str = "actvh_long") -> pd.DataFrame:
    """Per episode folder (policy, the long exploration's folder too): episodes, median and summed wall
    seconds of their jobs (benchmark files), median and summed process CPU seconds (``episode.json``
    ``cpu_seconds_process``, else the benchmark's sample)."""
    rows = [{"policy": policy, "wall_s": float(last["s"]), "cpu_s": job_cpu_seconds(info, last)}
            for policy, _, _, info, last in finished_episodes(results)]
    if not rows:
        return pd.DataFrame(columns=["episodes", "median_wall_s", "sum_wall_s", "median_cpu_s", "sum_cpu_s"])
    g = pd.DataFrame(rows).groupby("policy")
    return pd.DataFrame({"episodes": g.size(), "median_wall_s": g.wall_s.median(), "sum_wall_s": g.wall_s.sum(),
                         "median_cpu_s": g.cpu_s.median(), "sum_cpu_s": g.cpu_s.sum()})


def _markdown(table: pd.DataFrame, digits: int = 1) -> str:
    """A DataFrame (its index as the first columns) as a Markdown table, numbers rounded to ``digits``."""
    t = table.reset_index()
    head = "| " + " | ".join(map(str, t.columns)) + " |\n|" + "---|" * len(t.columns) + "\n"
    fmt = lambda v: f"{v:.{digits}f}" if isinstance(v, float) else str(v)  # noqa: E731
    return head + "".join("| " + " | ".join(fmt(v) for v in row) + " |\n" for row in t.itertuples(index=False))


def cost_tables(results: Path, long_folder: str = "actvh_long") -> dict[str, pd.DataFrame]:
    """The run's cost as three tables: ``phases`` (:func:`phase_account`), ``policies``
    (:func:`policy_costs`) and ``rules`` (:func:`rule_summary` of :func:`read_benchmarks`)."""
    return {"phases": phase_account(results, long_folder), "policies": policy_costs(results, long_folder),
            "rules": rule_summary(read_benchmarks(results, long_folder))}


def completions_headline(phases: pd.DataFrame) -> str:
    """``Completions: X CPU s of Y (Z%)``, and with the oracle's trial completions where there are any, of
    a :func:`phase_account` table: the run's headline."""
    total = float(phases.cpu_s.sum())
    completion = float(phases.cpu_s.get(("episodes", "completion"), 0.0))
    trials = float(phases.cpu_s.get(("episodes", TRIALS_PHASE), 0.0))
    with_trials = (f"; with the oracle's trial completions {completion + trials:.0f} CPU s "
                   f"({(completion + trials) / total:.1%})" if trials else "")
    return f"Completions: {completion:.0f} CPU s of {total:.0f} ({completion / total:.1%}) in all phases" + with_trials


def cost_markdown(tables: dict[str, pd.DataFrame], cpu_flags: str = "") -> str:
    """:func:`cost_tables` as a Markdown page: the completions' share first, then the three tables."""
    phases, rules = tables["phases"], tables["rules"]
    lines = ["# Where this run's time went", "",
             completions_headline(phases) + (f"; CPU flags: {cpu_flags}" if cpu_flags else "") + ".", "",
             f"{int(rules.jobs.sum())} jobs, summed wall {rules.sum_s.sum():.0f} s "
             f"({rules.sum_s.sum() / 3600:.2f} h of one core).", "",
             "## By phase (CPU seconds)", "", _markdown(phases.assign(share=phases.share * 100)
                                                        .rename(columns={"share": "share_%"})),
             "Episodes: the phases' CPU seconds and the whole process's (episode.json; the rest is the "
             "difference); evaluation: each method's reconstruction seconds (metrics.csv, one thread) and the "
             "process's CPU (its log) minus them; other: each rule's jobs' CPU by their benchmark files.", "",
             "## Per policy (episode jobs)", "", _markdown(tables["policies"]),
             "## Per rule (benchmark files)", "", _markdown(rules)]
    return "\n".join(lines)
