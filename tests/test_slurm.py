"""profiles/slurm on a real SLURM: the quick study (config/config.yaml + config/quick.yaml) through the executor,
compared with a local run.

Not part of the default run (marker ``slurm``). As root, on a machine where apt works:

    nice -n 5 .venv/bin/python -m pytest -m slurm -rA
    ACTVH_SLURM_ACCOUNTING=1 nice -n 5 .venv/bin/python -m pytest -m slurm -rA   # with accounting

The cluster is started with tests/slurm/local_cluster.sh when none answers (or when the running one's
accounting mode is not the one asked for). Without accounting no account is given (none exists); with
accounting the jobs are submitted with ``--default-resources slurm_account=actvh``, the account that
local_cluster.sh creates, which the executor checks with sacctmgr.

``ACTVH_SLURM_TEST_DIR=DIR`` keeps the runs in ``DIR/local`` and ``DIR/slurm-<mode>``; a run of that
folder that finished with the same workflow and library files (its ``finished.json``: a SHA-256 over
Snakefile, workflow/, actvh/, config/, profiles/ and environment.txt as they are on disk, so commits of
the tests or the README keep it) is reused rather than run again, so the checks can be repeated, and
the local run shared by both modes. ``ACTVH_SLURM_TIMEOUT_S`` (default
3600) limits each workflow run; a run past it is killed with its whole process group.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
import yaml

sys.path.insert(0, str(Path(__file__).parent / "slurm"))
from compare_trees import compare_trees  # noqa: E402

pytestmark = pytest.mark.slurm

REPO = Path(__file__).resolve().parents[1]
CLUSTER = REPO / "tests" / "slurm" / "local_cluster.sh"
ACCOUNTING = os.environ.get("ACTVH_SLURM_ACCOUNTING", "") not in ("", "0")
MODE = "accounting" if ACCOUNTING else "noaccounting"
ACCOUNT = "actvh"
SNAKEMAKE = [sys.executable, "-m", "snakemake", "-s", str(REPO / "Snakefile")]
RUN_TIMEOUT_S = float(os.environ.get("ACTVH_SLURM_TIMEOUT_S", 3600))  # per workflow run


CODE_PATHS = ["Snakefile", "workflow", "actvh", "config", "profiles", "environment.txt"]


def _commit() -> str:
    return subprocess.run(["git", "-C", str(REPO), "rev-parse", "HEAD"], capture_output=True, text=True,
                          check=True).stdout.strip()


def _code_sha256() -> str:
    """SHA-256 over the paths and contents of the files a run depends on (tracked or not, not ignored)."""
    files = subprocess.run(["git", "-C", str(REPO), "ls-files", "-co", "--exclude-standard", "--"] + CODE_PATHS,
                           capture_output=True, text=True, check=True).stdout.split("\n")
    h = hashlib.sha256()
    for f in sorted(f for f in files if f and (REPO / f).is_file()):
        h.update(f.encode() + b"\0" + hashlib.sha256((REPO / f).read_bytes()).digest())
    return h.hexdigest()


def _cluster_mode() -> str | None:
    """'accounting', 'noaccounting', or None when no SLURM controller answers."""
    try:
        res = subprocess.run(["scontrol", "show", "config"], capture_output=True, text=True, timeout=30)
    except (FileNotFoundError, subprocess.TimeoutExpired):
        return None
    if res.returncode != 0:
        return None
    return "noaccounting" if re.search(r"AccountingStorageType\s*=\s*accounting_storage/none", res.stdout) \
        else "accounting"


@pytest.fixture(scope="module")
def cluster():
    if _cluster_mode() != MODE:
        if os.geteuid() != 0:
            pytest.skip("no SLURM cluster in the asked mode, and starting one needs root")
        subprocess.run(["bash", str(CLUSTER), "start"] + (["--accounting"] if ACCOUNTING else []), check=True,
                       timeout=900)
    assert _cluster_mode() == MODE
    return MODE


def _run(cmd: list[str], workdir: Path, log_name: str) -> tuple[int, str, float]:
    """Run ``cmd`` in its own process group (killed whole on timeout); (returncode, output, wall s)."""
    workdir.mkdir(parents=True, exist_ok=True)
    log = workdir / log_name
    t0 = time.monotonic()
    with open(log, "w") as out:
        proc = subprocess.Popen(cmd, cwd=workdir, stdout=out, stderr=subprocess.STDOUT, start_new_session=True)
        try:
            rc = proc.wait(timeout=RUN_TIMEOUT_S)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
            rc = -9
    return rc, log.read_text(), time.monotonic() - t0


def _finished_run(base: Path, name: str, cmd: list[str], extra: dict) -> dict:
    """Run the workflow into ``base/name`` unless a finished run of the same code is there; its record."""
    run = base / name
    marker = run / "finished.json"
    if marker.is_file():
        record = json.loads(marker.read_text())
        if record.get("code_sha256") == _code_sha256() and record["command"] == cmd:
            return record
    if run.exists():
        shutil.rmtree(run)
    rc, output, wall = _run(cmd + ["--directory", str(run)], run, "snakemake.out")
    assert rc == 0, f"{name}: snakemake exited {rc} after {wall:.0f} s:\n{output[-4000:]}"
    record = {"commit": _commit(), "code_sha256": _code_sha256(), "command": cmd, "wall_s": round(wall, 1),
              "dir": str(run), **extra}
    marker.write_text(json.dumps(record, indent=1))
    return record


@pytest.fixture(scope="module")
def runs(cluster, tmp_path_factory):
    base = Path(os.environ["ACTVH_SLURM_TEST_DIR"]) if os.environ.get("ACTVH_SLURM_TEST_DIR") \
        else tmp_path_factory.mktemp("slurm")
    base.mkdir(parents=True, exist_ok=True)
    quick = ["--configfile", str(REPO / "config" / "config.yaml"), str(REPO / "config" / "quick.yaml")]
    local = _finished_run(base, "local", SNAKEMAKE + ["--cores", "2"] + quick, {})
    slurm_cmd = SNAKEMAKE + ["--profile", str(REPO / "profiles" / "slurm")] + quick
    if ACCOUNTING:
        slurm_cmd += ["--default-resources", f"slurm_account={ACCOUNT}"]
    slurm = _finished_run(base, f"slurm-{MODE}", slurm_cmd, {"mode": MODE})
    print(f"\nconfig/config.yaml + quick.yaml: local {local['wall_s']} s, SLURM ({MODE}) {slurm['wall_s']} s, "
          f"commit {slurm['commit'][:7]}")
    return {"base": base, "local": Path(local["dir"]), "slurm": Path(slurm["dir"])}


def _jobs(output: str) -> list[tuple[str, str, bool]]:
    """(rule, snakemake jobid, local) for every job block of a Snakemake output."""
    jobs = []
    for m in re.finditer(r"^(local)?rule (\w+):\n(?:    .*\n)*?    jobid: (\d+)", output, re.M):
        jobs.append((m.group(2), m.group(3), m.group(1) is not None))
    return jobs


def _submissions(output: str) -> dict[str, tuple[str, Path]]:
    """Snakemake jobid -> (SLURM jobid, SLURM log) of the last submission of each job."""
    return {m.group(1): (m.group(2), Path(m.group(3))) for m in re.finditer(
        r"Job (\d+) has been submitted with SLURM jobid (\d+) \(log: (\S+)\)\.", output)}


def _slurm_states(jobids: list[str]) -> dict[str, str]:
    """SLURM jobid -> state, from sacct with accounting, else squeue (finished jobs stay MinJobAge)."""
    if ACCOUNTING:
        res = subprocess.run(["sacct", "-X", "-n", "-P", "-o", "JobID,State,Account", "-j", ",".join(jobids)],
                             capture_output=True, text=True, check=True)
        rows = [line.split("|") for line in res.stdout.split()]
        assert all(r[2] == ACCOUNT for r in rows), rows
    else:
        res = subprocess.run(["squeue", "--states=all", "-h", "-o", "%i|%T", "-j", ",".join(jobids)],
                             capture_output=True, text=True, check=True)
        rows = [line.split("|") for line in res.stdout.split()]
    return {r[0]: r[1] for r in rows}


def test_every_job_ran_as_a_slurm_job(runs):
    local_out = (runs["local"] / "snakemake.out").read_text()
    slurm_out = (runs["slurm"] / "snakemake.out").read_text()
    local_jobs, slurm_jobs = _jobs(local_out), _jobs(slurm_out)
    # The same jobs; locally every one is a local rule, under the profile all but the workflow's local rules:
    # the target `all` and `method_code` (it writes one small JSON file; grasping.smk's localrules)
    assert sorted(r for r, _, _ in local_jobs) == sorted(r for r, _, _ in slurm_jobs)
    assert len(slurm_jobs) > 30
    assert {r for r, _, is_local in slurm_jobs if is_local} <= {"all", "method_code"}
    assert "all" in {r for r, _, is_local in slurm_jobs if is_local}
    submitted = _submissions(slurm_out)
    remote = [(rule, jobid) for rule, jobid, is_local in slurm_jobs if not is_local]
    assert sorted(submitted) == sorted(j for _, j in remote)
    assert "sacct" not in re.findall(r"Falling back to '(\w+)'", slurm_out)  # squeue answered
    states = _slurm_states([s for s, _ in submitted.values()])
    for rule, jobid in remote:
        slurm_id, slurm_log = submitted[jobid]
        assert states.get(slurm_id) == "COMPLETED", (rule, slurm_id, states.get(slurm_id))
        assert slurm_log.is_file() and f"rule_{rule}" in slurm_log.parts, slurm_log
    # every submission went through, none was retried
    assert len(re.findall(r"has been submitted with SLURM jobid", slurm_out)) == len(remote)


def test_slurm_results_equal_the_local_ones(runs):
    result = compare_trees(runs["local"], runs["slurm"])
    assert not result["only_a"] and not result["only_b"], (result["only_a"], result["only_b"])
    assert not result["different"], result["different"]
    assert len(result["identical"]) > 250, len(result["identical"])
    # the metrics: every row, every value but the time a reconstruction took
    a = pd.read_csv(runs["local"] / "results/metrics.csv")
    b = pd.read_csv(runs["slurm"] / "results/metrics.csv")
    assert len(a) > 100 and a.drop(columns="seconds").equals(b.drop(columns="seconds"))
    assert "results/figures/fig5a_reconstruction.png" in result["identical"]
    assert "results/figures/summary.csv" in result["identical"]
    print(f"\n{len(result['identical'])} files identical, {len(result['equal_without_timing'])} equal but for "
          f"times/dates: {result['equal_without_timing']}")


def test_training_asks_slurm_for_a_gpu_when_the_config_says_cuda(runs):
    """igr.device cuda: the training job is submitted with a GPU (sbatch --gpus=1) and SLURM grants one.
    The test node's GPU exists only in the scheduler's books and torch is the CPU build, so the job
    then stops with the library's 'no CUDA device' error: the expected end here."""
    run = runs["base"] / f"gpu-{MODE}"
    if run.exists():
        shutil.rmtree(run)
    shutil.copytree(runs["slurm"], run, ignore=shutil.ignore_patterns("slurm_logs", "locks", "incomplete"))
    (run / "cuda.yaml").write_text(yaml.safe_dump({"igr": {"device": "cuda"}}))
    cmd = SNAKEMAKE + ["--profile", str(REPO / "profiles" / "slurm"), "--configfile",
                       str(REPO / "config" / "config.yaml"), str(REPO / "config" / "quick.yaml"),
                       str(run / "cuda.yaml"), "--retries", "0", "--directory", str(run), "--force",
                       "results/igr/model.pt"]
    if ACCOUNTING:
        cmd += ["--default-resources", f"slurm_account={ACCOUNT}"]
    rc, output, _ = _run(cmd, run, "snakemake.out")
    assert rc != 0, output[-3000:]
    # one job; the failed job's own SLURM log, which the executor prints, repeats its rule block
    jobs = [(r, j, is_local) for r, j, is_local in _jobs(output) if r != "all"]
    assert {(r, j) for r, j, _ in jobs} == {("train_igr", jobs[0][1])}, jobs
    slurm_id, _ = _submissions(output)[jobs[0][1]]
    show = subprocess.run(["scontrol", "show", "job", slurm_id], capture_output=True, text=True, check=True).stdout
    assert re.search(r"TresPerJob=gres:gpu:1\b", show), show
    assert "sees no CUDA device" in (run / "results/logs/train_igr.log").read_text()
