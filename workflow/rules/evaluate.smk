# Reconstructions and metrics: every configured method on every episode's clouds, one job per
# episode (policy/run/rep) covering all methods and all k, so that the Python and library start-up
# (about 4 s) is paid once per episode and not once per method; then one tidy table results/metrics.csv.
# (episode.json marks a finished episode; the rule reads cloud_k*.ply, object_world.ply, igr_k*).
# Rerun the evaluation of one episode (every method; docs/running.md):
#     snakemake --cores 1 -f results/reconstructions/actvh/004_sugar_box/0/bpa/metrics.csv


rule reconstruct_episode:
    """Every method of config methods on every cloud_k{k}.ply of one episode: <method>/k{k}.ply or
    k{k}.failed.json and <method>/metrics.csv."""
    input:
        # every declared file of the episode, not only episode.json: when a setting changes the
        # episode's files (touches), the episode job misses outputs and reruns, and with it this job
        **episode_files(config["touches"]),
    output:
        metrics=expand(METHOD_METRICS, method=config["methods"], allow_missing=True),
    log:
        "results/logs/reconstructions/{policy}/{run}/{rep}.log",
    benchmark:
        "results/benchmarks/reconstructions/{policy}/{run}/{rep}.tsv"
    wildcard_constraints:
        policy=_FULL_POLICY_RE,
        run="[A-Za-z0-9_.-]+(@[a-z0-9]+)?",
        rep="[0-9]+",
    conda:
        CONDA_ENV
    threads: RES["reconstruct_episode"]["threads"]
    resources:
        mem_mb=RES["reconstruct_episode"]["mem_mb"],
        runtime=RES["reconstruct_episode"]["runtime_min"],
    params:
        methods=config["methods"],
        method_params=method_params_of(config["method_params"], config["methods"]),
        method_packages=config["method_packages"],
        metrics=config["metrics"],
    script:
        "../scripts/reconstruct_episode.py"


use rule reconstruct_episode as reconstruct_episode_few_methods with:
    # the policies of policy_methods.policies: their methods only (the policy comparison's IGR and hull)
    output:
        metrics=expand(METHOD_METRICS, method=FEW_METHODS, allow_missing=True),
    wildcard_constraints:
        policy=_FEW_POLICY_RE,
        run="[A-Za-z0-9_.-]+(@[a-z0-9]+)?",
        rep="[0-9]+",
    params:
        methods=FEW_METHODS,
        method_params=method_params_of(config["method_params"], FEW_METHODS),
        method_packages=config["method_packages"],
        metrics=config["metrics"],


use rule reconstruct_episode as reconstruct_long_episode with:
    # figures.long_method on every cloud of one long-exploration episode (Fig. 8)
    input:
        **episode_files(config["long_exploration"]["touches"]),
    output:
        metrics=expand(METHOD_METRICS, method=config["figures"]["long_method"], allow_missing=True),
    wildcard_constraints:
        policy=config["long_exploration"]["folder"],
        run="[A-Za-z0-9_.-]+(@[a-z0-9]+)?",
        rep="[0-9]+",
    params:
        methods=[config["figures"]["long_method"]],
        method_params=method_params_of(config["method_params"], [config["figures"]["long_method"]]),
        method_packages=config["method_packages"],
        metrics=config["metrics"],


rule metrics_table:
    """The tidy table: one row per (policy, run, rep, method, touches)."""
    input:
        lambda wc: sorted(set(method_metrics_files() + long_metrics_files())),
    output:
        # update: the previous table stays until the job has compared it with the new one (a
        # table with fewer episodes' rows is reported and the old one kept, actvh.analysis.tables)
        update("results/metrics.csv"),
    log:
        "results/logs/metrics_table.log",
    benchmark:
        "results/benchmarks/metrics_table.tsv"
    conda:
        CONDA_ENV
    threads: RES["metrics_table"]["threads"]
    resources:
        mem_mb=RES["metrics_table"]["mem_mb"],
        runtime=RES["metrics_table"]["runtime_min"],
    script:
        "../scripts/metrics_table.py"
