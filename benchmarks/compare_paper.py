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
    "actvh_vs_random": "Act-VH: about 10-20 % higher Jaccard than random touches and over 5 mm lower Chamfer (5 touches)",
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
    grasp_path = res / "grasping.csv"
    print(f"Paper: {PAPER['grasp']}")
    if grasp_path.exists():
        g = pd.read_csv(grasp_path)
        rates = g.groupby(["method", "touches"]).success.agg(["mean", "size"])
        print("  here (simulation): " + "; ".join(f"{m} after {t}: {100 * r['mean']:.0f} % of {int(r['size'])}"
                                                 for (m, t), r in rates.iterrows()))


if __name__ == "__main__":
    main()
