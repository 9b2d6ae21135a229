"""The study's policy comparison: every policy on the same episodes, clustered by object.

One row per policy (:data:`POLICIES` order, then any other): the object means of a method's Chamfer
(mm) and Jaccard after 0 and ``k`` touches, the difference to the stronger random baseline after ``k``
(per object: the mean over objects of each object's mean difference, a 95 % interval that resamples
objects, the Wilcoxon signed-rank p over the object means, the objects better; and per (run,
repetition) pair beside it), and the share of the random-to-oracle Chamfer gap the policy closes
(:func:`actvh.analysis.stats.gap_share`). The oracle reads the true mesh: it is the ceiling, marked in every
row and figure, never a robot's policy.

:func:`policy_table` is the table, :func:`comparison_markdown` the page the workflow writes
(``results/figures/policy_comparison.md``, rule ``compare_policies``), :func:`policy_curves_figure` the
figure (``results/figures/fig_policies.png``). ``benchmarks/compare_paper.py`` prints the same table.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from actvh.analysis.stats import clustered_table, gap_share, object_means, paired_values, stronger_random

#: The policies of the comparison, in its order (others follow in name order).
POLICIES = ["actvh", "actvh_paper", "random", "random_free", "gpis", "oracle"]
#: The random baselines; the headline compares with the stronger one (:func:`actvh.analysis.stats.stronger_random`).
RANDOMS = ("random", "random_free")
#: The analysis policy that reads the true mesh (the ceiling).
ORACLE = "oracle"
#: What a row's policy is, for the tables and the figure.
POLICY_NOTES = {"actvh": "ours", "actvh_paper": "the paper's rule (maximum shape-sample variance)",
                "random": "the paper's random", "random_free": "random, skips swept space as Act-VH does",
                "gpis": "GPIS standard deviation", "oracle": "reads the true mesh: the ceiling, analysis only"}


def ordered_policies(metrics: pd.DataFrame) -> list[str]:
    """The policies of ``metrics`` (column ``policy``) in :data:`POLICIES` order, then the others sorted."""
    present = set(metrics["policy"])
    return [p for p in POLICIES if p in present] + sorted(present - set(POLICIES))


def _fmt(x: float, spec: str = ".2f") -> str:
    return "–" if x is None or not np.isfinite(x) else format(x, spec)


def policy_table(metrics: pd.DataFrame, k: int, method: str = "igr", ref: str | None = None,
                 policies: list[str] | None = None, n_boot: int = 10000) -> pd.DataFrame:
    """The comparison of ``method`` after ``k`` touches, one row per policy, as numbers.

    metrics : the study's ``metrics.csv`` (columns policy, run, rep, touches, method, chamfer_mm,
    jaccard, status). ref : the baseline of the differences (None: :func:`actvh.analysis.stats.stronger_random`
    at ``k``). Columns: policy, note, objects, pairs, chamfer_k0, chamfer_k, jaccard_k0, jaccard_k (object
    means, mm and -), then against ``ref``: d_chamfer, d_chamfer_lo, d_chamfer_hi, p_chamfer,
    better_chamfer, d_jaccard, ..., pair_d_chamfer, pair_p_chamfer, and with an oracle gap, gap_lo,
    gap_hi (shares of the Chamfer gap, 1 = the oracle)."""
    ref = ref if ref is not None else stronger_random(metrics, k, RANDOMS, method=method)
    policies = policies or ordered_policies(metrics)
    rows = []
    for policy in policies:
        row: dict = {"policy": policy, "note": POLICY_NOTES.get(policy, "")}
        v = paired_values(metrics, k, method, "chamfer_mm", [policy])
        row["objects"], row["pairs"] = int(v["object"].nunique()) if len(v) else 0, int(len(v))
        for metric, name in (("chamfer_mm", "chamfer"), ("jaccard", "jaccard")):
            for kk, suffix in ((0, "k0"), (k, "k")):
                vv = paired_values(metrics, kk, method, metric, [policy])
                row[f"{name}_{suffix}"] = float(object_means(vv, [policy]).iloc[0]) if len(vv) else np.nan
        if ref and policy != ref and ref in set(metrics["policy"]):
            t = clustered_table(metrics, policy, ref, k, [method], n_boot=n_boot).set_index("metric")
            for metric, name in (("chamfer_mm", "chamfer"), ("jaccard", "jaccard")):
                r = t.loc[metric]
                row.update({f"d_{name}": r.mean_diff, f"d_{name}_lo": r.ci_low, f"d_{name}_hi": r.ci_high,
                            f"p_{name}": r.p_wilcoxon, f"better_{name}": f"{r.objects_better}/{r.n_objects}",
                            f"pair_d_{name}": r.pair_mean_diff, f"pair_p_{name}": r.pair_p_wilcoxon})
        if ref and ORACLE in set(metrics["policy"]) and ref in set(metrics["policy"]):
            g = gap_share(metrics, policy, ref, ORACLE, k, method=method, n_boot=n_boot)
            row.update(gap=g["share"], gap_lo=g["ci_low"], gap_hi=g["ci_high"])
        rows.append(row)
    out = pd.DataFrame(rows)
    out.attrs.update(ref=ref, k=k, method=method)
    return out


def _interval(row, name: str, spec: str) -> str:
    """``d [lo, hi]`` of a :func:`policy_table` row's difference ``d_<name>``."""
    return f"{_fmt(row[f'd_{name}'], spec)} [{_fmt(row[f'd_{name}_lo'], spec)}, {_fmt(row[f'd_{name}_hi'], spec)}]"


