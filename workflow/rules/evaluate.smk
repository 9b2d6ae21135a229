# Reconstructions and metrics: every configured method on every episode's clouds (one job per
# policy/run/rep/method, covering all k), then one tidy table results/metrics.csv.
# Needs figures.smk included too (figure_targets). Input: results/episodes/<policy>/<run>/<rep>/
# (episode.json marks a finished episode; the rule reads cloud_k*.ply, object_world.ply, igr_k*).
# Rerun one method on one episode (README):
#     snakemake --cores 1 -f results/reconstructions/actvh/004_sugar_box/0/bpa/metrics.csv


import os as _os
import sys as _sys
from pathlib import Path as _Path

# the actvh package of this repository, and user method packages (method_packages) in the working directory
for _p in [str(_Path(workflow.current_basedir).resolve().parents[1]), _os.getcwd()]:
    if _p not in _sys.path:
        _sys.path.insert(0, _p)
from actvh.methods import check_method_config  # noqa: E402

check_method_config(
    config["methods"], config["method_params"], config["method_packages"]
)


def eval_policies():
    """Policies of the main experiment (config policies)."""
    return list(config["policies"])


def eval_runs():
    """Test runs (config test_objects)."""
    return list(config["test_objects"])


def eval_reps(n=None):
    """Repetition folder names 0..n-1 (n = config repetitions)."""
    return [str(i) for i in range(int(config["repetitions"] if n is None else n))]


def method_metrics_files(wildcards=None):
    """Every per-(episode, method) metrics.csv of the main experiment."""
    return expand(
        "results/reconstructions/{policy}/{run}/{rep}/{method}/metrics.csv",
        policy=eval_policies(),
        run=eval_runs(),
        rep=eval_reps(),
        method=config["methods"],
    )


def long_metrics_files(wildcards=None):
    """metrics.csv of the long exploration (Fig. 8): figures.long_method on long_exploration's episodes."""
    long = config["long_exploration"]
    if not long["runs"] or long["touches"] <= 0:
        return []
    return expand(
        "results/reconstructions/{policy}/{run}/{rep}/{method}/metrics.csv",
        policy=long["folder"],
        run=long["runs"],
        rep=eval_reps(long["repetitions"]),
        method=config["figures"]["long_method"],
    )


def evaluation_targets(wildcards=None):
    """results/metrics.csv and every figure (for the Snakefile's rule all)."""
    return ["results/metrics.csv"] + figure_targets()


rule reconstruct_episode:
    """One method on every cloud_k{k}.ply of one episode; k{k}.ply or k{k}.failed.json and metrics.csv."""
    input:
        episode="results/episodes/{policy}/{run}/{rep}/episode.json",
    output:
        metrics="results/reconstructions/{policy}/{run}/{rep}/{method}/metrics.csv",
    log:
        "results/logs/reconstructions/{policy}/{run}/{rep}/{method}.log",
    benchmark:
        "results/benchmarks/reconstructions/{policy}/{run}/{rep}/{method}.tsv"
    wildcard_constraints:
        policy="[A-Za-z0-9_]+",
        run="[A-Za-z0-9_.-]+(@[a-z0-9]+)?",
        rep="[0-9]+",
        method="[A-Za-z0-9_]+",
    conda:
        "../envs/actvh.yaml"
    threads: 1
    resources:
        mem_mb=4000,
        runtime=60,
    params:
        method_params=lambda wc: config["method_params"].get(wc.method, {}),
        method_packages=config["method_packages"],
        metrics=config["metrics"],
    script:
        "../scripts/reconstruct_episode.py"


rule metrics_table:
    """The tidy table: one row per (policy, run, rep, method, touches)."""
    input:
        lambda wc: sorted(set(method_metrics_files() + long_metrics_files())),
    output:
        "results/metrics.csv",
    log:
        "results/logs/metrics_table.log",
    benchmark:
        "results/benchmarks/metrics_table.tsv"
    conda:
        "../envs/actvh.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=5,
    script:
        "../scripts/metrics_table.py"
