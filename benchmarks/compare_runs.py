"""Before against after: two finished studies paired on the same episodes (run by hand).

    python benchmarks/compare_runs.py BEFORE/metrics.csv AFTER/metrics.csv [--touches 1,3,5]
        [--methods igr,hull,gpis] [--policies actvh,random,gpis]

Both tables are ``results/metrics.csv`` of the workflow. Each (policy, run, repetition, method)
after k touches is one pair; the printed difference is after minus before (Chamfer in mm: negative
is better; Jaccard: positive is better), with the bootstrap 95 % interval, the Wilcoxon signed-rank
p and how many pairs improved (:func:`actvh.analysis.stats.paired_comparison`). Failed rows leave their pair
out; ``n`` counts the pairs used.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import pandas as pd

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from actvh.analysis.stats import paired_table  # noqa: E402


def compare(before: pd.DataFrame, after: pd.DataFrame, policies: list[str], methods: list[str],
            touches: list[int]) -> pd.DataFrame:
    """One row per (policy, method, metric, k): after minus before on the same episodes."""
    rows = []
    for policy in policies:
        a = after[after["policy"] == policy].assign(policy="after")
        b = before[before["policy"] == policy].assign(policy="before")
        both = pd.concat([a, b], ignore_index=True)
        for k in touches:
            t = paired_table(both, "after", "before", k, methods, k_col="touches")
            rows.append(t.assign(policy=policy))
    return pd.concat(rows, ignore_index=True)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("before")
    ap.add_argument("after")
    ap.add_argument("--touches", default="1,3,5")
    ap.add_argument("--methods", default="igr,hull,gpis")
    ap.add_argument("--policies", default="actvh,random,gpis")
    args = ap.parse_args(argv)
    read = dict(dtype={"rep": str, "reason": str})
    before, after = pd.read_csv(args.before, **read), pd.read_csv(args.after, **read)
    table = compare(before, after, args.policies.split(","), args.methods.split(","),
                    [int(k) for k in args.touches.split(",")])
    print(f"after {args.after} minus before {args.before}, paired per (run, repetition)")
    for _, r in table.iterrows():
        better = "lower" if r.metric == "chamfer_mm" else "higher"
        print(f"{r.policy:<7} {r.method:<6} k={r.k} {r.metric:<10} before {r.mean_b:7.3f} after {r.mean_a:7.3f}: "
              f"{r.mean_diff:+.3f} [{r.ci_low:+.3f}, {r.ci_high:+.3f}], p = {r.p_wilcoxon:.3f}, "
              f"{better} in {r.wins} of {r.n}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
