# Config validation and input functions shared by every rules file (the wildcard constraints are in the Snakefile).
import os
import sys
from pathlib import Path

from snakemake.utils import validate

# The workflow's own package, importable even before `pip install -e .`.
sys.path.insert(0, str(Path(workflow.basedir).resolve()))
from actvh.pipeline.config_check import (  # noqa: E402
    check_config, check_pretrained, check_trained_model, normalise_integers, resolve_custom_objects, resolve_pretrained,
)
from actvh.data.dataset import catalogue, split_run  # noqa: E402
from actvh.data.episode_files import (  # noqa: E402  the layout of episode and reconstruction files
    EPISODE_DIR, EPISODE_JSON, METRICS_CSV, RECONSTRUCTION_DIR, declared_paths,
)

EPISODE_RECORD = f"{EPISODE_DIR}/{EPISODE_JSON}"  # results/episodes/{policy}/{run}/{rep}/episode.json
METHOD_METRICS = f"{RECONSTRUCTION_DIR}/{METRICS_CSV}"  # results/reconstructions/{policy}/{run}/{rep}/{method}/..
from actvh.pipeline.provenance import (  # noqa: E402
    custom_object_of,
    episode_params,
    igr_episode_params,
    igr_training_params,
    method_code,
    method_params_of,
)


validate(config, schema="../schemas/config.schema.yaml", set_default=True)
normalise_integers(config)  # touches: 2.0 -> 2, so that the rules' params equal a finished run's
# custom meshes: a relative path is read from the working directory, else from the workflow folder
config["custom_objects"] = resolve_custom_objects(config["custom_objects"], os.getcwd(), Path(workflow.basedir))
check_config(config)
# job resources of each rule, from config resources (threads, mem_mb and runtime_min per rule)
RES = config["resources"]
# igr.pretrained: found (working directory, else the workflow folder), readable, the configured network
IGR_PRETRAINED = resolve_pretrained(config["igr"]["pretrained"], os.getcwd(), Path(workflow.basedir))
if IGR_PRETRAINED is not None:
    check_pretrained(IGR_PRETRAINED, config["igr"])
else:  # a damaged trained model stops the run here, before any episode job deletes its finished files
    check_trained_model("results/igr/model.pt")

CATALOGUE = catalogue(config["custom_objects"])
ALL_OBJECTS = sorted(CATALOGUE)
TEST_RUNS = list(config["test_objects"])
TEST_OBJECTS = sorted({split_run(r)[0] for r in TEST_RUNS})
TRAIN_OBJECTS = list(config["train_objects"])
VALIDATION_RUNS = list(config["validation_objects"])  # neither trained on nor tested (docs/igr.md, "The split")
SPLIT_OBJECTS = sorted(set(TRAIN_OBJECTS) | set(TEST_OBJECTS) | {split_run(r)[0] for r in VALIDATION_RUNS})
MANIFEST_OBJECTS = ALL_OBJECTS if config["dataset"]["manifest_objects"] == "all" else SPLIT_OBJECTS


# The software environment of every rule (used with --sdm conda; see workflow/envs/actvh.yaml).
CONDA_ENV = "../envs/actvh.yaml"



def object_source(wildcards):
    """The mesh file of an object, so that editing a custom mesh reruns its dataset job."""
    return str(CATALOGUE[wildcards.object][1])


def object_custom_entry(wildcards):
    """custom_objects restricted to this object (params of prepare_object; actvh.pipeline.provenance)."""
    return custom_object_of(config["custom_objects"], wildcards.object)


def train_samples(wildcards=None):
    """samples.npz of every training object."""
    return expand("results/dataset/{object}/samples.npz", object=TRAIN_OBJECTS)


#: where the run's time went (rule run_cost), made once everything else exists; beside the benchmark files
#: it is made from (times: tests/slurm/compare_trees.py leaves results/benchmarks/ out)
RUN_COST = "results/benchmarks/run_cost.md"


