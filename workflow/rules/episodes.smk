# Touch episodes (Algorithm 1): one job per (policy, run, rep) writes
# results/episodes/<policy>/<run>/<rep>/ (docs/architecture.md, "episodes").
# Rerun one episode:  snakemake --cores 2 -f results/episodes/actvh/004_sugar_box/0/episode.json
# The long exploration (50 touches) writes results/episodes/<long_exploration.folder>/<run>/<rep>/.
from pathlib import Path


def episode_policies():
    """Policies of the main experiment (config policies)."""
    return list(config["policies"])


def episode_reps(n=None):
    """Repetition folder names 0..n-1 (n = config repetitions)."""
    return [str(i) for i in range(int(config["repetitions"] if n is None else n))]


def episode_files(touches):
    """Declared outputs of one episode with N = touches: every per-k cloud, touch mask and
    uncertainty grid, the touches table, the placed object and episode.json. (igr_k{k}.ply or
    igr_k{k}.failed.json is written too; which of the two is known only after the run.)"""
    ks = range(int(touches) + 1)
    return {
        "episode": "results/episodes/{policy}/{run}/{rep}/episode.json",
        "touches": "results/episodes/{policy}/{run}/{rep}/touches.csv",
        "object_world": "results/episodes/{policy}/{run}/{rep}/object_world.ply",
        "clouds": [f"results/episodes/{{policy}}/{{run}}/{{rep}}/cloud_k{k}.ply" for k in ks],
        "touch_masks": [f"results/episodes/{{policy}}/{{run}}/{{rep}}/touch_points_k{k}.npy" for k in ks],
        "uncertainty": [f"results/episodes/{{policy}}/{{run}}/{{rep}}/uncertainty_k{k}.npz" for k in ks],
    }


def episode_targets(wildcards=None):
    """episode.json of every episode: policies x test runs x repetitions, plus the long exploration."""
    targets = expand("results/episodes/{policy}/{run}/{rep}/episode.json",
                     policy=episode_policies(), run=TEST_RUNS, rep=episode_reps())
    long = config["long_exploration"]
    if long["runs"] and long["touches"] > 0:
        targets += expand("results/episodes/{policy}/{run}/{rep}/episode.json", policy=long["folder"],
                          run=long["runs"], rep=episode_reps(long["repetitions"]))
    return targets


def episode_mesh(wildcards):
    """The cleaned real-size mesh of the run's object."""
    return f"results/dataset/{split_run(wildcards.run)[0]}/mesh.ply"


def episode_collision(wildcards):
    """The object's cached convex decomposition (rule sim_collision), read by build_scene."""
    return f"results/sim/{split_run(wildcards.run)[0]}/collision.npz"


EPISODES = config["episodes"]
_POLICY_RE = "|".join(sorted(set(config["policies"]))) or "actvh"


rule episode:
    """One touch episode of a policy on a test run (config touches, episodes, sim, igr)."""
    input:
        model=IGR_MODEL,
        mesh=episode_mesh,
        collision=episode_collision,
    output:
        **episode_files(config["touches"]),
    wildcard_constraints:
        policy=_POLICY_RE,
    params:
        policy=lambda wc: wc.policy,
        touches=config["touches"],
        episodes=EPISODES,
        igr=config["igr"],
        sim=config["sim"],
        sim_cache=lambda wc, input: str(Path(input.collision).parent),
    log:
        "results/logs/episodes/{policy}/{run}/{rep}.log",
    benchmark:
        "results/benchmarks/episodes/{policy}/{run}/{rep}.tsv"
    threads: EPISODES["threads"]
    conda:
        CONDA_ENV
    resources:
        mem_mb=EPISODES["mem_mb"],
        runtime=EPISODES["runtime_min"],
    script:
        "../scripts/episode.py"


rule long_episode:
    """The long exploration (paper Fig. 8): long_exploration.touches touches of long_exploration.policy."""
    input:
        model=IGR_MODEL,
        mesh=episode_mesh,
        collision=episode_collision,
    output:
        **episode_files(config["long_exploration"]["touches"]),
    wildcard_constraints:
        policy=config["long_exploration"]["folder"],
    params:
        policy=config["long_exploration"]["policy"],
        touches=config["long_exploration"]["touches"],
        episodes=EPISODES,
        igr=config["igr"],
        sim=config["sim"],
        sim_cache=lambda wc, input: str(Path(input.collision).parent),
    log:
        "results/logs/episodes/{policy}/{run}/{rep}.log",
    benchmark:
        "results/benchmarks/episodes/{policy}/{run}/{rep}.tsv"
    threads: EPISODES["threads"]
    conda:
        CONDA_ENV
    resources:
        mem_mb=EPISODES["mem_mb"],
        runtime=EPISODES["runtime_min"] * max(1, config["long_exploration"]["touches"] // max(1, config["touches"])),
    script:
        "../scripts/episode.py"


rule episodes:
    """Every episode (main experiment and long exploration)."""
    input:
        episode_targets,
