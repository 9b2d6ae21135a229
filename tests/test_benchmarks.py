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
