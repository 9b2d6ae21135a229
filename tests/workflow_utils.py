"""Run the workflow from tests: snakemake in a temporary working directory on a tiny config."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[1]
SNAKEMAKE = [sys.executable, "-m", "snakemake"]


def write_config(workdir: Path, config: dict) -> Path:
    path = workdir / "config.yaml"
    path.write_text(yaml.safe_dump(config, sort_keys=False))
    return path


def run_snakemake(workdir: Path, config: dict, *args: str, timeout: float = 900) -> subprocess.CompletedProcess:
    """``snakemake -s <repo>/Snakefile --directory workdir --configfile workdir/config.yaml ARGS``."""
    cfg = write_config(workdir, config)
    cmd = [*SNAKEMAKE, "-s", str(REPO / "Snakefile"), "--directory", str(workdir),
           "--configfile", str(cfg), "--cores", "2", *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, cwd=workdir)


def planned_jobs(output: str) -> dict[str, int]:
    """Jobs per rule from the 'Job stats' table that ``snakemake -n`` prints (empty: nothing to do)."""
    counts: dict[str, int] = {}
    lines = output.splitlines()
    for i, line in enumerate(lines):
        if line.strip().startswith("job") and "count" in line:
            for row in lines[i + 2:]:
                parts = row.split()
                if len(parts) != 2 or not parts[1].isdigit():
                    break
                if parts[0] != "total":
                    counts[parts[0]] = int(parts[1])
            break
    return counts


def fake_finished_run(workdir: Path, config: dict) -> None:
    """Make ``workdir`` look like a finished run of ``config`` without running a job: every output
    the DAG plans is created empty (the trained model as a whole, empty torch file: the workflow checks
    ``results/igr/model.pt`` while planning), then ``snakemake --touch --forceall`` records each job's
    provenance (params, inputs, code) in ``.snakemake/metadata`` as a real run would. Dry runs with
    another config then show which jobs Snakemake's rerun triggers replan."""
    res = run_snakemake(workdir, config, "--summary", timeout=900)
    assert res.returncode == 0, (res.stdout + res.stderr)[-3000:]
    rows = [line.split("\t") for line in res.stdout.splitlines()]
    files = [r[0] for r in rows if len(r) > 4 and r[0].startswith("results/")]
    assert files, res.stdout[-2000:]
    for f in files:
        p = workdir / f
        p.parent.mkdir(parents=True, exist_ok=True)
        p.touch()
    model = workdir / "results" / "igr" / "model.pt"
    if model.exists():
        import torch

        torch.save({}, model)
    res = run_snakemake(workdir, config, "--touch", "--forceall", timeout=900)
    assert res.returncode == 0, (res.stdout + res.stderr)[-3000:]