def table_markdown(table: pd.DataFrame) -> str:
    """A Markdown table of :func:`policy_table`'s rows (the oracle marked)."""
    ref, k = table.attrs.get("ref"), table.attrs.get("k")
    head = ["policy", "Chamfer k=0 (mm)", f"Chamfer k={k}", f"Jaccard k={k}"]
    if ref:
        head += [f"minus {ref}, Chamfer (95 % CI over objects)", "p (objects)", "objects better",
                 "per pair (p)", f"minus {ref}, Jaccard (95 % CI)"]
    if "gap" in table:
        head += ["share of the gap closed (95 % CI)"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for _, r in table.iterrows():
        name = r.policy + (" (reads the true mesh)" if r.policy == ORACLE else "")
        cells = [name, _fmt(r.chamfer_k0), _fmt(r.chamfer_k), _fmt(r.jaccard_k, ".3f")]
        if ref:
            if "d_chamfer" in r and pd.notna(r.get("d_chamfer")):
                cells += [_interval(r, "chamfer", "+.2f"), _fmt(r.p_chamfer, ".2g"), str(r.better_chamfer),
                          f"{_fmt(r.pair_d_chamfer, '+.2f')} ({_fmt(r.pair_p_chamfer, '.2g')})",
                          _interval(r, "jaccard", "+.3f")]
            else:
                cells += ["(the baseline)" if r.policy == ref else "–", "", "", "", ""]
        if "gap" in table:
            cells += [f"{_fmt(100 * r.gap, '.0f')} % [{_fmt(100 * r.gap_lo, '.0f')}, {_fmt(100 * r.gap_hi, '.0f')}]"]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def comparison_markdown(metrics: pd.DataFrame, k: int, methods=("igr", "hull"), n_boot: int = 10000) -> str:
    """The policy comparison page: for each method, what is compared and :func:`table_markdown`."""
    ok = metrics[metrics["status"] == "ok"] if "status" in metrics else metrics
    parts = ["# Policies compared on the same episodes\n",
             f"{len(ok)} metric rows with status ok of {len(metrics)}. Every policy's episodes of one (run, "
             "repetition) start from the same camera cloud and the same first completion. Means are over "
             "objects (an object's runs, rotations and repetitions averaged first); differences are per "
             "object, with a 95 % percentile bootstrap interval that resamples objects and a Wilcoxon "
             "signed-rank test over the object means; the per-(run, repetition) pair figures beside them "
             "treat pairs as independent, which they are not. The share of the gap is (random - policy) / "
             "(random - oracle) of the Chamfer object means; – where the gap's own interval reaches 0.\n"]
    for method in methods:
        if method not in set(metrics["method"]):
            continue
        t = policy_table(metrics, k, method, n_boot=n_boot)
        parts.append(f"\n## {method}, after {k} touches (baseline: {t.attrs['ref']})\n")
        parts.append(table_markdown(t))
        notes = [f"- {p}: {POLICY_NOTES[p]}" for p in t.policy if p in POLICY_NOTES]
        parts.append("\n" + "\n".join(notes) + "\n")
    return "".join(parts)


def policy_curves(metrics: pd.DataFrame, method: str = "igr", max_touches: int | None = None) -> pd.DataFrame:
    """Object means and their standard error over objects of Chamfer and Jaccard per (policy, touches)
    for ``method``, status ok rows. Columns: policy, touches, {chamfer_mm,jaccard}_{mean,sem}, objects."""
    df = metrics[(metrics["method"] == method) & (metrics["status"] == "ok")].copy()
    if max_touches is not None:
        df = df[df["touches"] <= max_touches]
    df["object"] = df["run"].astype(str).str.split("@").str[0]
    per_obj = df.groupby(["policy", "touches", "object"])[["chamfer_mm", "jaccard"]].mean().reset_index()
    g = per_obj.groupby(["policy", "touches"])
    out = g[["chamfer_mm", "jaccard"]].mean().add_suffix("_mean")
    sem = g[["chamfer_mm", "jaccard"]].std(ddof=1).div(np.sqrt(g.size()), axis=0).fillna(0.0).add_suffix("_sem")
    return out.join(sem).assign(objects=g.size()).reset_index()


def policy_curves_figure(metrics: pd.DataFrame, method: str = "igr", max_touches: int | None = None):
    """Two panels (Chamfer, Jaccard) against touches, one line per policy (object means, +-1 standard
    error over objects); the oracle dashed grey and labelled as reading the true mesh. The Figure."""
    import matplotlib.pyplot as plt

    from actvh.analysis.figures import POLICY_LABELS  # matplotlib only when a figure is drawn

    curves = policy_curves(metrics, method, max_touches)
    if curves.empty:
        raise ValueError(f"no rows of method {method!r} with status ok to plot")
    colours = {"actvh": "tab:blue", "actvh_paper": "tab:purple", "random": "tab:orange",
               "random_free": "tab:red", "gpis": "tab:olive", "oracle": "0.45"}
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2))
    for ax, (key, label) in zip(axes, (("chamfer_mm", f"{method.upper()} Chamfer distance [mm]"),
                                       ("jaccard", f"{method.upper()} Jaccard similarity [-]"))):
        order = ordered_policies(curves)
        for i, policy in enumerate(order):
            c = curves[curves.policy == policy].sort_values("touches")
            oracle = policy == ORACLE
            dodge = 0.24 * (i / max(1, len(order) - 1) - 0.5)  # side by side, so the error bars stay apart
            ax.errorbar(c.touches + dodge, c[f"{key}_mean"], yerr=c[f"{key}_sem"],
                        label=POLICY_LABELS.get(policy, policy),
                        color=colours.get(policy), linestyle="--" if oracle else "-", marker="o", ms=4,
                        linewidth=1.2 if oracle else 1.6, elinewidth=0.7, capsize=2)
        ax.set_xlabel("touches")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    n = int(curves.objects.max())
    axes[0].legend(fontsize=8, frameon=False)
    fig.suptitle(f"Touch policies on the same episodes: means over {n} objects, error bars ±1 standard error "
                 "over objects", fontsize=10)
    fig.tight_layout()
    return fig