def run_targets(wildcards=None):
    """Everything `snakemake` builds by default but the cost table: the manifest, the episodes, the
    metrics table, the figures and the grasping experiment (each stage pulls in what it needs)."""
    targets = ["results/dataset/manifest.csv"]
    targets += episode_targets()
    targets += evaluation_targets()
    targets += grasping_targets()
    return targets


def all_targets():
    """Everything `snakemake` builds by default: :func:`run_targets` and then the run's cost table."""
    return run_targets() + [RUN_COST]


# ---------------------------------------------------------------- episodes


def episode_policies():
    """Policies of the main experiment (config policies)."""
    return list(config["policies"])


def episode_reps(n=None):
    """Repetition folder names 0..n-1 (n = config repetitions)."""
    return [str(i) for i in range(int(config["repetitions"] if n is None else n))]


def policy_reps(policy):
    """One policy's repetition folders: 0..n-1, n = policy_repetitions.<policy> or repetitions (a
    costly row runs the first repetitions only; its pairs are those repetitions)."""
    return episode_reps(config["policy_repetitions"].get(policy, config["repetitions"]))


def episode_files(touches):
    """Declared outputs of one episode with N = touches (actvh.data.episode_files.declared_files): every
    per-k cloud, touch mask and uncertainty grid, the touches table, its timings, the placed object
    and episode.json. (igr_k{k}.ply or igr_k{k}.failed.json is written too; which of the two is
    known only after the run.)"""
    return declared_paths(EPISODE_DIR, touches)


def episode_targets(wildcards=None):
    """episode.json of every episode: policies x test runs x repetitions, plus the long exploration."""
    targets = []
    for policy in episode_policies():
        targets += expand(EPISODE_RECORD, policy=policy, run=TEST_RUNS, rep=policy_reps(policy))
    long = config["long_exploration"]
    if long["runs"] and long["touches"] > 0:
        targets += expand(EPISODE_RECORD, policy=long["folder"], run=long["runs"],
                          rep=episode_reps(long["repetitions"]))
    return targets


def episode_mesh(wildcards):
    """The cleaned real-size mesh of the run's object."""
    return f"results/dataset/{split_run(wildcards.run)[0]}/mesh.ply"


def episode_info(wildcards):
    """The run's object's info.json: the episode refuses an object that cleaning excluded."""
    return f"results/dataset/{split_run(wildcards.run)[0]}/info.json"


def episode_collision(wildcards):
    """The object's cached convex decomposition (rule sim_collision), read by build_scene."""
    return f"results/sim/{split_run(wildcards.run)[0]}/collision.npz"


EPISODES = config["episodes"]
#: policies scored with a subset of the methods (policy_methods), and that subset in methods' order
FEW_POLICIES = [p for p in config["policy_methods"]["policies"] if p in config["policies"]]
FEW_METHODS = [m for m in config["methods"] if m in config["policy_methods"]["methods"]]
if FEW_POLICIES and "igr" not in FEW_METHODS:
    raise ValueError(f"policy_methods.methods {config['policy_methods']['methods']} must name igr among "
                     f"methods {config['methods']}")
_POLICY_RE = "|".join(sorted(set(config["policies"]))) or "actvh"
_FULL_POLICY_RE = "|".join(sorted(set(config["policies"]) - set(FEW_POLICIES))) or "(?!)"
_FEW_POLICY_RE = "|".join(sorted(FEW_POLICIES)) or "(?!)"


def methods_of(policy):
    """The methods a policy's episodes are scored with: policy_methods.methods or methods."""
    return FEW_METHODS if policy in FEW_POLICIES else list(config["methods"])


# ---------------------------------------------------------------- reconstructions and metrics
# user method packages (method_packages) are imported from the working directory
if os.getcwd() not in sys.path:
    sys.path.insert(1, os.getcwd())
from actvh.methods import check_method_config  # noqa: E402

check_method_config(
    config["methods"], config["method_params"], config["method_packages"]
)
# policies: built in (episodes.<name>) or modules of policy_packages (policy_params.<name>)
from actvh.policies import check_policy_config  # noqa: E402

