"""Paired comparisons of two policies (or two settings) on the same episodes, per pair and per object.

Two episodes of the same (test run, repetition) share the object, the camera cloud and the seed of
the repetition, so their metrics are paired. :func:`paired_comparison` gives the mean difference
over pairs with a percentile bootstrap 95 % interval, the Wilcoxon signed-rank p-value (two-sided)
and the number of wins.

The pairs are not independent: the repetitions of a run and the rotated variants of one object
(``"021_bleach_cleanser@y90"`` is object ``021_bleach_cleanser``, :func:`object_of`) share the shape.
The unit of the study's claims is therefore the object: :func:`clustered_comparison` averages the
differences per object, then over objects, bootstraps by resampling objects and tests the object
means; :func:`clustered_table` does so per (method, metric) from ``metrics.csv`` with the per-pair
numbers beside it. :func:`gap_share` is the share of the random-to-oracle gap a policy closes and
:func:`stronger_random` picks the random baseline to compare with.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy import stats

LOWER_IS_BETTER = {"chamfer_mm": True, "jaccard": False}
"""The metrics compared, and whether lower is better."""


def object_of(run: str) -> str:
    """The object of a test run: the part before ``@`` (``"014_lemon@r0"`` -> ``"014_lemon"``)."""
    return str(run).split("@", 1)[0]


def paired_comparison(a: np.ndarray, b: np.ndarray, lower_is_better: bool = True, n_boot: int = 10000,
                      seed: int = 0) -> dict:
    """Compare paired samples ``a`` and ``b`` (n,) (e.g. Act-VH's and random's Chamfer per pair).

    Returns ``{"n", "mean_diff", "ci_low", "ci_high", "median_diff", "p_wilcoxon", "wins", "ties"}``:
    ``diff = a - b``; the 95 % interval is the percentile bootstrap of the mean (``n_boot`` resamples,
    ``seed``); ``wins`` counts pairs where ``a`` is better (lower when ``lower_is_better``, else higher);
    the p-value is scipy's two-sided Wilcoxon signed-rank test (NaN with fewer than 2 non-zero diffs).
    Pairs with a NaN on either side are left out (``n`` counts the rest).
    """
    a = np.asarray(a, dtype=float).reshape(-1)
    b = np.asarray(b, dtype=float).reshape(-1)
    if a.shape != b.shape:
        raise ValueError(f"paired_comparison: {a.shape} and {b.shape} values are not paired")
    ok = np.isfinite(a) & np.isfinite(b)
    d = a[ok] - b[ok]
    n = len(d)
    out = {"n": n, "mean_diff": np.nan, "ci_low": np.nan, "ci_high": np.nan, "median_diff": np.nan,
           "p_wilcoxon": np.nan, "wins": 0, "ties": 0}
    if n == 0:
        return out
    rng = np.random.default_rng(seed)
    boot = d[rng.integers(0, n, size=(n_boot, n))].mean(axis=1)
    better = d < 0 if lower_is_better else d > 0
    out.update(mean_diff=float(d.mean()), ci_low=float(np.percentile(boot, 2.5)),
               ci_high=float(np.percentile(boot, 97.5)), median_diff=float(np.median(d)),
               wins=int(better.sum()), ties=int((d == 0).sum()))
    if np.count_nonzero(d) >= 2:
        out["p_wilcoxon"] = float(stats.wilcoxon(d).pvalue)
    return out


def paired_table(metrics: pd.DataFrame, policy_a: str, policy_b: str, k: int, methods: list[str],
                 keys: tuple[str, ...] = ("run", "rep"), k_col: str = "k") -> pd.DataFrame:
    """One row per (method, metric) comparing ``policy_a`` against ``policy_b`` after ``k`` touches.

    metrics : a table with columns policy, run, rep, ``k_col`` (touches made), method, chamfer_mm,
    jaccard and optionally status (the study's ``metrics.csv`` names the touches column ``touches``).
    Failed rows count as missing (their pair is left out). Chamfer: lower is better; Jaccard: higher
    is better.
    """
    df = metrics[(metrics[k_col] == k) & metrics["method"].isin(methods)].copy()
    if "status" in df:
        df.loc[df["status"] != "ok", ["chamfer_mm", "jaccard"]] = np.nan
    rows = []
    for method in methods:
        m = df[df["method"] == method]
        a = m[m["policy"] == policy_a].set_index(list(keys))
        b = m[m["policy"] == policy_b].set_index(list(keys))
        idx = a.index.intersection(b.index)
        for metric, lower in (("chamfer_mm", True), ("jaccard", False)):
            r = paired_comparison(a.loc[idx, metric].to_numpy(), b.loc[idx, metric].to_numpy(), lower)
            rows.append({"method": method, "metric": metric, "a": policy_a, "b": policy_b, "k": k,
                         "mean_a": float(a.loc[idx, metric].mean()), "mean_b": float(b.loc[idx, metric].mean()),
                         **r})
    return pd.DataFrame(rows)


def per_run_table(metrics: pd.DataFrame, policy_a: str, policy_b: str, k: int, method: str,
                  k_col: str = "k") -> pd.DataFrame:
    """Per test run: mean Chamfer / Jaccard of ``policy_a`` and ``policy_b`` after ``k`` touches with
    ``method`` over the repetitions both have, their difference and the wins of ``policy_a``."""
    df = metrics[(metrics[k_col] == k) & (metrics["method"] == method)].copy()
    if "status" in df:
        df.loc[df["status"] != "ok", ["chamfer_mm", "jaccard"]] = np.nan
    a = df[df["policy"] == policy_a].set_index(["run", "rep"])[["chamfer_mm", "jaccard"]]
    b = df[df["policy"] == policy_b].set_index(["run", "rep"])[["chamfer_mm", "jaccard"]]
    j = a.merge(b, left_index=True, right_index=True, how="inner", suffixes=("_a", "_b")).dropna()
    j["chamfer_diff"] = j["chamfer_mm_a"] - j["chamfer_mm_b"]
    j["jaccard_diff"] = j["jaccard_a"] - j["jaccard_b"]
    j["win"] = j["chamfer_diff"] < 0
    g = j.groupby(level="run")
    out = g[["chamfer_mm_a", "chamfer_mm_b", "chamfer_diff", "jaccard_a", "jaccard_b", "jaccard_diff"]].mean()
    out["wins"] = g["win"].sum().astype(int)
    out["pairs"] = g.size()
    return out


def _wilcoxon(d: np.ndarray) -> float:
    """Two-sided Wilcoxon signed-rank p of ``d``; NaN with fewer than 2 non-zero values."""
    return float(stats.wilcoxon(d).pvalue) if np.count_nonzero(d) >= 2 else np.nan


def clustered_comparison(a: np.ndarray, b: np.ndarray, objects, lower_is_better: bool = True,
                         n_boot: int = 10000, seed: int = 0) -> dict:
    """Compare paired samples ``a`` and ``b`` (n,) whose pairs belong to ``objects`` (n,) labels.

    Object level: ``diff = a - b`` is averaged per object (over that object's pairs), ``mean_diff``
    is the mean of those object means (every object weighs the same, whatever its number of
    repetitions or rotated variants); ``ci_low`` / ``ci_high`` the percentile bootstrap 95 %
    interval resampling objects with replacement (``n_boot`` resamples, ``seed``); ``p_wilcoxon``
    the two-sided Wilcoxon signed-rank test over the object means (NaN with fewer than 2 non-zero);
    ``objects_better`` / ``objects_ties`` count objects whose mean difference favours ``a``
    (lower when ``lower_is_better``, else higher) or is 0; ``n_objects``, ``n_pairs``.
    Pair level, as :func:`paired_comparison`: ``pair_mean_diff``, ``pair_ci_low``, ``pair_ci_high``,
    ``pair_median_diff``, ``pair_p_wilcoxon``, ``pair_wins``, ``pair_ties``.
    Pairs with a NaN on either side are left out of both.
    """
    a = np.asarray(a, dtype=float).reshape(-1)
    b = np.asarray(b, dtype=float).reshape(-1)
    objects = np.asarray(objects, dtype=object).reshape(-1)
    if not a.shape == b.shape == objects.shape:
        raise ValueError(f"clustered_comparison: {a.shape} and {b.shape} values with {objects.shape} "
                         "object labels are not paired")
    ok = np.isfinite(a) & np.isfinite(b)
    pair = paired_comparison(a[ok], b[ok], lower_is_better, n_boot, seed)
    out = {"n_objects": 0, "n_pairs": pair["n"], "mean_diff": np.nan, "ci_low": np.nan, "ci_high": np.nan,
           "p_wilcoxon": np.nan, "objects_better": 0, "objects_ties": 0,
           **{f"pair_{key}": value for key, value in pair.items() if key != "n"}}
    if not ok.any():
        return out
    d = pd.Series(a[ok] - b[ok]).groupby(objects[ok]).mean().to_numpy()
    m = len(d)
    rng = np.random.default_rng(seed)
    boot = d[rng.integers(0, m, size=(n_boot, m))].mean(axis=1)
    better = d < 0 if lower_is_better else d > 0
    out.update(n_objects=m, mean_diff=float(d.mean()), ci_low=float(np.percentile(boot, 2.5)),
               ci_high=float(np.percentile(boot, 97.5)), p_wilcoxon=_wilcoxon(d),
               objects_better=int(better.sum()), objects_ties=int((d == 0).sum()))
    return out


def paired_values(metrics: pd.DataFrame, k: int, method: str, metric: str, policies, k_col: str = "touches",
                  keys: tuple[str, ...] = ("run", "rep")) -> pd.DataFrame:
    """``metric`` after ``k`` touches with ``method``: one column per policy of ``policies``, one row
    per ``keys`` pair that every one of them has with a finite value (rows whose status is not ok
    count as missing), and an ``object`` column (:func:`object_of` of the run). With one policy, its
    own pairs; :func:`object_means` of it gives the object-level mean."""
    policies = list(dict.fromkeys(policies))  # a policy named twice is one column
    df = metrics[(metrics[k_col] == k) & (metrics["method"] == method) & metrics["policy"].isin(policies)]
    if "status" in df:
        df = df[df["status"] == "ok"]
    df = df[np.isfinite(df[metric].astype(float))]
    if df.empty:
        return pd.DataFrame(columns=[*policies, "object"], index=pd.MultiIndex.from_tuples([], names=list(keys)))
    wide = df.pivot_table(index=list(keys), columns="policy", values=metric, aggfunc="first")
    wide = wide.reindex(columns=list(policies)).dropna()
    wide.columns.name = None
    wide["object"] = [object_of(run) for run in wide.index.get_level_values("run")]
    return wide


def object_means(values: pd.DataFrame, columns) -> pd.Series:
    """Mean over objects of the per-object means (over their pairs) of each of ``columns``."""
    return values.groupby("object")[list(columns)].mean().mean()


def clustered_table(metrics: pd.DataFrame, policy_a: str, policy_b: str, k: int, methods: list[str],
                    k_col: str = "touches", keys: tuple[str, ...] = ("run", "rep"), n_boot: int = 10000,
                    seed: int = 0) -> pd.DataFrame:
    """One row per (method, metric) comparing ``policy_a`` against ``policy_b`` after ``k`` touches,
    per object (:func:`clustered_comparison`) with the per-pair numbers beside it.

    metrics : a table with columns policy, run, rep, ``k_col``, method, chamfer_mm, jaccard and
    optionally status (rows not ok count as missing; their pair is left out of that metric).
    Columns: method, metric, a, b, k, ``mean_a`` / ``mean_b`` (mean over objects of the per-object
    means), ``pair_mean_a`` / ``pair_mean_b`` (mean over pairs) and those of
    :func:`clustered_comparison`. Chamfer: lower is better; Jaccard: higher is better.
    """
    rows = []
    for method in methods:
        for metric, lower in LOWER_IS_BETTER.items():
            v = paired_values(metrics, k, method, metric, (policy_a, policy_b), k_col, keys)
            means = object_means(v, (policy_a, policy_b)) if len(v) else pd.Series(np.nan, [policy_a, policy_b])
            r = clustered_comparison(v[policy_a].to_numpy(), v[policy_b].to_numpy(), v["object"].to_numpy(),
                                     lower, n_boot, seed)
            rows.append({"method": method, "metric": metric, "a": policy_a, "b": policy_b, "k": k,
                         "mean_a": float(means[policy_a]), "mean_b": float(means[policy_b]),
                         "pair_mean_a": float(v[policy_a].mean()), "pair_mean_b": float(v[policy_b].mean()),
                         **r})
    return pd.DataFrame(rows)


def gap_share(metrics: pd.DataFrame, policy: str, random_policy: str, oracle_policy: str, k: int,
              method: str = "igr", metric: str = "chamfer_mm", k_col: str = "touches", n_boot: int = 10000,
              seed: int = 0) -> dict:
    """The share of the random-to-oracle gap that ``policy`` closes after ``k`` touches.

    Only the (run, rep) pairs that all three policies have (status ok, finite ``metric``) count. Each
    policy's value is the mean over objects of its per-object means; ``share = (random - policy) /
    (random - oracle)`` (the ratio of those means; 0: no better than random, 1: as good as the oracle;
    the same formula serves Jaccard, whose gap is negative). The 95 % interval is the percentile
    bootstrap resampling objects with replacement and recomputing the ratio. A ratio's interval is
    only defined while its denominator keeps its sign: when more than 2.5 % of the resampled gaps
    ``random - oracle`` are 0 or of the other sign than the observed one (the gap's own 95 % interval
    reaches 0), ``ci_low`` and ``ci_high`` are NaN. ``gap_flips`` is that fraction.

    Returns ``{"share", "ci_low", "ci_high", "policy_mean", "random_mean", "oracle_mean", "n_objects",
    "n_pairs", "gap_flips"}``.
    """
    v = paired_values(metrics, k, method, metric, (policy, random_policy, oracle_policy), k_col)
    out = {"share": np.nan, "ci_low": np.nan, "ci_high": np.nan, "policy_mean": np.nan, "random_mean": np.nan,
           "oracle_mean": np.nan, "n_objects": 0, "n_pairs": len(v), "gap_flips": np.nan}
    if v.empty:
        return out
    per = v.groupby("object")[list(dict.fromkeys((policy, random_policy, oracle_policy)))].mean()
    p, r, o = (per[c].to_numpy() for c in (policy, random_policy, oracle_policy))
    gap = r.mean() - o.mean()
    out.update(policy_mean=float(p.mean()), random_mean=float(r.mean()), oracle_mean=float(o.mean()),
               n_objects=len(per))
    if gap == 0:
        return out
    out["share"] = float((r.mean() - p.mean()) / gap)
    idx = np.random.default_rng(seed).integers(0, len(per), size=(n_boot, len(per)))
    boot_gap = r[idx].mean(axis=1) - o[idx].mean(axis=1)
    flips = float(np.mean(np.sign(boot_gap) != np.sign(gap)))
    out["gap_flips"] = flips
    if flips <= 0.025:
        boot = (r[idx].mean(axis=1) - p[idx].mean(axis=1)) / boot_gap
        out.update(ci_low=float(np.percentile(boot, 2.5)), ci_high=float(np.percentile(boot, 97.5)))
    return out


def stronger_random(metrics: pd.DataFrame, k: int, candidates=("random", "random_free"), method: str = "igr",
                    metric: str = "chamfer_mm", k_col: str = "touches") -> str | None:
    """The better of the random baselines ``candidates`` after ``k`` touches with ``method``: lowest
    mean over objects of the per-object mean ``metric`` (highest for Jaccard), on the (run, rep) pairs
    that all candidates present have (each on its own pairs where they share none). None when no
    candidate is in ``metrics``; ties go to the earlier candidate."""
    present = [c for c in candidates if c in set(metrics["policy"])]
    if len(present) <= 1:
        return present[0] if present else None
    v = paired_values(metrics, k, method, metric, present, k_col)
    if v.empty:
        means = pd.Series({c: object_means(paired_values(metrics, k, method, metric, [c], k_col), [c]).iloc[0]
                           for c in present})
    else:
        means = object_means(v, present)
    means = means.dropna()
    if means.empty:
        return None
    return str(means.idxmin() if LOWER_IS_BETTER.get(metric, True) else means.idxmax())
