import numpy as np
import pandas as pd
import pytest

from actvh.stats import paired_comparison, paired_table, per_run_table


def test_a_consistent_improvement_is_significant_and_counted():
    rng = np.random.default_rng(0)
    b = rng.uniform(8, 14, 51)
    a = b - 1.0 - rng.normal(0, 0.3, 51)  # a is about 1 mm lower in every pair
    r = paired_comparison(a, b)
    assert r["n"] == 51 and r["wins"] >= 49
    assert r["mean_diff"] == pytest.approx(np.mean(a - b))
    assert r["ci_low"] < r["mean_diff"] < r["ci_high"] < 0
    assert r["p_wilcoxon"] < 1e-6


def test_no_difference_gives_an_interval_around_zero_and_a_large_p():
    rng = np.random.default_rng(1)
    b = rng.uniform(8, 14, 51)
    a = b + rng.normal(0, 1.0, 51)
    r = paired_comparison(a, b)
    assert r["ci_low"] < 0 < r["ci_high"] and r["p_wilcoxon"] > 0.05


def test_higher_is_better_counts_the_other_way_and_nan_pairs_are_left_out():
    a = np.array([0.7, 0.8, np.nan, 0.6])
    b = np.array([0.6, 0.7, 0.5, 0.65])
    r = paired_comparison(a, b, lower_is_better=False)
    assert r["n"] == 3 and r["wins"] == 2
    with pytest.raises(ValueError, match="paired"):
        paired_comparison(a, b[:2])


def _metrics():
    rows = []
    for run in ("a", "b"):
        for rep in (0, 1, 2):
            for policy, ch in (("actvh", 9.0), ("random", 10.0)):
                rows.append({"policy": policy, "run": run, "rep": rep, "touches": 5, "method": "igr",
                             "chamfer_mm": ch + rep * 0.1, "jaccard": 0.8 - ch / 100, "status": "ok"})
    rows[0]["status"] = "failed"  # actvh/a/0: its pair is left out
    return pd.DataFrame(rows)


def test_paired_table_pairs_by_run_and_repetition_and_drops_failed_rows():
    t = paired_table(_metrics(), "actvh", "random", 5, ["igr"], k_col="touches")
    ch = t[t.metric == "chamfer_mm"].iloc[0]
    assert ch.n == 5 and ch.wins == 5 and ch.mean_diff == pytest.approx(-1.0)
    per = per_run_table(_metrics(), "actvh", "random", 5, "igr", k_col="touches")
    assert list(per.pairs) == [2, 3] and list(per.wins) == [2, 3]
