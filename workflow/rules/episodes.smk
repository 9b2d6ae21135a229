# Touch episodes (Algorithm 1): one job per (policy, run, rep) writes
# results/episodes/<policy>/<run>/<rep>/ (docs/architecture.md, "episodes").
# Rerun one episode:  snakemake --cores 2 -f results/episodes/actvh/004_sugar_box/0/episode.json
# The long exploration (50 touches) writes results/episodes/<long_exploration.folder>/<run>/<rep>/.


rule episode:
    """One touch episode of a policy on a test run (config touches, episodes, sim, igr)."""
    input:
        model=IGR_MODEL,
        mesh=episode_mesh,
        info=episode_info,
        collision=episode_collision,
    output:
        **episode_files(config["touches"]),
    wildcard_constraints:
        policy=_POLICY_RE,
    params:
        # exactly the settings that change an episode (actvh.pipeline.provenance): its policy's block, the
        # shared episode settings, the network and completion keys, the simulator; no resources
        policy=lambda wc: wc.policy,
        touches=config["touches"],
        episodes=lambda wc: episode_params(EPISODES, wc.policy, config["policy_params"], config["policy_packages"]),
        igr=igr_episode_params(config["igr"]),
        sim=config["sim"],
        sim_cache=lambda wc, input: str(Path(input.collision).parent),
    log:
        "results/logs/episodes/{policy}/{run}/{rep}.log",
    benchmark:
        "results/benchmarks/episodes/{policy}/{run}/{rep}.tsv"
    threads: RES["episode"]["threads"]
    conda:
        CONDA_ENV
    resources:
        mem_mb=RES["episode"]["mem_mb"],
        runtime=RES["episode"]["runtime_min"],
    script:
        "../scripts/episode.py"


use rule episode as long_episode with:
    # the long exploration (paper Fig. 8): long_exploration.touches touches of long_exploration.policy;
    # started first (priority), so that these few long jobs do not end the run with one core idle
    output:
        **episode_files(config["long_exploration"]["touches"]),
    wildcard_constraints:
        policy=config["long_exploration"]["folder"],
    params:
        policy=config["long_exploration"]["policy"],
        touches=config["long_exploration"]["touches"],
        episodes=episode_params(EPISODES, config["long_exploration"]["policy"], config["policy_params"],
                                config["policy_packages"]),
        igr=igr_episode_params(config["igr"]),
        sim=config["sim"],
        sim_cache=lambda wc, input: str(Path(input.collision).parent),
    threads: RES["long_episode"]["threads"]
    resources:
        mem_mb=RES["long_episode"]["mem_mb"],
        runtime=RES["long_episode"]["runtime_min"],
    priority: 10


rule episodes:
    """Every episode (main experiment and long exploration)."""
    input:
        episode_targets,
