"""Logging set-up shared by the workflow scripts: progress goes to the rule's log file."""

from __future__ import annotations

import logging
import sys
import traceback
from pathlib import Path


def setup_logging(log_file: str | Path | None, name: str = "actvh") -> logging.Logger:
    """Send the ``actvh`` loggers (and uncaught exceptions) to ``log_file``, line-buffered.

    An uncaught exception also prints one line on the console (the process's original stderr):
    its type, its message's first line and the log file, so that a failed job says why without
    opening its log; the full traceback stays in the log.
    """
    root = logging.getLogger(name)
    root.setLevel(logging.INFO)
    root.handlers.clear()
    fmt = logging.Formatter("%(asctime)s %(levelname)s %(name)s: %(message)s")
    if log_file:
        Path(log_file).parent.mkdir(parents=True, exist_ok=True)
        handler = logging.FileHandler(log_file, mode="w")
        handler.setFormatter(fmt)
        root.addHandler(handler)
        stream = open(log_file, "a", buffering=1)
        sys.stderr = stream  # warnings and tracebacks of the job land in its log too
        sys.excepthook = _console_reason_hook(str(log_file))
    else:
        handler = logging.StreamHandler(sys.stderr)
        handler.setFormatter(fmt)
        root.addHandler(handler)
    return root


def failure_line(exc: BaseException, log_file: str | None = None) -> str:
    """``ERROR <Type>: <first line of the message> (full traceback: <log_file>)``."""
    text = str(exc).strip().splitlines()
    where = f" (full traceback: {log_file})" if log_file else ""
    return f"ERROR {type(exc).__name__}: {text[0] if text else 'no message'}{where}"


def _console_reason_hook(log_file: str):
    def hook(exc_type, exc, tb):
        traceback.print_exception(exc_type, exc, tb, file=sys.stderr)  # the log
        try:
            sys.stderr.flush()
        except (OSError, ValueError):
            pass
        console = sys.__stderr__
        if console is not None:
            console.write(failure_line(exc, log_file) + "\n")
            console.flush()
    return hook
