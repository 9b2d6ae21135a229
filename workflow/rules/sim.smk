# Simulator stage: the cached collision decomposition per object, and a scene check per test run
# (build, capture, probe touches, pictures). Library: actvh.sim (docs/simulator.md).


rule sim_collision:
    """Convex decomposition of one object's cleaned mesh, cached for every scene of the object."""
    input:
        mesh="results/dataset/{object}/mesh.ply",
    output:
        npz="results/sim/{object}/collision.npz",
        json="results/sim/{object}/collision.json",
    params:
        collision=config["sim"]["collision"],
    log:
        "results/logs/sim/{object}.collision.log",
    benchmark:
        "results/benchmarks/sim/{object}.collision.tsv"
    threads: RES["sim_collision"]["threads"]
    conda:
        CONDA_ENV
    resources:
        mem_mb=RES["sim_collision"]["mem_mb"],
        runtime=RES["sim_collision"]["runtime_min"],
    script:
        "../scripts/sim_collision.py"


rule sim_scene:
    """Build one test run's scene, capture the cloud, touch three probes, draw the pictures."""
    input:
        mesh=lambda w: f"results/dataset/{split_run(w.run)[0]}/mesh.ply",
        collision=lambda w: f"results/sim/{split_run(w.run)[0]}/collision.npz",
    output:
        json="results/sim/runs/{run}/scene_check.json",
        camera=report(
            "results/figures/sim/{run}_camera.png",
            caption="../report/sim_camera.rst",
            category="Simulator",
        ),
        touch=report(
            "results/figures/sim/{run}_touch.png",
            caption="../report/sim_touch.rst",
            category="Simulator",
        ),
    params:
        sim=config["sim"],
    log:
        "results/logs/sim/{run}.scene.log",
    benchmark:
        "results/benchmarks/sim/{run}.scene.tsv"
    threads: RES["sim_scene"]["threads"]
    conda:
        CONDA_ENV
    resources:
        mem_mb=RES["sim_scene"]["mem_mb"],
        runtime=RES["sim_scene"]["runtime_min"],
    script:
        "../scripts/sim_scene.py"


rule sim_table:
    """Every scene check in one table (build, capture and touch times, touch errors)."""
    input:
        expand("results/sim/runs/{run}/scene_check.json", run=TEST_RUNS),
    output:
        "results/sim/scene_checks.csv",
    log:
        "results/logs/sim/scene_checks.log",
    benchmark:
        "results/benchmarks/sim/scene_checks.tsv"
    threads: RES["sim_table"]["threads"]
    conda:
        CONDA_ENV
    resources:
        mem_mb=RES["sim_table"]["mem_mb"],
        runtime=RES["sim_table"]["runtime_min"],
    script:
        "../scripts/sim_table.py"
