"""actvh.analysis.tables: a results table is never replaced by a smaller one without a word."""

import pandas as pd

from actvh.analysis.tables import replace_table


def _table(policies, methods=("igr", "hull")):
    return pd.DataFrame([{"policy": p, "method": m, "touches": k, "jaccard": 0.5}
                         for p in policies for m in methods for k in (0, 1)])


def test_a_table_losing_groups_is_reported_and_kept(tmp_path):
    path = tmp_path / "metrics.csv"
    assert replace_table(_table(["actvh", "random"]), path, ["policy", "method"]) is None  # no previous table
    assert replace_table(_table(["actvh", "random", "gpis"]), path, ["policy", "method"]) is None  # more rows
    msg = replace_table(_table(["actvh"]), path, ["policy", "method"])
    assert msg.startswith(f"{path}: 4 rows replace 12; 8 rows of 4 (policy/method) are no longer configured")
    assert "gpis/hull" in msg and "random/igr" in msg and "actvh" not in msg.split("left out:")[1].split(".")[0]
    assert len(pd.read_csv(path)) == 4
    assert len(pd.read_csv(tmp_path / "metrics.previous.csv")) == 12


def test_the_same_groups_again_say_nothing(tmp_path):
    path = tmp_path / "metrics.csv"
    replace_table(_table(["actvh"]), path, ["policy", "method"])
    assert replace_table(_table(["actvh"]), path, ["policy", "method"]) is None
    assert not (tmp_path / "metrics.previous.csv").exists()
