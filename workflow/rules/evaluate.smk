# Reconstructions and metrics: every configured method on every episode's clouds (one job per
# policy/run/rep/method, covering all k), then one tidy table results/metrics.csv.
# (episode.json marks a finished episode; the rule reads cloud_k*.ply, object_world.ply, igr_k*).
# Rerun one method on one episode (README):
#     snakemake --cores 1 -f results/reconstructions/actvh/004_sugar_box/0/bpa/metrics.csv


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
