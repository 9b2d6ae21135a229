"""Logging set-up shared by the workflow scripts: progress goes to the rule's log file."""

from __future__ import annotations

import logging
import sys
from pathlib import Path


def setup_logging(log_file: str | Path | None, name: str = "actvh") -> logging.Logger:
    """Send the ``actvh`` loggers (and uncaught exceptions) to ``log_file``, line-buffered."""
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
    else:
        handler = logging.StreamHandler(sys.stderr)
        handler.setFormatter(fmt)
        root.addHandler(handler)
    return root
