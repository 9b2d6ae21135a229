# Config validation, wildcard constraints and input functions shared by every rule file.
import importlib.util
import sys
from pathlib import Path

from snakemake.utils import validate

# The workflow's own package, importable even before `pip install -e .`.
sys.path.insert(0, str(Path(workflow.basedir).resolve()))
from actvh.config_check import check_config  # noqa: E402
from actvh.dataset import catalogue, split_run  # noqa: E402


validate(config, schema="../schemas/config.schema.yaml", set_default=True)
check_config(config)

CATALOGUE = catalogue(config["custom_objects"])
ALL_OBJECTS = sorted(CATALOGUE)
TEST_RUNS = list(config["test_objects"])
TEST_OBJECTS = sorted({split_run(r)[0] for r in TEST_RUNS})
TRAIN_OBJECTS = list(config["train_objects"])
SPLIT_OBJECTS = sorted(set(TRAIN_OBJECTS) | set(TEST_OBJECTS))
MANIFEST_OBJECTS = ALL_OBJECTS if config["dataset"]["manifest_objects"] == "all" else SPLIT_OBJECTS


# The software environment of every rule (used with --sdm conda; see workflow/envs/actvh.yaml).
CONDA_ENV = "../envs/actvh.yaml"


wildcard_constraints:
    object="[A-Za-z0-9_.-]+",
    run="[A-Za-z0-9_.-]+(@[a-z0-9]+)?",
    rep="[0-9]+",


def object_source(wildcards):
    """The mesh file of an object, so that editing a custom mesh reruns its dataset job."""
    return str(CATALOGUE[wildcards.object][1])


def train_samples(wildcards=None):
    """samples.npz of every training object."""
    return expand("results/dataset/{object}/samples.npz", object=TRAIN_OBJECTS)


def all_targets():
    """Everything `snakemake` builds by default; grows as the stages land."""
    targets = ["results/dataset/manifest.csv"]
    targets += expand("results/dataset/{object}/samples.npz", object=SPLIT_OBJECTS)
    return targets
