"""Every script in benchmarks/ starts and prints its usage (``--help``): a renamed import or a broken
argument parser shows here, not the next time someone reruns a measurement by hand."""

import contextlib
import io
import runpy
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SCRIPTS = sorted((REPO / "benchmarks").glob("*.py"))


def test_the_benchmarks_are_there():
    assert len(SCRIPTS) >= 10 and (REPO / "benchmarks" / "bench_run.py") in SCRIPTS


@pytest.mark.parametrize("script", SCRIPTS, ids=lambda p: p.name)
def test_each_benchmark_prints_its_usage(script, monkeypatch):
    monkeypatch.setattr(sys, "argv", [str(script), "--help"])
    monkeypatch.setattr(sys, "path", list(sys.path))  # the scripts put the checkout first
    out = io.StringIO()
    with contextlib.redirect_stdout(out), pytest.raises(SystemExit) as done:
        runpy.run_path(str(script), run_name="__main__")
    assert done.value.code == 0, f"{script.name} --help exited {done.value.code}"
    assert "usage:" in out.getvalue()


def test_the_touch_harm_mismatch_measures_contacts_off_the_surface_and_paths_inside():
    import numpy as np
    import trimesh

    mismatch_m = runpy.run_path(str(REPO / "benchmarks" / "touch_harm.py"))["mismatch_m"]
    box = trimesh.creation.box(extents=(0.1, 0.1, 0.1))  # faces at +-0.05 m
    contact, depth = mismatch_m(box, np.array([[0.05, 0.0, 0.0], [0.0, 0.0, 0.07]]), np.zeros((0, 2, 3)))
    assert contact == pytest.approx(0.02) and depth == 0.0
    path = np.array([[[0.2, 0.0, 0.0], [0.03, 0.0, 0.0]]])  # ends 2 cm inside the +x face
    assert mismatch_m(box, np.zeros((0, 3)), path)[1] == pytest.approx(0.02, abs=1e-3)
    assert mismatch_m(box, np.zeros((0, 3)), np.zeros((0, 2, 3))) == (0.0, 0.0)


def test_the_object_motion_summary_counts_hits_misses_and_false_alarms():
    import pandas as pd

    summary = runpy.run_path(str(REPO / "benchmarks" / "object_motion.py"))["summary"]
    rows = pd.DataFrame({"policy": ["actvh"] * 4, "run": ["a", "a", "b", "b@y90"],
                         "true_shift_mm": [5.0, 3.0, 0.5, 0.1], "moved": [True, False, True, False],
                         "estimate_error_mm": [1.0, 2.0, 3.0, 4.0]})
    s = summary(rows, 2.0).iloc[0]
    assert (s["seen (hits)"], s["missed"], s["false alarms"]) == (1, 1, 1)
    assert s["moved > thr"] == "2 (50 %)" and s["objects"] == 2 and s["push max mm"] == 5.0


def test_the_push_detection_reads_the_attempts_and_rates_each_group(tmp_path):
    import pandas as pd

    script = runpy.run_path(str(REPO / "benchmarks" / "push_detection.py"))
    folder = tmp_path / "episodes" / "actvh" / "own_cup" / "0"
    folder.mkdir(parents=True)
    row = {"k": 0, "attempt": 0, "target_x_m": 0.5, "target_y_m": 0.0, "target_z_m": 0.05, "approach_x": 1.0,
           "approach_y": 0.0, "approach_z": 0.0}
    pd.DataFrame([row, {**row, "attempt": -1, "target_x_m": float("nan")}]).to_csv(folder / "touches.csv", index=False)
    todo = script["attempts"](tmp_path, ["actvh"])
    assert len(todo) == 1 and todo.iloc[0].run == "own_cup" and todo.iloc[0].target == (0.5, 0.0, 0.05)
    assert script["attempts"](tmp_path, ["gpis"]).empty
    t = pd.DataFrame({"outcome": ["contact"] * 5 + ["no_contact"], "touched": ["object"] * 5 + [""],
                      "free": [True, True, True, False, False, True], "object_shift_mm": [5.0, 3.0, 0.5, 0, 0, 9.0],
                      "alarm_rise_s": [0.06, 0.01, 0.03, 0.01, 0.02, float("nan")]})
    rates = script["flag_rates"](t, 2.0, [0.02]).iloc[0]
    assert (rates["free, pushed"], rates["free, not pushed"], rates["welded"]) == (0.5, 1.0, 0.5)


@pytest.fixture(scope="module")
def speed():
    return runpy.run_path(str(REPO / "benchmarks" / "speed.py"))


def test_each_part_of_the_timing_script_prints_its_usage(speed):
    ap, parts = speed["parser"]()
    assert set(parts) == set(speed["PARTS"]) and len(parts) == 9
    for name in parts:
        out = io.StringIO()
        with contextlib.redirect_stdout(out), pytest.raises(SystemExit) as done:
            ap.parse_args([name, "--help"])
        assert done.value.code == 0 and f" {name} [-h]" in out.getvalue() and "--csv CSV" in out.getvalue(), name


def test_the_timing_harness_drops_the_warm_up_round_and_gives_ratios_to_the_first(speed):
    calls = {"a": iter([9.0, 2.0, 4.0]), "b": iter([9.0, 1.0, 1.0])}
    order = []

    def timed(name):
        def fn():
            order.append(name)
            return next(calls[name])
        return fn

    times = speed["interleaved"]({"a": timed("a"), "b": timed("b")}, rounds=2)
    assert order == ["a", "b"] * 3 and times == {"a": [2.0, 4.0], "b": [1.0, 1.0]}
    table = speed["medians_table"](times, "s").set_index("variant")
    assert table.loc["a", "median_s"] == 3.0 and table.loc["b", "first / this"] == 3.0
    assert table.loc["a", "first / this"] == 1.0 and table.loc["b", "rounds"] == 2


def test_the_step_part_times_the_reference_and_ours_and_writes_its_rows(speed, tmp_path, capsys):
    import pandas as pd

    csv = tmp_path / "step.csv"
    speed["main"](["step", "--size", "default", "--points", "64", "--rounds", "1", "--steps", "1",
                   "--variants", "plain,ours fp32 man", "--csv", str(csv)])
    out = capsys.readouterr().out
    assert out.startswith("# CPU: ") and "flags: " in out
    table = pd.read_csv(csv)
    assert list(table.variant) == ["reference", "plain", "ours fp32 man"]
    assert (table.median_ms > 0).all() and table["first / this"].iloc[0] == 1.0
