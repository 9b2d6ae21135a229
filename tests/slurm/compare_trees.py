"""Compare the results/ of two runs of the workflow (a local one and a SLURM one) file by file.

    python tests/slurm/compare_trees.py RUN_A RUN_B     # prints the counts and every difference

Every file under ``results/`` except ``results/logs/`` and ``results/benchmarks/`` (times and memory of
each job) and ``results/memo/`` (work shared between jobs, kept to be read again: actvh.pipeline.memo) is
compared. Bytes first; a file whose bytes differ is compared again after leaving out what
is a measured time or a date and so differs between any two runs:

* CSV: columns named ``seconds``, ``seconds_*``, ``*_seconds``, ``*_seconds_*``, ``elapsed*`` or ``*_s``;
* JSON and PyTorch checkpoints (``.pt``): keys of the same names, at any depth, and ``commit``;
* NPZ: the zip entries' dates (the arrays are compared);
* PDF: ``/CreationDate``.

Anything else must be byte-identical.
"""

from __future__ import annotations

import io
import json
import re
import sys
from pathlib import Path

import numpy as np
import pandas as pd

SKIPPED = ("results/logs/", "results/benchmarks/", "results/memo/")
TIMING = re.compile(r"^(seconds|elapsed.*|.*_seconds|seconds_.*|.*_seconds_.*|.*_s)$")
#: JSON keys that name the code's commit: two runs of the same files may come from two commits
#: (a finished run is reused while the workflow and library files are unchanged; test_slurm.py)
PROVENANCE_KEYS = ("commit",)


def result_files(run: Path) -> set[str]:
    """Paths (relative to ``run``) of the compared files of a run directory."""
    out = set()
    for path in (run / "results").rglob("*"):
        rel = path.relative_to(run).as_posix()
        if path.is_file() and not rel.startswith(SKIPPED):
            out.add(rel)
    return out


def _drop_timing(value):
    if isinstance(value, dict):
        return {k: _drop_timing(v) for k, v in value.items()
                if not (isinstance(k, str) and (TIMING.match(k) or k in PROVENANCE_KEYS))}
    if isinstance(value, (list, tuple)):
        return type(value)(_drop_timing(v) for v in value)
    return value


def _equal(a, b) -> bool:
    """Exact equality of nested dicts/lists of numbers, strings, arrays and tensors."""
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_equal(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(_equal(x, y) for x, y in zip(a, b))
    if type(a).__module__.startswith("torch"):
        import torch

        return isinstance(b, torch.Tensor) and a.dtype == b.dtype and torch.equal(a, b)
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return np.array_equal(np.asarray(a), np.asarray(b), equal_nan=np.asarray(a).dtype.kind in "fc")
    if isinstance(a, float) and isinstance(b, float) and np.isnan(a) and np.isnan(b):
        return True
    return type(a) is type(b) and a == b


def equal_without_timing(path_a: Path, path_b: Path) -> bool:
    """Whether two files hold the same content once times and dates are left out (module docstring)."""
    suffix = path_a.suffix
    if suffix == ".csv":
        a, b = pd.read_csv(path_a), pd.read_csv(path_b)
        a, b = (t.drop(columns=[c for c in t.columns if TIMING.match(c)]) for t in (a, b))
        return list(a.columns) == list(b.columns) and a.equals(b)
    if suffix == ".json":
        return _equal(_drop_timing(json.loads(path_a.read_text())), _drop_timing(json.loads(path_b.read_text())))
    if suffix == ".npz":
        with np.load(path_a, allow_pickle=False) as a, np.load(path_b, allow_pickle=False) as b:
            return sorted(a.files) == sorted(b.files) and all(_equal(a[k], b[k]) for k in a.files)
    if suffix == ".pt":
        import torch

        load = lambda p: torch.load(io.BytesIO(p.read_bytes()), map_location="cpu", weights_only=False)  # noqa: E731
        return _equal(_drop_timing(load(path_a)), _drop_timing(load(path_b)))
    if suffix == ".pdf":
        strip = lambda p: re.sub(rb"/CreationDate \([^)]*\)", b"", p.read_bytes())  # noqa: E731
        return strip(path_a) == strip(path_b)
    return False


def compare_trees(run_a: str | Path, run_b: str | Path) -> dict[str, list[str]]:
    """``identical`` (bytes), ``equal_without_timing``, ``different``, ``only_a``, ``only_b``: sorted paths."""
    run_a, run_b = Path(run_a), Path(run_b)
    files_a, files_b = result_files(run_a), result_files(run_b)
    out = {"identical": [], "equal_without_timing": [], "different": [],
           "only_a": sorted(files_a - files_b), "only_b": sorted(files_b - files_a)}
    for rel in sorted(files_a & files_b):
        a, b = run_a / rel, run_b / rel
        if a.read_bytes() == b.read_bytes():
            out["identical"].append(rel)
        elif equal_without_timing(a, b):
            out["equal_without_timing"].append(rel)
        else:
            out["different"].append(rel)
    return out


def main(argv: list[str]) -> int:
    result = compare_trees(argv[0], argv[1])
    for key, paths in result.items():
        print(f"{key}: {len(paths)}")
        if key != "identical":
            for p in paths:
                print(f"  {p}")
    return 0 if not (result["different"] or result["only_a"] or result["only_b"]) else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