check_policy_config(
    list(dict.fromkeys(config["policies"] + [config["long_exploration"]["policy"]])),
    config["episodes"], config["policy_params"], config["policy_packages"],
)


def method_metrics_files(wildcards=None):
    """Every per-(episode, method) metrics.csv of the main experiment (each policy's methods_of)."""
    out = []
    for policy in episode_policies():
        out += expand(METHOD_METRICS, policy=policy, run=TEST_RUNS, rep=policy_reps(policy), method=methods_of(policy))
    return out


def long_metrics_files(wildcards=None):
    """metrics.csv of the long exploration (Fig. 8): figures.long_method on long_exploration's episodes."""
    long = config["long_exploration"]
    if not long["runs"] or long["touches"] <= 0:
        return []
    return expand(
        METHOD_METRICS,
        policy=long["folder"],
        run=long["runs"],
        rep=episode_reps(long["repetitions"]),
        method=config["figures"]["long_method"],
    )


def evaluation_targets(wildcards=None):
    """results/metrics.csv and every figure (for the Snakefile's rule all)."""
    return ["results/metrics.csv"] + figure_targets()


# ---------------------------------------------------------------- figures
def fig_mesh_runs():
    """The runs of Fig. 6: figures.mesh_runs, else the first three test runs."""
    return list(config["figures"]["mesh_runs"] or TEST_RUNS[:3])


def fig_sequence_run():
    """The run of Fig. 7: figures.sequence_run, else the first test run."""
    return config["figures"]["sequence_run"] or TEST_RUNS[0]


def figure_targets():
    """Every figure and table of this file (for the Snakefile's rule all)."""
    names = ["fig5a_reconstruction", "fig6_meshes", "fig7_igr_sequence"]
    if long_metrics_files():
        names.append("fig8_long_exploration")
    if len(episode_policies()) > 1:
        names.append("fig_policies")
    out = [f"results/figures/{n}.{ext}" for n in names for ext in ("png", "pdf")]
    out += ["results/figures/policy_comparison.md"] if len(episode_policies()) > 1 else []
    return out + ["results/figures/summary.csv", "results/figures/summary.md"]


# ---------------------------------------------------------------- grasping
from actvh.grasping.objects import DEFAULT_OBJECTS  # noqa: E402  (no MuJoCo while planning)

GRASP = config["grasping"]


def grasp_runs():
    """Runs grasped: grasping.objects, else the default objects that are test runs."""
    runs = list(GRASP["objects"]) or [r for r in DEFAULT_OBJECTS if r in TEST_RUNS]
    unknown = [r for r in runs if r not in TEST_RUNS]
    if unknown:
        raise ValueError(f"grasping.objects: {unknown} are not in test_objects {TEST_RUNS}")
    return runs


def grasp_reps():
    """Repetition folders 0..n-1, n = grasping.repetitions (0: every repetition of the episodes)."""
    n_episodes = len(policy_reps(GRASP["policy"]))
    n = int(GRASP["repetitions"]) or n_episodes
    if n > n_episodes:
        raise ValueError(f"grasping.repetitions = {n} but the episodes have only repetitions = {n_episodes}")
    return [str(i) for i in range(n)]


def grasp_touches():
    """grasping.touches, checked against the episodes' touches."""
    most = int(config.get("touches", 5))
    bad = [k for k in GRASP["touches"] if k > most]
    if bad:
        raise ValueError(f"grasping.touches {bad} exceed the episodes' touches = {most}")
    return list(GRASP["touches"])


def grasp_trial_files(wildcards=None):
    return expand(
        "results/grasping/{policy}/{run}/{rep}/{method}/trials.csv",
        policy=GRASP["policy"],
        run=grasp_runs(),
        rep=grasp_reps(),
        method=GRASP["methods"],
    )


def grasping_targets():
    """The table and the figure (for the Snakefile's rule all)."""
    return [
        "results/grasping.csv",
        "results/figures/fig9_grasping.png",
        "results/figures/fig9_grasping.pdf",
        "results/figures/fig9_grasping_summary.csv",
    ]
