"""The study's headline numbers next to what the paper reports (run by hand after the workflow).

    python benchmarks/compare_paper.py [--results results] [--touches 5] [--long-folder actvh_long]

Reads ``results/metrics.csv`` (and ``results/grasping.csv`` when present) and prints first the
object-level comparison of the policies (IGR and the hull): per-object means (over an object's runs,
rotated variants and repetitions), then the mean over objects, after 0 and ``--touches`` touches;
the difference to the stronger random baseline (random or random_free, whichever has the lower IGR
Chamfer) with a 95 % interval resampling objects and the Wilcoxon p over objects, the per-pair
numbers beside it, and each policy's share of the random-to-oracle gap (when an oracle ran).
Then, for the IGR reconstructions and the baselines after ``--touches`` touches, the quantities the
paper states in its text (``../shared/paper/protocol.md``, "Headline results"): Act-VH against
the stronger random baseline, the second-best method, BPA / Poisson Jaccard with touches, where the
long exploration levels off, and grasp success after 0 and the most touches. Those means are over
runs and repetitions of the rows with status ok; ``n`` counts them.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import pandas as pd

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from actvh.analysis.comparison import ORACLE, POLICIES, RANDOMS, policy_table, table_markdown  # noqa: E402
from actvh.analysis.stats import clustered_table, paired_table, per_run_table, stronger_random  # noqa: E402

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


def object_level(metrics: pd.DataFrame, k: int, ref: str | None, methods=("igr", "hull")) -> None:
    """The object-level table per method (:func:`actvh.analysis.comparison.policy_table`): one row per policy
    present, object means after 0 and ``k`` touches, the difference to ``ref`` per object and per pair,
    and the share of the ``ref``-to-oracle gap."""
    absent = [p for p in POLICIES if p not in set(metrics.policy)]
    if absent:
        print(f"No rows of {', '.join(absent)} in metrics.csv: "
              + ("no share of the random-to-oracle gap; " if ORACLE in absent else "")
              + (f"the stronger random baseline is {ref}." if ref else "no random baseline to compare with."))
    for method in methods:
        t = policy_table(metrics, k, method, ref=ref)
        n = int(t.objects.max()) if len(t) else 0
        print(f"\n{method}, per object ({n} objects; an object's runs, rotations and repetitions averaged first), "
              f"after 0 and {k} touches; differences to {ref} per object (95 % interval resampling objects, "
              f"Wilcoxon p over objects) and per (run, repetition) pair:")
        print(table_markdown(t))


def paired(metrics: pd.DataFrame, k: int, ref: str = "random") -> None:
    """Act-VH minus ``ref`` per (run, repetition) after ``k`` touches for IGR and the hull: mean with a
    95 % bootstrap interval, Wilcoxon signed-rank p, wins; then the per-run table for IGR."""
    if not {"actvh", ref} <= set(metrics.policy):
        return
    t = paired_table(metrics, "actvh", ref, k, ["igr", "hull"], k_col="touches")
    print(f"\nPaired Act-VH minus {ref} after {k} touches, per (run, repetition) (pairs are not independent: "
          f"see the object-level table first):")
    for _, r in t.iterrows():
        better = "lower" if r.metric == "chamfer_mm" else "higher"
        print(f"  {r.method:5s} {r.metric:10s} Act-VH {r.mean_a:.3f} vs {ref} {r.mean_b:.3f}: mean difference "
              f"{r.mean_diff:+.3f} (95 % CI [{r.ci_low:+.3f}, {r.ci_high:+.3f}]), median {r.median_diff:+.3f}, "
              f"Wilcoxon p = {r.p_wilcoxon:.3g}, Act-VH {better} in {r.wins} of {r.n} pairs")
    for method in ("igr", "hull"):
        per = per_run_table(metrics, "actvh", ref, k, method, k_col="touches")
        print(f"\nPer run, {method} after {k} touches (Act-VH a, {ref} b; mean over repetitions):")
        print(per.round(3).to_string())
    drop = (metrics[(metrics.status == "ok") & (metrics.method == "igr")]
            .groupby(["policy", "touches"]).chamfer_mm.mean())
    for policy in [p for p in POLICIES if p in set(metrics.policy)]:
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
    pd.set_option("display.width", 250)
    ref = stronger_random(main_rows, k, RANDOMS)
    present = [r for r in RANDOMS if r in set(main_rows.policy)]
    if len(present) > 1:
        print(f"Stronger random baseline after {k} touches (lower IGR Chamfer, mean over objects): {ref}")
    object_level(main_rows, k, ref)
    t0, tk = mean_table(main_rows, 0), mean_table(main_rows, k)
    both = t0.add_suffix("_k0").join(tk.add_suffix(f"_k{k}"))
    print(f"\nMean over runs and repetitions, after 0 and {k} touches:\n{both.round(3).to_string()}")

    print(f"\nPaper: {PAPER['actvh_vs_random']}")
    for method in ("igr", "hull"):
        if ref and ("actvh", method) in tk.index and (ref, method) in tk.index:
            a, r = tk.loc[("actvh", method)], tk.loc[(ref, method)]
            print(f"  here, {method}, over runs and repetitions: Jaccard {a.jaccard:.3f} (Act-VH) vs {r.jaccard:.3f} "
                  f"({ref}), {100 * (a.jaccard / r.jaccard - 1):+.1f} %; Chamfer {a.chamfer_mm:.1f} vs "
                  f"{r.chamfer_mm:.1f} mm, {a.chamfer_mm - r.chamfer_mm:+.1f} mm")
            o = clustered_table(main_rows, "actvh", ref, k, [method]).set_index("metric")
            j, c = o.loc["jaccard"], o.loc["chamfer_mm"]
            print(f"  here, {method}, over objects: Jaccard {j.mean_a:.3f} vs {j.mean_b:.3f}, "
                  f"{100 * (j.mean_a / j.mean_b - 1):+.1f} %; Chamfer {c.mean_a:.1f} vs {c.mean_b:.1f} mm, "
                  f"{c.mean_diff:+.1f} mm (95 % CI [{c.ci_low:+.1f}, {c.ci_high:+.1f}], {c.n_objects} objects)")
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
    if ref:
        paired(main_rows, k, ref)
    grasp_path = res / "grasping.csv"
    print(f"Paper: {PAPER['grasp']}")
    if grasp_path.exists():
        g = pd.read_csv(grasp_path)
        rates = g.groupby(["method", "touches"]).success.agg(["mean", "size"])
        print("  here (simulation): " + "; ".join(f"{m} after {t}: {100 * r['mean']:.0f} % of {int(r['size'])}"
                                                 for (m, t), r in rates.iterrows()))


if __name__ == "__main__":
    main()
