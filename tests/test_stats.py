import numpy as np
import pandas as pd
import pytest

from actvh.analysis.stats import (clustered_comparison, clustered_table, gap_share, object_of, paired_comparison,
                         paired_table, per_run_table, stronger_random)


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


# --------------------------------------------------------------------------- clustered by object
OBJECTS = {"a": -2.0, "b": -1.0, "c": 0.5, "d": -0.5, "e": -3.0, "f": 0.0}
"""Object -> the effect of ``actvh`` against ``random`` (mm), the same in every repetition."""


def _study(effects=OBJECTS, reps=3, rotations=("r0",), extra=None):
    """Synthetic metrics: every (object@rotation, rep) has random, actvh (random + effect, so the reps
    of an object are perfectly correlated in their difference), random_free (random + 0.4), oracle
    (random - 4) at k = 0 (all alike) and k = 5."""
    rng = np.random.default_rng(0)
    rows = []
    for i, (obj, effect) in enumerate(effects.items()):
        for rot in rotations:
            run = obj if rot == "r0" else f"{obj}@{rot}"
            for rep in range(reps):
                base = 10.0 + i + rng.normal(0, 0.5)
                for k in (0, 5):
                    for policy, ch in (("random", base), ("actvh", base + effect), ("random_free", base + 0.4),
                                       ("oracle", base - 4.0), *((extra or {}).get(obj, ()))):
                        rows.append({"policy": policy, "run": run, "rep": rep, "touches": k, "method": "igr",
                                     "chamfer_mm": ch if k else base, "jaccard": 1 - (ch if k else base) / 30,
                                     "status": "ok"})
    return pd.DataFrame(rows)


def test_object_of_is_the_part_before_the_rotation():
    assert object_of("021_bleach_cleanser@y90") == "021_bleach_cleanser"
    assert object_of("014_lemon@r0") == "014_lemon" and object_of("065-h_cups") == "065-h_cups"


def test_the_object_level_mean_is_the_mean_of_per_object_means():
    m = _study()
    m = m[~((m.run == "a") & (m.rep == 2))]  # object a has 2 pairs, the others 3: pairs weigh unequally
    t = clustered_table(m, "actvh", "random", 5, ["igr"]).set_index("metric")
    ch = t.loc["chamfer_mm"]
    assert ch.n_objects == 6 and ch.n_pairs == 17
    assert ch.mean_diff == pytest.approx(np.mean(list(OBJECTS.values())))
    assert ch.objects_better == 4 and ch.objects_ties == 1
    k5 = m[m.touches == 5]
    per_object = k5.assign(object=k5.run).groupby(["policy", "object"]).chamfer_mm.mean()
    assert ch.mean_a == pytest.approx(per_object["actvh"].mean())
    assert ch.mean_b == pytest.approx(per_object["random"].mean())
    pair = paired_table(m, "actvh", "random", 5, ["igr"], k_col="touches").set_index("metric").loc["chamfer_mm"]
    assert ch.pair_mean_diff == pytest.approx(pair.mean_diff) and ch.pair_p_wilcoxon == pytest.approx(pair.p_wilcoxon)
    assert ch.pair_mean_diff != pytest.approx(ch.mean_diff)
    assert t.loc["jaccard"].objects_better == 4  # higher Jaccard is better


def test_perfectly_correlated_repetitions_widen_the_interval_and_do_not_count_as_objects():
    m = _study()
    ch = clustered_table(m, "actvh", "random", 5, ["igr"]).set_index("metric").loc["chamfer_mm"]
    assert ch.ci_low < ch.mean_diff < ch.ci_high
    assert ch.ci_high - ch.ci_low > ch.pair_ci_high - ch.pair_ci_low
    assert ch.p_wilcoxon > ch.pair_p_wilcoxon  # 6 objects (5 non-zero), not 18 pairs
    # twice the repetitions, and every object also seen rotated: still 6 objects, the same object means
    more = clustered_table(_study(reps=6, rotations=("r0", "y90")), "actvh", "random", 5, ["igr"])
    more = more.set_index("metric").loc["chamfer_mm"]
    assert more.n_objects == 6 and more.n_pairs == 72
    assert more.mean_diff == pytest.approx(ch.mean_diff) and more.p_wilcoxon == pytest.approx(ch.p_wilcoxon)


