"""Paired comparisons of two policies (or two settings) on the same episodes.

The study's question "is Act-VH better than random?" is answered per (test run, repetition): the
two episodes share the object, the camera cloud and the seed of the repetition, so their metrics
are paired. :func:`paired_comparison` gives the mean difference with a percentile bootstrap 95 %
interval, the Wilcoxon signed-rank p-value (two-sided) and the number of wins.
"""

from __future__ import annotations

import numpy as np
import pandas as pd


def paired_comparison(a: np.ndarray, b: np.ndarray, lower_is_better: bool = True, n_boot: int = 10000,
                      seed: int = 0) -> dict:
    """Compare paired samples ``a`` and ``b`` (n,) (e.g. Act-VH's and random's Chamfer per pair).

    Returns ``{"n", "mean_diff", "ci_low", "ci_high", "median_diff", "p_wilcoxon", "wins", "ties"}``:
    ``diff = a - b``; the 95 % interval is the percentile bootstrap of the mean (``n_boot`` resamples,
    ``seed``); ``wins`` counts pairs where ``a`` is better (lower when ``lower_is_better``, else higher);
    the p-value is scipy's two-sided Wilcoxon signed-rank test (NaN with fewer than 2 non-zero diffs).
    Pairs with a NaN on either side are left out (``n`` counts the rest).
    """
    from scipy import stats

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
    j = a.join(b, lsuffix="_a", rsuffix="_b", how="inner").dropna()
    j["chamfer_diff"] = j["chamfer_mm_a"] - j["chamfer_mm_b"]
    j["jaccard_diff"] = j["jaccard_a"] - j["jaccard_b"]
    j["win"] = j["chamfer_diff"] < 0
    g = j.groupby(level="run")
    out = g[["chamfer_mm_a", "chamfer_mm_b", "chamfer_diff", "jaccard_a", "jaccard_b", "jaccard_diff"]].mean()
    out["wins"] = g["win"].sum().astype(int)
    out["pairs"] = g.size()
    return out
