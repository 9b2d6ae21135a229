"""Results tables (``results/metrics.csv``, ``results/grasping.csv``) replaced without losing rows silently.

A table rebuilt from fewer inputs than the one it replaces (a policy, method or test run taken out of
the configuration) would drop finished rows without a word. :func:`replace_table` writes the new
table, and when the previous one had rows whose groups are gone it keeps that table beside it
(``<name>.previous.csv``) and returns a message naming the groups, for the console and the log.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import pandas as pd


def replace_table(table: pd.DataFrame, path: str | Path, keys: list[str]) -> str | None:
    """Write ``table`` (CSV) to ``path``; when a previous ``path`` had rows of ``keys`` groups that
    ``table`` lacks, copy it to ``<stem>.previous.csv`` first and return a message saying what was
    left out (None otherwise). ``keys``: the columns naming a group, e.g. ``["policy", "method"]``."""
    path = Path(path)
    message = None
    if path.is_file() and path.stat().st_size > 0:
        try:
            old = pd.read_csv(path, dtype=str, keep_default_na=False)
        except (pd.errors.ParserError, pd.errors.EmptyDataError):
            old = None
        if old is not None and len(old) > 0 and set(keys) <= set(old.columns):
            new_groups = set(map(tuple, table[keys].astype(str).itertuples(index=False))) if len(table) else set()
            old_groups = old[keys].apply(tuple, axis=1)
            gone = old_groups[~old_groups.isin(new_groups)]
            if len(gone):
                keep = path.with_name(f"{path.stem}.previous{path.suffix}")
                keep.write_bytes(path.read_bytes())
                names = sorted({"/".join(g) for g in gone})
                shown = ", ".join(names[:8]) + (f" and {len(names) - 8} more" if len(names) > 8 else "")
                message = (f"{path}: {len(table)} rows replace {len(old)}; {len(gone)} rows of {len(names)} "
                           f"({'/'.join(keys)}) are no longer configured and are left out: {shown}. "
                           f"The previous table is kept as {keep}")
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".csv")
    os.close(fd)
    try:
        table.to_csv(tmp, index=False)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    return message
