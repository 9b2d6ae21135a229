"""profiles/slurm on a real SLURM, the size CI affords: three jobs of one object (its cleaning, its
training samples and its collision decomposition) through the executor on a single-node cluster,
compared with the same jobs run locally. Part of the default run (2-4 minutes with the cluster's
start, which installs slurm-wlm and munge with apt the first time); the whole quick study through the
executor is tests/test_slurm.py (pytest -m slurm), run before a stop that changes rules, profiles or
what an episode writes.

Skipped only where no cluster answers and none can be started (not root). A cluster this test
started is stopped at its end."""

from __future__ import annotations

import os
import subprocess

import pytest
import trimesh
import yaml
from test_slurm import CLUSTER, MODE, REPO, SNAKEMAKE, _cluster_mode, _jobs, _run, _slurm_states, _submissions

from compare_trees import compare_trees

pytestmark = pytest.mark.slow

TARGETS = ["results/dataset/box/samples.npz", "results/sim/box/collision.npz"]


@pytest.fixture(scope="module")
def small_cluster():
    started = False
    if _cluster_mode() != MODE:
        if os.geteuid() != 0:
            pytest.skip("no SLURM cluster answers, and starting one needs root")
        subprocess.run(["bash", str(CLUSTER), "start"], check=True, timeout=900, capture_output=True)
        started = True
    assert _cluster_mode() == MODE
    yield MODE
    if started:
        subprocess.run(["bash", str(CLUSTER), "stop"], check=False, timeout=120, capture_output=True)


def test_three_jobs_run_as_slurm_jobs_and_equal_the_local_ones(small_cluster, tmp_path):
    runs = {}
    for name, how in (("local", ["--cores", "2"]), ("slurm", ["--profile", str(REPO / "profiles" / "slurm")])):
        work = tmp_path / name
        work.mkdir()
        trimesh.creation.box(extents=(0.06, 0.08, 0.10)).export(work / "box.stl")
        (work / "small.yaml").write_text(yaml.safe_dump({
            "custom_objects": {"box": "box.stl"}, "test_objects": ["box"], "long_exploration": {"runs": []},
            "grasping": {"objects": ["box"]}, "igr": {"pretrained": "models/igr_default/model.pt"}}))
        cmd = SNAKEMAKE + ["-s", str(REPO / "Snakefile")] + how + [
            "--configfile", str(REPO / "config" / "config.yaml"), str(work / "small.yaml"),
            "--directory", str(work), "--", *TARGETS]
        rc, output, wall = _run(cmd, work, "snakemake.out")
        assert rc == 0, f"{name}: snakemake exited {rc} after {wall:.0f} s:\n{output[-4000:]}"
        runs[name] = (work, output)
    local_jobs, slurm_jobs = _jobs(runs["local"][1]), _jobs(runs["slurm"][1])
    rules = sorted(r for r, _, _ in slurm_jobs)
    assert rules == sorted(r for r, _, _ in local_jobs) == ["prepare_object", "sample_object", "sim_collision"]
    assert not any(is_local for _, _, is_local in slurm_jobs), slurm_jobs
    submitted = _submissions(runs["slurm"][1])
    assert sorted(submitted) == sorted(j for _, j, _ in slurm_jobs)
    states = _slurm_states([s for s, _ in submitted.values()])
    assert set(states.values()) == {"COMPLETED"}, states
    for rule, jobid, _ in slurm_jobs:
        assert f"rule_{rule}" in submitted[jobid][1].parts, submitted[jobid]
    result = compare_trees(runs["local"][0], runs["slurm"][0])
    assert not result["only_a"] and not result["only_b"] and not result["different"], result
    assert set(TARGETS) <= set(result["identical"]) | set(result["equal_without_timing"]), result
