"""The grasping experiment on a synthetic episode, its table, Fig. 9 and its config block."""

import json
from pathlib import Path

import pandas as pd
import pytest
import trimesh
import yaml

from actvh.grasping.execute import ExecutionSettings
from actvh.grasping.experiment import COLUMNS, DEFAULT_OBJECTS, grasp_episode, trial_seed
from actvh.grasping.figures import PAPER_SUCCESS_5, grasping_figure, plot_grasping, success_summary
from actvh.grasping.planner import PlannerSettings

REPO = Path(__file__).resolve().parents[1]
FAST_PLANNER = {"n_points": 150, "max_evaluated": 40, "cloud_points": 800}


def _box(extents, xy=(0.55, 0.0)):
    m = trimesh.creation.box(extents)
    m.apply_translation([xy[0], xy[1], extents[2] / 2])
    return m


def test_grasp_episode_rows_per_touch_count(tmp_path):
    episode = tmp_path / "episodes" / "actvh" / "box" / "0"
    recon = tmp_path / "reconstructions" / "actvh" / "box" / "0" / "hull"
    episode.mkdir(parents=True)
    recon.mkdir(parents=True)
    _box((0.05, 0.06, 0.10)).export(episode / "object_world.ply")
    _box((0.052, 0.062, 0.10)).export(recon / "k0.ply")  # a slightly fat reconstruction
    (recon / "k3.failed.json").write_text(json.dumps({"reason": "no surface"}))
    out = tmp_path / "trials.csv"
    table = grasp_episode(recon, episode / "object_world.ply", run="box", rep=0, method="hull",
                          touches=[0, 3], planner=FAST_PLANNER, execution={"collision": "hull"}, out_csv=out)
    assert list(table.columns) == COLUMNS
    assert table.touches.tolist() == [0, 3]
    first, failed = table.iloc[0], table.iloc[1]
    assert bool(first.success) and first.reason == "success" and first.quality > 0
    assert first.seconds == pytest.approx(first.seconds_plan + first.seconds_execute)
    assert first.mass_kg == pytest.approx(0.05 * 0.06 * 0.10 * 500, rel=1e-3)
    assert not failed.success and failed.reason == "no_reconstruction"
    assert pd.read_csv(out).shape == table.shape
    with pytest.raises(FileNotFoundError, match="k5"):
        grasp_episode(recon, episode / "object_world.ply", run="box", rep=0, method="hull", touches=[5],
                      planner=FAST_PLANNER, execution={"collision": "hull"})


def _table():
    rows = []
    for method, rate in (("igr", [0.5, 1.0]), ("hull", [0.0, 0.5])):
        for k, r in zip((0, 5), rate):
            for obj in ("a", "b"):
                for rep in range(2):
                    ok = (obj == "a" and rep == 0 and r > 0) or (r == 1.0)
                    rows.append({"object": obj, "method": method, "touches": k, "rep": rep, "success": ok,
                                 "reason": "success" if ok else "not_lifted", "seconds": 2.0})
    return pd.DataFrame(rows)


def test_summary_and_figure(tmp_path):
    table = _table()
    s = success_summary(table).set_index(["method", "touches"])
    assert s.loc[("igr", 5), "success_rate"] == 1.0
    assert s.loc[("hull", 0), "success_rate"] == 0.0
    assert s.loc[("hull", 5), "success_rate"] == 0.25
    assert s.loc[("hull", 0), "reason_not_lifted"] == 4
    plot_grasping(table, tmp_path / "fig9.png", tmp_path / "fig9.pdf")
    assert (tmp_path / "fig9.png").stat().st_size > 10_000 and (tmp_path / "fig9.pdf").is_file()
    with pytest.raises(ValueError, match="empty"):
        success_summary(table.iloc[:0])


def test_figure_shows_zero_rates_paper_values_apart_and_a_legend_outside_the_bars():
    import matplotlib.pyplot as plt

    table = _table()
    table = table[~((table.method == "hull") & (table.object == "b") & (table.touches == 5))]  # no trials
    fig = grasping_figure(table)
    left, right = fig.axes
    # the paper's stars stand in a column of their own, right of the 5-touch points
    from matplotlib.collections import PathCollection

    stars = [c.get_offsets()[0] for c in left.collections if isinstance(c, PathCollection)]
    assert sorted(round(float(y), 3) for _, y in stars) == sorted(PAPER_SUCCESS_5.values())
    assert all(x > 5.5 for x, _ in stars)
    assert "paper" in left.get_xticklabels()[-1].get_text()
    # every bar labelled successes/trials; the missing one says so
    labels = sorted(t.get_text() for t in right.texts)
    assert labels == sorted(["2/2", "2/2", "1/2", "n/a"])  # igr a, igr b, hull a, hull b
    # one legend, above the panels, none inside them
    assert left.get_legend() is None and right.get_legend() is None
    assert [t.get_text() for t in fig.legends[0].get_texts()] == ["IGR", "Hull", "paper (real robot)"]
    plt.close(fig)
    zero = _table()
    zero.loc[zero.method == "hull", "success"] = False
    fig = grasping_figure(zero)
    assert sorted(t.get_text() for t in fig.axes[1].texts).count("0/2") == 2
    plt.close(fig)


def test_equal_rates_stand_side_by_side():
    """IGR and the hull at the same rate (1 of 4 after 0 touches here): both markers visible, not one under
    the other; the touch counts themselves stay the ticks."""
    import matplotlib.pyplot as plt

    table = _table()
    table.loc[(table.method == "hull") & (table.touches == 0), "success"] = \
        table.loc[(table.method == "igr") & (table.touches == 0), "success"].to_numpy()
    fig = grasping_figure(table)
    left = fig.axes[0]
    lines = {c.lines[0].get_color(): c.lines[0] for c in left.containers}
    (xa, ya), (xb, yb) = [(line.get_xdata(), line.get_ydata()) for line in lines.values()]
    assert ya[0] == yb[0] == 0.25
    assert abs(xa[0] - xb[0]) >= 0.25 and abs(xa[0] + xb[0]) / 2 < 1e-9  # apart, centred on 0 touches
    assert [t.get_text() for t in left.get_xticklabels()][:2] == ["0", "5"]
    plt.close(fig)


def test_config_block_matches_the_settings():
    schema = yaml.safe_load((REPO / "workflow/schemas/config.schema.yaml").read_text())
    block = schema["properties"]["grasping"]
    assert block["additionalProperties"] is False
    for key, cls in (("planner", PlannerSettings), ("execution", ExecutionSettings)):
        props = block["properties"][key]["properties"]
        defaults = cls()
        for name, entry in props.items():
            assert name in cls.__dataclass_fields__, f"grasping.{key}.{name} is not a setting"
            assert "description" in entry and "default" in entry
            value = getattr(defaults, name)
            assert (list(value) if isinstance(value, tuple) else value) == entry["default"], f"grasping.{key}.{name}"
    config = yaml.safe_load((REPO / "config/config.yaml").read_text())
    assert set(config["grasping"]["objects"]) == set(DEFAULT_OBJECTS)
    assert set(DEFAULT_OBJECTS) <= set(config["test_objects"])
    assert trial_seed("a", 0, "igr", 5) == trial_seed("a", 0, "igr", 5) != trial_seed("a", 0, "igr", 3)
