# The paper's figures (Fig. 5a, 6, 7, 8) and the summary table, from results/metrics.csv and the
# episodes' and reconstructions' files (Fig. 9, the grasps, is in grasping.smk).


rule fig_touch_curves:
    """Fig. 5a: mean Jaccard and Chamfer against touches, colour per method, line style per policy."""
    input:
        "results/metrics.csv",
    output:
        png=report(
            "results/figures/fig5a_reconstruction.png",
            caption="../report/fig5a.rst",
            category="Figures",
            labels={"figure": "5a: accuracy against touches"},
        ),
        pdf="results/figures/fig5a_reconstruction.pdf",
    log:
        "results/logs/figures/fig5a.log",
    benchmark:
        "results/benchmarks/figures/fig5a.tsv"
    conda:
        CONDA_ENV
    threads: RES["fig_touch_curves"]["threads"]
    resources:
        mem_mb=RES["fig_touch_curves"]["mem_mb"],
        runtime=RES["fig_touch_curves"]["runtime_min"],
    params:
        # the paper's figure: its policies (and any of your own); the fair-comparison rows are in
        # fig_policies (rule compare_policies)
        policies=[p for p in episode_policies() if p not in ("actvh_paper", "random_free", "oracle")],
        methods=config["methods"],
        max_touches=config["figures"]["curve_touches"],
        spread=config["figures"]["spread"],
    script:
        "../scripts/fig_touch_curves.py"


rule fig_long_exploration:
    """Fig. 8: the long exploration (50 touches), IGR, three objects x repetitions."""
    input:
        "results/metrics.csv",
    output:
        png=report(
            "results/figures/fig8_long_exploration.png",
            caption="../report/fig8.rst",
            category="Figures",
            labels={"figure": "8: long exploration"},
        ),
        pdf="results/figures/fig8_long_exploration.pdf",
    log:
        "results/logs/figures/fig8.log",
    benchmark:
        "results/benchmarks/figures/fig8.tsv"
    conda:
        CONDA_ENV
    threads: RES["fig_long_exploration"]["threads"]
    resources:
        mem_mb=RES["fig_long_exploration"]["mem_mb"],
        runtime=RES["fig_long_exploration"]["runtime_min"],
    params:
        policies=[config["long_exploration"]["folder"]],
        methods=[config["figures"]["long_method"]],
        max_touches=None,
        spread=config["figures"]["spread"],
        title="Long exploration",
    script:
        "../scripts/fig_touch_curves.py"


rule compare_policies:
    """Every policy on the same episodes, clustered by object (actvh.analysis.comparison): the table as Markdown
    and CSV, and IGR's accuracy against touches per policy with the oracle marked."""
    input:
        "results/metrics.csv",
    output:
        md=report(
            "results/figures/policy_comparison.md",
            caption="../report/policy_comparison.rst",
            category="Tables",
        ),
        csv="results/figures/policy_comparison.csv",
        png=report(
            "results/figures/fig_policies.png",
            caption="../report/fig_policies.rst",
            category="Figures",
            labels={"figure": "policies compared on the same episodes"},
        ),
        pdf="results/figures/fig_policies.pdf",
    log:
        "results/logs/figures/compare_policies.log",
    benchmark:
        "results/benchmarks/figures/compare_policies.tsv"
    conda:
        CONDA_ENV
    threads: RES["summary_table"]["threads"]
    resources:
        mem_mb=RES["summary_table"]["mem_mb"],
        runtime=RES["summary_table"]["runtime_min"],
    params:
        touches=config["figures"]["curve_touches"],
        methods=[m for m in ("igr", "hull") if m in config["methods"]],
        policies=episode_policies(),
    script:
        "../scripts/compare_policies.py"