def test_clustered_comparison_on_arrays_leaves_nan_pairs_out_and_checks_shapes():
    a = np.array([1.0, 2.0, np.nan, 4.0, 6.0])
    b = np.array([2.0, 2.0, 0.0, 5.0, 5.0])
    r = clustered_comparison(a, b, ["x", "x", "y", "y", "z"])
    assert r["n_pairs"] == 4 and r["n_objects"] == 3
    assert r["mean_diff"] == pytest.approx((-0.5 - 1.0 + 1.0) / 3) and r["objects_better"] == 2
    assert np.isnan(clustered_comparison(a[:2], b[:2], ["x", "x"])["p_wilcoxon"])  # one object
    with pytest.raises(ValueError, match="paired"):
        clustered_comparison(a, b, ["x"])


def test_gap_share_is_the_ratio_of_object_means_over_common_pairs():
    m = _study()
    m = m[~((m.policy == "oracle") & (m.run == "f") & (m.rep == 0))]  # pair (f, 0) no longer counts
    g = gap_share(m, "actvh", "random", "oracle", 5)
    k5 = m[(m.touches == 5) & ~((m.run == "f") & (m.rep == 0))]
    means = k5.groupby(["policy", "run"]).chamfer_mm.mean().groupby(level="policy").mean()
    assert g["share"] == pytest.approx((means["random"] - means["actvh"]) / (means["random"] - means["oracle"]))
    assert g["share"] == pytest.approx(-np.mean(list(OBJECTS.values())) / 4.0)  # effect / the 4 mm gap
    assert g["n_objects"] == 6 and g["n_pairs"] == 17 and g["gap_flips"] == 0
    assert g["ci_low"] < g["share"] < g["ci_high"]
    assert gap_share(m, "oracle", "random", "oracle", 5)["share"] == pytest.approx(1.0)
    # an oracle no better than random on average: the gap's interval reaches 0, the share's is NaN
    offset = {"a": -1.0, "b": 1.0, "c": -1.0, "d": 1.0, "e": -0.5, "f": 0.6}  # oracle - random per object
    flat = _study().assign(chamfer_mm=lambda d: np.where(d.policy == "oracle", d.chamfer_mm + 4.0
                                                         + d.run.map(offset), d.chamfer_mm))
    g = gap_share(flat, "actvh", "random", "oracle", 5)
    assert g["gap_flips"] > 0.025 and np.isnan(g["ci_low"]) and np.isnan(g["ci_high"])
    assert np.isnan(gap_share(m, "actvh", "random", "nobody", 5)["share"])


def test_stronger_random_picks_the_lower_chamfer_baseline():
    m = _study()
    assert stronger_random(m, 5) == "random"  # random_free is 0.4 mm worse everywhere
    better_free = m.assign(chamfer_mm=lambda d: np.where(d.policy == "random_free", d.chamfer_mm - 0.8,
                                                         d.chamfer_mm))
    assert stronger_random(better_free, 5) == "random_free"
    assert stronger_random(m[m.policy != "random_free"], 5) == "random"
    assert stronger_random(m[~m.policy.isin(["random", "random_free"])], 5) is None


def test_compare_paper_leads_with_objects_and_says_which_policies_are_missing(tmp_path, capsys):
    import runpy
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    _study().assign(object=lambda d: d.run, reason="").to_csv(tmp_path / "metrics.csv", index=False)
    main = runpy.run_path(str(root / "benchmarks" / "compare_paper.py"))["main"]
    main(["--results", str(tmp_path)])
    out = capsys.readouterr().out
    assert "No rows of actvh_paper, gpis in metrics.csv: the stronger random baseline is random." in out
    assert out.index("igr, per object (6 objects") < out.index("Mean over runs and repetitions")
    assert "oracle (reads the true mesh)" in out and "gap closed" in out
    _study().query("policy in ['actvh', 'random']").to_csv(tmp_path / "metrics.csv", index=False)
    main(["--results", str(tmp_path)])
    out = capsys.readouterr().out
    assert "no share of the random-to-oracle gap" in out and "gap closed" not in out