def _worse(v0: pd.DataFrame, vk: pd.DataFrame, column: str) -> tuple[int, int]:
    """(pairs whose ``column`` in ``vk`` is above its value in ``v0``, pairs in both): of
    :func:`actvh.analysis.stats.paired_values` tables at k = 0 and after k touches."""
    both = v0[[column]].join(vk[[column]].rename(columns={column: "k"}), how="inner")
    return int((both["k"] > both[column]).sum()), int(len(both))


def settings_table(metrics_by_setting: dict[str, pd.DataFrame], k: int, method: str = "igr",
                   policies=("actvh", "random"), baseline: str | None = None, group=None,
                   n_boot: int = 10000) -> pd.DataFrame:
    """Completion (or other) settings compared on the same runs: one row per (group, setting, policy).

    metrics_by_setting : setting name -> that study's ``metrics.csv`` (the same runs and repetitions;
    the first setting is the ``baseline`` unless named). group : ``run -> label`` (e.g. YCB or our own
    objects), rows for each label and for ``all``; None: ``all`` only. Columns: group, setting, policy,
    objects, chamfer_k0, chamfer_k (object means, mm), drop (k0 - k), worse / episodes (ending above
    their k = 0), d_base / d_base_lo / d_base_hi / p_base (this setting minus the baseline's same policy
    after ``k``, per object, 95 % interval resampling objects, Wilcoxon over objects), and for a policy
    other than the first, d_first / ... (minus the first policy of ``policies`` in the same setting:
    e.g. random minus Act-VH)."""
    names = list(metrics_by_setting)
    baseline = baseline or names[0]
    policies = list(policies)
    tagged = []
    for name, m in metrics_by_setting.items():
        t = m[m["policy"].isin(policies)].copy()
        t["label"] = t["policy"] + "|" + name
        tagged.append(t)
    every = pd.concat(tagged, ignore_index=True)
    labels = {"all": lambda run: True}
    if group is not None:
        for g in sorted({group(r) for r in every["run"]}):
            labels[g] = (lambda g_: (lambda run: group(run) == g_))(g)
    rows = []
    for g, keep in labels.items():
        sub = every[[bool(keep(r)) for r in every["run"]]].copy()
        sub["policy"] = sub["label"]
        for name in names:
            for policy in policies:
                lab = f"{policy}|{name}"
                if lab not in set(sub["policy"]):
                    continue
                v0 = paired_values(sub, 0, method, "chamfer_mm", [lab])
                vk = paired_values(sub, k, method, "chamfer_mm", [lab])
                worse, n = _worse(v0, vk, lab)
                row = {"group": g, "setting": name, "policy": policy, "objects": int(vk["object"].nunique()),
                       "chamfer_k0": float(object_means(v0, [lab]).iloc[0]) if len(v0) else np.nan,
                       "chamfer_k": float(object_means(vk, [lab]).iloc[0]) if len(vk) else np.nan,
                       "worse": worse, "episodes": n}
                row["drop"] = row["chamfer_k0"] - row["chamfer_k"]
                for other, key in ((f"{policy}|{baseline}", "base"), (f"{policies[0]}|{name}", "first")):
                    if other == lab or other not in set(sub["policy"]):
                        continue
                    r = clustered_table(sub, lab, other, k, [method], n_boot=n_boot).iloc[0]
                    row.update({f"d_{key}": r.mean_diff, f"d_{key}_lo": r.ci_low, f"d_{key}_hi": r.ci_high,
                                f"p_{key}": r.p_wilcoxon, f"better_{key}": f"{r.objects_better}/{r.n_objects}"})
                rows.append(row)
    out = pd.DataFrame(rows)
    out.attrs.update(k=k, method=method, baseline=baseline, first=policies[0])
    return out


