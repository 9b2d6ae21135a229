"""The study's policy comparison (actvh.analysis.comparison): rows, baseline, gap and figure on synthetic metrics."""

import numpy as np
import pandas as pd
import pytest

from actvh.analysis.comparison import comparison_markdown, policy_curves, policy_curves_figure, policy_table

#: (policy, Chamfer after 5 touches relative to random): the oracle best, random_free a little better
EFFECT = {"actvh": -1.0, "random": 0.0, "random_free": -0.5, "oracle": -3.0, "gpis": 1.0}


def _metrics(seed=0):
    rng = np.random.default_rng(seed)
    rows = []
    for obj in "abcdef":
        for run in (obj, f"{obj}@y90"):
            for rep in (0, 1):
                base = rng.uniform(9, 13)
                for policy, eff in EFFECT.items():
                    for k in (0, 5):
                        ch = base if k == 0 else base - 2 + eff + rng.normal(0, 0.1)
                        rows.append({"policy": policy, "run": run, "rep": rep, "touches": k, "method": "igr",
                                     "chamfer_mm": ch, "jaccard": 1 - ch / 40, "status": "ok"})
    return pd.DataFrame(rows)


def test_the_table_compares_with_the_stronger_random_and_gives_the_gap():
    t = policy_table(_metrics(), 5, "igr", n_boot=500).set_index("policy")
    assert t.attrs["ref"] == "random_free"
    assert list(t.index) == ["actvh", "random", "random_free", "gpis", "oracle"]  # the comparison's order
    assert (t.objects == 6).all() and (t.pairs == 24).all()  # rotations and repetitions: one object
    assert t.loc["actvh", "d_chamfer"] == pytest.approx(-0.5, abs=0.1)
    assert t.loc["actvh", "d_chamfer_hi"] < 0 and t.loc["actvh", "better_chamfer"] == "6/6"
    assert np.isnan(t.loc["random_free"].get("d_chamfer", np.nan))  # the baseline itself
    # (random_free - actvh) / (random_free - oracle) = 0.5 / 2.5
    assert t.loc["actvh", "gap"] == pytest.approx(0.2, abs=0.05)
    assert t.loc["oracle", "gap"] == pytest.approx(1.0) and t.loc["random_free", "gap"] == pytest.approx(0.0)
    assert t.loc["gpis", "gap"] < 0


def test_the_page_marks_the_oracle_and_leaves_out_absent_methods():
    md = comparison_markdown(_metrics(), 5, methods=("igr", "hull"), n_boot=200)
    assert "oracle (reads the true mesh)" in md and "baseline: random_free" in md
    assert "## igr" in md and "## hull" not in md


def test_curves_average_objects_first_and_the_figure_draws_every_policy():
    m = _metrics()
    m.loc[(m.run == "a@y90") & (m.policy == "actvh"), "chamfer_mm"] += 100.0  # one run of one object
    c = policy_curves(m, "igr").set_index(["policy", "touches"])
    assert (c.objects == 6).all()
    per_run = m[(m.policy == "actvh") & (m.touches == 5)].groupby("run").chamfer_mm.mean()
    per_obj = per_run.groupby(per_run.index.str.split("@").str[0]).mean()
    assert c.loc[("actvh", 5), "chamfer_mm_mean"] == pytest.approx(per_obj.mean())
    fig = policy_curves_figure(m, "igr")
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert len(labels) == len(EFFECT) and any("true mesh" in s for s in labels)
    with pytest.raises(ValueError, match="hull"):
        policy_curves_figure(m, "hull")


def test_settings_are_compared_per_policy_on_the_same_runs_and_per_group():
    from actvh.analysis.comparison import settings_markdown, settings_table

    base = _metrics(0)
    worse_ep = (base.policy == "random") & (base.touches == 5) & (base.run == "a")
    base.loc[worse_ep, "chamfer_mm"] += 10.0  # random's episodes of run a end worse than their k = 0
    better = base.copy()  # a setting that takes 0.7 mm off every Act-VH episode after 5 touches
    sel = (better.policy == "actvh") & (better.touches == 5)
    better.loc[sel, "chamfer_mm"] -= 0.7
    t = settings_table({"default": base, "new": better}, 5, group=lambda run: "ab" if run[0] in "ab" else "rest",
                       n_boot=500)
    assert set(t.group) == {"all", "ab", "rest"} and len(t) == 3 * 2 * 2
    r = t.set_index(["group", "setting", "policy"])
    assert r.loc[("all", "new", "actvh"), "d_base"] == pytest.approx(-0.7)
    assert r.loc[("all", "new", "actvh"), "better_base"] == "6/6"
    assert r.loc[("all", "new", "random"), "d_base"] == pytest.approx(0.0)
    assert r.loc[("all", "default", "random"), "worse"] == 2 and r.loc[("all", "default", "random"), "episodes"] == 24
    assert r.loc[("ab", "default", "random"), "objects"] == 2
    # random minus Act-VH within a setting: +1 mm by construction (+10 mm on one of six objects' runs a)
    d = r.loc[("rest", "default", "random"), "d_first"]
    assert d == pytest.approx(1.0, abs=0.1)
    assert "d_base" not in r.columns or pd.isna(r.loc[("all", "default", "actvh"), "d_base"])
    md = settings_markdown(t)
    assert "minus default" in md and "| all | new | actvh | 6 |" in md
