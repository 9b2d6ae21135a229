"""A job's uncaught error: the traceback goes to its log, one line with the reason to the console."""

import subprocess
import sys

from workflow_utils import REPO


def test_an_uncaught_error_prints_its_reason_on_the_console_and_the_traceback_in_the_log(tmp_path):
    log = tmp_path / "job.log"
    code = ("from actvh.pipeline.logs import setup_logging\n"
            f"setup_logging({str(log)!r})\n"
            "raise ValueError('object box: too big\\nsecond line')\n")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO, timeout=120)
    assert res.returncode != 0
    assert res.stderr.strip() == f"ERROR ValueError: object box: too big (full traceback: {log})"
    text = log.read_text()
    assert "Traceback (most recent call last)" in text and "second line" in text
