# Grasping experiment (paper section IV-C, in simulation; docs/grasping.md): for each grasped run,
# repetition and method, plan grasps on the reconstructions after the configured touch counts and
# execute the best reachable one on the true object; one table and Fig. 9.
# Needs common.smk (TEST_RUNS, split_run), episodes (episode.json, object_world.ply), evaluate.smk
# (the reconstructions) and sim.smk (the cached convex decomposition).
#
# A grasp job reads its method's meshes, which the episode's evaluation job writes; that job reruns
# whenever any method is added or changed (it keeps the unchanged methods' files, actvh.methods),
# so its metrics.csv is an ancient() input here, and the grasp job reruns instead when what its
# method's meshes depend on changes: the episode (episode.json) or the method's module, settings and
# evaluation code, written to results/methods/<method>.json by the rule method_code when they change
# (a param of the grasp job itself would not do: Snakemake does not look at the params of a job
# downstream of one that reruns when their only link is an ancient() file).

localrules:
    method_code,


rule method_code:
    """results/methods/<method>.json: what the method's meshes depend on besides the episodes
    (actvh.pipeline.provenance.method_code); rewritten only when that changes."""
    output:
        "results/methods/{method}.json",
    log:
        "results/logs/methods/{method}.log",
    params:
        code=lambda w: method_code(w.method, config["method_params"], config["method_packages"], config["metrics"]),
    wildcard_constraints:
        method="[A-Za-z0-9_]+",
    conda:
        CONDA_ENV
    script:
        "../scripts/method_code.py"


rule grasp_episode:
    """Grasp trials of one method on one episode, one per touch count (planning + simulation)."""
    input:
        reconstructions=ancient(METHOD_METRICS),
        method_code="results/methods/{method}.json",
        episode=EPISODE_RECORD,
        mesh=lambda w: f"results/dataset/{split_run(w.run)[0]}/mesh.ply",
        collision=lambda w: f"results/sim/{split_run(w.run)[0]}/collision.npz",
    output:
        "results/grasping/{policy}/{run}/{rep}/{method}/trials.csv",
    params:
        touches=grasp_touches(),
        planner=GRASP["planner"],
        execution=GRASP["execution"],
        sim=config["sim"],
    log:
        "results/logs/grasping/{policy}/{run}/{rep}/{method}.log",
    benchmark:
        "results/benchmarks/grasping/{policy}/{run}/{rep}/{method}.tsv"
    threads: RES["grasp_episode"]["threads"]
    conda:
        CONDA_ENV
    resources:
        mem_mb=RES["grasp_episode"]["mem_mb"],
        runtime=RES["grasp_episode"]["runtime_min"],
    script:
        "../scripts/grasp_episode.py"


rule grasping_table:
    """results/grasping.csv: one row per (object, method, touches, rep)."""
    input:
        grasp_trial_files,
    output:
        update("results/grasping.csv"),  # compared with the previous table (actvh.analysis.tables)
    log:
        "results/logs/grasping/table.log",
    benchmark:
        "results/benchmarks/grasping/table.tsv"
    threads: RES["grasping_table"]["threads"]
    conda:
        CONDA_ENV
    resources:
        mem_mb=RES["grasping_table"]["mem_mb"],
        runtime=RES["grasping_table"]["runtime_min"],
    script:
        "../scripts/grasping_table.py"


rule fig_grasping:
    """Fig. 9: success rate against touches per method, and per object after the most touches."""
    input:
        "results/grasping.csv",
    output:
        png=report(
            "results/figures/fig9_grasping.png",
            caption="../report/fig9.rst",
            category="Figures",
            labels={"figure": "9: grasping"},
        ),
        pdf="results/figures/fig9_grasping.pdf",
        summary="results/figures/fig9_grasping_summary.csv",
    log:
        "results/logs/figures/fig9.log",
    benchmark:
        "results/benchmarks/figures/fig9.tsv"
    threads: RES["fig_grasping"]["threads"]
    conda:
        CONDA_ENV
    resources:
        mem_mb=RES["fig_grasping"]["mem_mb"],
        runtime=RES["fig_grasping"]["runtime_min"],
    script:
        "../scripts/fig_grasping.py"