rule run_cost:
    """Where the run's time went (actvh.analysis.run_account), from its own records once everything else is
    made: CPU seconds by phase (the completions' share first), per policy and per rule."""
    input:
        run_targets,
    output:
        md=report(RUN_COST, caption="../report/run_cost.rst", category="Tables"),
        csv="results/benchmarks/run_cost.csv",
    log:
        "results/logs/figures/run_cost.log",
    benchmark:
        "results/benchmarks/figures/run_cost.tsv"
    conda:
        CONDA_ENV
    threads: RES["run_cost"]["threads"]
    resources:
        mem_mb=RES["run_cost"]["mem_mb"],
        runtime=RES["run_cost"]["runtime_min"],
    params:
        long_folder=config["long_exploration"]["folder"],
    script:
        "../scripts/run_cost.py"


rule summary_table:
    """The numbers behind Fig. 5a after 0 and 5 touches (CSV and Markdown)."""
    input:
        "results/metrics.csv",
    output:
        csv=report(
            "results/figures/summary.csv",
            caption="../report/summary.rst",
            category="Tables",
        ),
        md="results/figures/summary.md",
    log:
        "results/logs/figures/summary.log",
    benchmark:
        "results/benchmarks/figures/summary.tsv"
    conda:
        CONDA_ENV
    threads: RES["summary_table"]["threads"]
    resources:
        mem_mb=RES["summary_table"]["mem_mb"],
        runtime=RES["summary_table"]["runtime_min"],
    params:
        touches=config["figures"]["summary_touches"],
        policies=episode_policies(),
    script:
        "../scripts/summary_table.py"


rule fig_meshes:
    """Fig. 6: every method's reconstruction after k touches for three objects, truth beside them."""
    input:
        metrics=lambda wc: expand(
            METHOD_METRICS,
            policy=config["figures"]["mesh_policy"],
            run=fig_mesh_runs(),
            rep=config["figures"]["mesh_rep"],
            method=config["methods"],
        ),
        episodes=lambda wc: expand(
            EPISODE_RECORD,
            policy=config["figures"]["mesh_policy"],
            run=fig_mesh_runs(),
            rep=config["figures"]["mesh_rep"],
        ),
    output:
        png=report(
            "results/figures/fig6_meshes.png",
            caption="../report/fig6.rst",
            category="Figures",
            labels={"figure": "6: reconstructions after k touches"},
        ),
        pdf="results/figures/fig6_meshes.pdf",
    log:
        "results/logs/figures/fig6.log",
    benchmark:
        "results/benchmarks/figures/fig6.tsv"
    conda:
        CONDA_ENV
    threads: RES["fig_meshes"]["threads"]
    resources:
        mem_mb=RES["fig_meshes"]["mem_mb"],
        runtime=RES["fig_meshes"]["runtime_min"],
    params:
        runs=fig_mesh_runs(),
        methods=config["methods"],
        touches=min(config["figures"]["mesh_touches"], config["touches"]),
        max_faces=config["figures"]["max_faces"],
    script:
        "../scripts/fig_meshes.py"


rule fig_igr_sequence:
    """Fig. 7: the IGR reconstruction after each touch for one object."""
    input:
        metrics=lambda wc: METHOD_METRICS.format(
            policy=config["figures"]["mesh_policy"],
            run=fig_sequence_run(),
            rep=config["figures"]["mesh_rep"],
            method="igr",
        ),
        episode=lambda wc: EPISODE_RECORD.format(
            policy=config["figures"]["mesh_policy"],
            run=fig_sequence_run(),
            rep=config["figures"]["mesh_rep"],
        ),
    output:
        png=report(
            "results/figures/fig7_igr_sequence.png",
            caption="../report/fig7.rst",
            category="Figures",
            labels={"figure": "7: IGR after each touch"},
        ),
        pdf="results/figures/fig7_igr_sequence.pdf",
    log:
        "results/logs/figures/fig7.log",
    benchmark:
        "results/benchmarks/figures/fig7.tsv"
    conda:
        CONDA_ENV
    threads: RES["fig_igr_sequence"]["threads"]
    resources:
        mem_mb=RES["fig_igr_sequence"]["mem_mb"],
        runtime=RES["fig_igr_sequence"]["runtime_min"],
    params:
        run=fig_sequence_run(),
        max_faces=config["figures"]["max_faces"],
    script:
        "../scripts/fig_igr_sequence.py"