def settings_markdown(table: pd.DataFrame) -> str:
    """A Markdown table of :func:`settings_table`'s rows."""
    k, base, first = table.attrs["k"], table.attrs["baseline"], table.attrs["first"]
    head = ["objects", "setting", "policy", "n obj", f"Chamfer k=0 -> {k} (mm)", "ending worse than k=0",
            f"minus {base} (95 % CI; p; better)", f"minus {first} (95 % CI; p; better)"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]

    def diff(r, key):
        if f"d_{key}" not in r or pd.isna(r.get(f"d_{key}")):
            return "–"
        return (f"{_fmt(r[f'd_{key}'], '+.2f')} [{_fmt(r[f'd_{key}_lo'], '+.2f')}, {_fmt(r[f'd_{key}_hi'], '+.2f')}]"
                f"; {_fmt(r[f'p_{key}'], '.2g')}; {r[f'better_{key}']}")

    for _, r in table.iterrows():
        lines.append("| " + " | ".join([str(r.group), str(r.setting), str(r.policy), str(r.objects),
                                        f"{_fmt(r.chamfer_k0)} -> {_fmt(r.chamfer_k)}", f"{r.worse}/{r.episodes}",
                                        diff(r, "base"), diff(r, "first")]) + " |")
    return "\n".join(lines) + "\n"
