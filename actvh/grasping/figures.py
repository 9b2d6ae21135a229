"""Fig. 9 of the paper for the simulated grasping experiment, and its summary table."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

__all__ = ["success_summary", "plot_grasping"]

#: the paper's real-robot success rates after 5 touches (section IV-C)
PAPER_SUCCESS_5 = {"igr": 0.80, "hull": 0.467}


def success_summary(table: pd.DataFrame) -> pd.DataFrame:
    """Success rate per (method, touches): ``method, touches, trials, successes, success_rate,
    seconds_mean, seconds_median`` plus the count of each failure reason (``reason_<name>``)."""
    if table.empty:
        raise ValueError("success_summary: the grasping table is empty")
    rows = []
    for (method, k), g in table.groupby(["method", "touches"], sort=True):
        row = {"method": method, "touches": int(k), "trials": len(g), "successes": int(g.success.sum()),
               "success_rate": float(g.success.mean()), "seconds_mean": float(g.seconds.mean()),
               "seconds_median": float(g.seconds.median())}
        for reason, n in g.reason.value_counts().items():
            row[f"reason_{reason}"] = int(n)
        rows.append(row)
    out = pd.DataFrame(rows)
    reasons = [c for c in out.columns if c.startswith("reason_")]
    out[reasons] = out[reasons].fillna(0).astype(int)
    return out


def plot_grasping(table: pd.DataFrame, png, pdf=None, per_object_touches: int | None = None) -> None:
    """Left: mean success rate against touches per method (error bars: standard error over
    trials). Right: success rate per object after ``per_object_touches`` (default: the most)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if table.empty:
        raise ValueError("plot_grasping: the grasping table is empty")
    table = table.copy()
    table["success"] = table["success"].astype(bool).astype(float)
    methods = sorted(table.method.unique())
    k_last = int(per_object_touches if per_object_touches is not None else table.touches.max())
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4), gridspec_kw={"width_ratios": [1, 2]})
    colours = {m: f"C{i}" for i, m in enumerate(methods)}
    for m in methods:
        g = table[table.method == m].groupby("touches").success
        mean, n = g.mean(), g.count()
        sem = np.sqrt(mean * (1 - mean) / np.maximum(n - 1, 1))
        ax1.errorbar(mean.index, mean.values, yerr=sem.values, marker="o", capsize=3, label=m,
                     color=colours[m])
        if m in PAPER_SUCCESS_5 and 5 in set(table.touches):
            ax1.scatter([5], [PAPER_SUCCESS_5[m]], marker="*", s=120, color=colours[m], edgecolor="k",
                        zorder=5, label=f"{m}, paper (real robot)")
    ax1.set_xlabel("touches")
    ax1.set_ylabel("grasp success rate")
    ax1.set_ylim(-0.05, 1.05)
    ax1.set_xticks(sorted(table.touches.unique()))
    ax1.legend(fontsize=8)
    ax1.set_title("Success against touches")
    last = table[table.touches == k_last]
    objects = sorted(last.object.unique()) if not last.empty else []
    width = 0.8 / max(len(methods), 1)
    x = np.arange(len(objects))
    for i, m in enumerate(methods):
        rates = [last[(last.method == m) & (last.object == o)].success.mean() for o in objects]
        ax2.bar(x + (i - (len(methods) - 1) / 2) * width, np.nan_to_num(rates), width, label=m,
                color=colours[m])
    ax2.set_xticks(x)
    ax2.set_xticklabels(objects, rotation=35, ha="right", fontsize=8)
    ax2.set_ylim(0, 1.05)
    ax2.set_ylabel(f"success rate after {k_last} touches")
    ax2.legend(fontsize=8)
    ax2.set_title(f"Per object, {k_last} touches")
    fig.tight_layout()
    Path(png).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(png, dpi=150)
    if pdf is not None:
        fig.savefig(pdf)
    plt.close(fig)
