"""The study's policy comparison (actvh.comparison): rows, baseline, gap and figure on synthetic metrics."""

import numpy as np
import pandas as pd
import pytest

from actvh.comparison import comparison_markdown, policy_curves, policy_curves_figure, policy_table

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
