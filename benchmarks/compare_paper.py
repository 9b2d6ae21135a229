"""The study's headline numbers next to what the paper reports (run by hand after the workflow).

    python benchmarks/compare_paper.py [--results results] [--touches 5] [--long-folder actvh_long]

Reads ``results/metrics.csv`` (and ``results/grasping.csv`` when present) and prints, for the IGR
reconstructions and the baselines after ``--touches`` touches, the quantities the paper states in
its text (``../shared/paper/protocol.md``, "Headline results"): Act-VH against random touches,
the second-best method, BPA / Poisson Jaccard with touches, where the long exploration levels
off, and grasp success after 0 and the most touches. Means are over runs and repetitions of the
rows with status ok; ``n`` counts them.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import pandas as pd

PAPER = {
    "actvh_vs_random": ("Act-VH: about 10-20 % higher Jaccard than random touches and over 5 mm lower Chamfer "
                        "(5 touches)"),
    "second": "Hull is the second-best method at about 15 mm Chamfer",
    "bpa_poisson": "Jaccard of BPA and Poisson falls with Act-VH touches",
    "long": "50 touches: Chamfer levels off after about 20 touches",
    "grasp": "real robot, 5 touches: 80 % grasp success with Act-VH (IGR), 46.7 % with the hull",
}


def mean_table(metrics: pd.DataFrame, touches: int) -> pd.DataFrame:
    """Mean Chamfer / Jaccard and counts per (policy, method) at ``touches``, ok rows only."""
    ok = metrics[(metrics.status == "ok") & (metrics.touches == touches)]
    g = ok.groupby(["policy", "method"])
    return pd.DataFrame({"chamfer_mm": g.chamfer_mm.mean(), "jaccard": g.jaccard.mean(), "n": g.size()})


def long_levelling(metrics: pd.DataFrame, folder: str, method: str = "igr", tol_mm: float = 0.5) -> tuple:
    """(mean Chamfer per k, first k after which the mean Chamfer never again drops by more than
    ``tol_mm`` below its value at k) of the long exploration, or (None, None) without one."""
    long = metrics[(metrics.policy == folder) & (metrics.method == method) & (metrics.status == "ok")]
    if long.empty:
        return None, None
    curve = long.groupby("touches").chamfer_mm.mean().sort_index()
    level = None
    for k, value in curve.items():
        if (curve.loc[k:] >= value - tol_mm).all():
            level = int(k)
            break
    return curve, level


def paired(metrics: pd.DataFrame, k: int) -> None:
    """Act-VH minus random per (run, repetition) after ``k`` touches for IGR and the hull: mean with a
    95 % bootstrap interval, Wilcoxon signed-rank p, wins; then the per-run table for IGR."""
    from actvh.stats import paired_table, per_run_table

    if not {"actvh", "random"} <= set(metrics.policy):
        return
    t = paired_table(metrics, "actvh", "random", k, ["igr", "hull"], k_col="touches")
    print(f"\nPaired Act-VH minus random after {k} touches, per (run, repetition):")
    for _, r in t.iterrows():
        better = "lower" if r.metric == "chamfer_mm" else "higher"
        print(f"  {r.method:5s} {r.metric:10s} Act-VH {r.mean_a:.3f} vs random {r.mean_b:.3f}: mean difference "
              f"{r.mean_diff:+.3f} (95 % CI [{r.ci_low:+.3f}, {r.ci_high:+.3f}]), median {r.median_diff:+.3f}, "
              f"Wilcoxon p = {r.p_wilcoxon:.3g}, Act-VH {better} in {r.wins} of {r.n} pairs")
    for method in ("igr", "hull"):
        per = per_run_table(metrics, "actvh", "random", k, method, k_col="touches")
        print(f"\nPer run, {method} after {k} touches (Act-VH a, random b; mean over repetitions):")
        print(per.round(3).to_string())
    drop = (metrics[(metrics.status == "ok") & (metrics.method == "igr")]
            .groupby(["policy", "touches"]).chamfer_mm.mean())
    for policy in ("actvh", "random", "gpis"):
        if (policy, 0) in drop.index and (policy, k) in drop.index:
            print(f"IGR Chamfer with {policy} touches: {drop[(policy, 0)]:.2f} mm at 0 -> {drop[(policy, k)]:.2f} mm "
                  f"at {k} ({drop[(policy, 0)] - drop[(policy, k)]:.2f} mm less)")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--results", default="results")
    ap.add_argument("--touches", type=int, default=5)
    ap.add_argument("--long-folder", default="actvh_long")
    args = ap.parse_args(argv)
    res = Path(args.results)
    metrics = pd.read_csv(res / "metrics.csv", dtype={"reason": str, "rep": str})
    n_rows, n_bad = len(metrics), int((metrics.status != "ok").sum())
    print(f"{n_rows} metric rows, {n_bad} not ok ({metrics[metrics.status != 'ok'].status.value_counts().to_dict()})")
    main_rows = metrics[metrics.policy != args.long_folder]
    k = args.touches
    t0, tk = mean_table(main_rows, 0), mean_table(main_rows, k)
    both = t0.add_suffix("_k0").join(tk.add_suffix(f"_k{k}"))
    pd.set_option("display.width", 160)
    print(f"\nMean over runs and repetitions, after 0 and {k} touches:\n{both.round(3).to_string()}")

    print(f"\nPaper: {PAPER['actvh_vs_random']}")
    for method in ("igr", "hull"):
        if ("actvh", method) in tk.index and ("random", method) in tk.index:
            a, r = tk.loc[("actvh", method)], tk.loc[("random", method)]
            print(f"  here, {method}: Jaccard {a.jaccard:.3f} (Act-VH) vs {r.jaccard:.3f} (random), "
                  f"{100 * (a.jaccard / r.jaccard - 1):+.1f} %; Chamfer {a.chamfer_mm:.1f} vs {r.chamfer_mm:.1f} mm, "
                  f"{a.chamfer_mm - r.chamfer_mm:+.1f} mm")
    print(f"Paper: {PAPER['second']}")
    if "actvh" in tk.index.get_level_values(0):
        ranked = tk.loc["actvh"].sort_values("chamfer_mm")
        print("  here, Act-VH touches, by Chamfer: " +
              ", ".join(f"{m} {row.chamfer_mm:.1f} mm" for m, row in ranked.iterrows()))
    print(f"Paper: {PAPER['bpa_poisson']}")
    for method in ("bpa", "poisson"):
        if ("actvh", method) in tk.index and ("actvh", method) in t0.index:
            print(f"  here, {method}: Jaccard {t0.loc[('actvh', method)].jaccard:.3f} (0 touches) -> "
                  f"{tk.loc[('actvh', method)].jaccard:.3f} ({k} touches)")
    curve, level = long_levelling(metrics, args.long_folder)
    print(f"Paper: {PAPER['long']}")
    if curve is not None:
        marks = [t for t in (0, 5, 10, 20, 30, 40, 50) if t in curve.index]
        print("  here, mean IGR Chamfer at " + ", ".join(f"k={t}: {curve[t]:.1f} mm" for t in marks)
              + f"; within 0.5 mm of its final level from k = {level} on")
    paired(metrics[metrics.policy != args.long_folder], k)
    grasp_path = res / "grasping.csv"
    print(f"Paper: {PAPER['grasp']}")
    if grasp_path.exists():
        g = pd.read_csv(grasp_path)
        rates = g.groupby(["method", "touches"]).success.agg(["mean", "size"])
        print("  here (simulation): " + "; ".join(f"{m} after {t}: {100 * r['mean']:.0f} % of {int(r['size'])}"
                                                 for (m, t), r in rates.iterrows()))


if __name__ == "__main__":
    main()
