"""Fig. 9 of the paper for the simulated grasping experiment, and its summary table."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from actvh.analysis.figures import METHOD_LABELS, method_colours

__all__ = ["success_summary", "plot_grasping", "grasping_figure"]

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
    """Fig. 9 of :func:`grasping_figure` written to ``png`` (150 dpi) and ``pdf`` when given."""
    import matplotlib.pyplot as plt

    fig = grasping_figure(table, per_object_touches)
    Path(png).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(png, dpi=150)
    if pdf is not None:
        fig.savefig(pdf)
    plt.close(fig)


def grasping_figure(table: pd.DataFrame, per_object_touches: int | None = None):
    """Fig. 9, the Figure. Left: success rate against touches per method (error bars: standard error over the
    trials; each method shifted sideways by up to 5 % of the touch range, so equal rates stay visible), and
    the paper's real-robot rates after 5 touches as open stars in a column of their own.
    Right: success rate per object after ``per_object_touches`` (default: the most), each bar labelled
    with its successes/trials, so that a rate of zero reads "0/3" and an object without trials "n/a".
    Colours per method as in Fig. 5a; one legend for both panels, above them."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if table.empty:
        raise ValueError("plot_grasping: the grasping table is empty")
    table = table.copy()
    table["success"] = table["success"].astype(bool).astype(float)
    methods = [m for m in METHOD_LABELS if m in set(table.method)] + sorted(set(table.method) - set(METHOD_LABELS))
    label = {m: METHOD_LABELS.get(m, m) for m in methods}
    colours = method_colours(methods)
    touches = sorted(int(k) for k in table.touches.unique())
    k_last = int(per_object_touches if per_object_touches is not None else max(touches))
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.4), gridspec_kw={"width_ratios": [1, 2]})

    show_paper = _rate_panel(ax1, table, methods, label, colours, touches)
    _object_panel(ax2, table, methods, colours, k_last)

    handles = [matplotlib.patches.Patch(color=colours[m], label=label[m]) for m in methods]
    if show_paper:
        handles.append(matplotlib.lines.Line2D([], [], marker="*", ms=11, mfc="white", mec="0.3", linestyle="",
                                               label="paper (real robot)"))
    fig.legend(handles=handles, loc="upper center", ncol=len(handles), frameon=False, fontsize=9,
               bbox_to_anchor=(0.5, 1.0))
    fig.tight_layout(rect=(0, 0, 1, 0.93))
    return fig


def _rate_panel(ax1, table: pd.DataFrame, methods: list[str], label: dict, colours: dict, touches: list[int]) -> bool:
    """Fig. 9 left: the rate against touches, the paper's values in a column right of the last touch count;
    whether the paper's column is drawn."""
    span = max(max(touches) - min(touches), 1)
    paper_x = max(touches) + max(1.5, 0.3 * span)
    show_paper = 5 in touches and any(m in PAPER_SUCCESS_5 for m in methods)
    # methods side by side (up to 5 % of the touch range each way), so equal rates stay visible
    dodge = np.linspace(-0.05, 0.05, len(methods)) * span if len(methods) > 1 else [0.0]
    for i, m in enumerate(methods):
        g = table[table.method == m].groupby("touches").success
        mean, n = g.mean(), g.count()
        sem = np.sqrt(mean * (1 - mean) / np.maximum(n - 1, 1))
        ax1.errorbar(mean.index + dodge[i], mean.values, yerr=sem.values, marker="o", capsize=3, color=colours[m],
                     label=label[m])
        if show_paper and m in PAPER_SUCCESS_5:
            ax1.scatter([paper_x + (i - (len(methods) - 1) / 2) * 0.25], [PAPER_SUCCESS_5[m]], marker="*", s=150,
                        facecolor="white", edgecolor=colours[m], linewidth=1.5, zorder=5)
    ticks, tick_labels = list(touches), [str(k) for k in touches]
    if show_paper:
        ticks.append(paper_x)
        tick_labels.append("paper,\nreal robot,\n5 touches")
        ax1.axvline((max(touches) + paper_x) / 2, color="0.7", linewidth=0.8)
    ax1.set_xticks(ticks, tick_labels)
    ax1.set_xlim(min(touches) - 0.5, (paper_x if show_paper else max(touches)) + 0.6)
    ax1.set_xlabel("touches")
    ax1.set_ylabel("grasp success rate")
    ax1.set_ylim(-0.03, 1.03)
    ax1.grid(True, axis="y", alpha=0.3)
    ax1.set_title("Success against touches", fontsize=10)
    return show_paper


def _object_panel(ax2, table: pd.DataFrame, methods: list[str], colours: dict, k_last: int) -> None:
    """Fig. 9 right: the rate per object after ``k_last`` touches, every bar labelled successes/trials."""
    last = table[table.touches == k_last]
    objects = sorted(table.object.unique())
    width = 0.8 / max(len(methods), 1)
    x = np.arange(len(objects))
    for i, m in enumerate(methods):
        xs = x + (i - (len(methods) - 1) / 2) * width
        for xi, o in zip(xs, objects):
            trials = last[(last.method == m) & (last.object == o)].success
            if trials.empty:
                ax2.text(xi, 0.01, "n/a", ha="center", va="bottom", fontsize=6.5, color="0.4", rotation=90)
                continue
            rate = float(trials.mean())
            ax2.bar(xi, rate, width * 0.92, color=colours[m])
            if rate == 0:  # a visible mark on the axis, not an empty slot
                ax2.plot([xi - width * 0.4, xi + width * 0.4], [0.0, 0.0], color=colours[m], linewidth=3,
                         solid_capstyle="butt", clip_on=False, zorder=4)
            ax2.text(xi, rate + 0.015, f"{int(trials.sum())}/{len(trials)}", ha="center", va="bottom",
                     fontsize=6.5)
    ax2.set_xticks(x, objects, rotation=35, ha="right", fontsize=8)
    ax2.set_xlim(-0.6, len(objects) - 0.4)
    ax2.set_ylim(0, 1.12)
    ax2.set_yticks(np.linspace(0, 1, 6))
    ax2.set_ylabel(f"success rate after {k_last} touches")
    ax2.grid(True, axis="y", alpha=0.3)
    ax2.set_title(f"Per object, {k_last} touches (labels: successes/trials)", fontsize=10)
