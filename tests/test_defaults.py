"""Every default of the library equals the schema's (workflow/schemas/config.schema.yaml), so a
library call without a config behaves as the workflow with an empty config does."""

import importlib
import inspect

import pytest
import yaml

from actvh.episode import run as episode
from actvh.shape import gpis, touch_cloud, uncertainty
from actvh.core import metrics
from actvh.methods import available_methods, get_method
from actvh.policies import actvh as actvh_policy
from actvh.policies import gpis_policy, oracle, random_policy

# (actvh.igr exports functions called complete and train, so import the modules by name)
igr_settings = importlib.import_module("actvh.igr.settings")
igr_network = importlib.import_module("actvh.igr.network")
igr_train = importlib.import_module("actvh.igr.train")


@pytest.fixture
def schema(repo):
    return yaml.safe_load((repo / "workflow/schemas/config.schema.yaml").read_text())["properties"]


def schema_defaults(node: dict) -> dict:
    """The defaults of an object node of the schema, nested objects as dicts."""
    out = {}
    for key, sub in (node.get("properties") or {}).items():
        if sub.get("type") == "object" and "properties" in sub:
            out[key] = schema_defaults(sub)
        else:
            assert "default" in sub, f"schema key {key} has no default"
            out[key] = sub["default"]
    return out


def assert_same(library: dict, schema_block: dict, where: str, library_only=()):
    """Every library key is in the schema with the same default, and the other way round."""
    lib = {k: v for k, v in library.items() if k not in library_only}
    assert set(lib) == set(schema_block), f"{where}: keys only in the library " \
                                          f"{sorted(set(lib) - set(schema_block))}, " \
                                          f"only in the schema {sorted(set(schema_block) - set(lib))}"
    for k in lib:
        a, b = lib[k], schema_block[k]
        a = list(a) if isinstance(a, tuple) else a
        assert a == b, f"{where}.{k}: library {a!r}, schema {b!r}"


def test_metrics_and_touch_disc(schema):
    assert_same(metrics.DEFAULTS, schema_defaults(schema["metrics"]), "metrics")
    assert_same(touch_cloud.DEFAULTS, schema_defaults(schema["episodes"])["touch_disc"], "episodes.touch_disc",
                library_only=("min_points",))


def test_igr_network_training_and_completion(schema):
    igr = schema_defaults(schema["igr"])
    net = {k: igr[k] for k in igr_network.NETWORK_KEYS}
    assert_same(igr_network.NETWORK_DEFAULTS, net, "igr (network)")
    signature = inspect.signature(igr_network.IGRNetwork.__init__).parameters
    assert_same({k: signature[k].default for k in igr_network.NETWORK_KEYS}, net, "IGRNetwork.__init__")
    train = {k: v for k, v in igr.items() if k in igr_train.TRAIN_DEFAULTS}
    assert_same(igr_train.TRAIN_DEFAULTS, train, "igr (training)")
    jobs = {"completion", "pretrained", "blas", "grid"}  # not training settings
    assert set(igr) - set(igr_train.TRAIN_DEFAULTS) - set(igr_network.NETWORK_DEFAULTS) == jobs
    from actvh.igr import numerics as blas

    assert igr["blas"] == blas.DEFAULT and igr["grid"] == igr_network.GRID_DEFAULT
    assert_same(igr_settings.COMPLETION_DEFAULTS, igr["completion"], "igr.completion")


def test_episodes_and_policies(schema):
    ep = schema_defaults(schema["episodes"])
    policies = {"actvh": actvh_policy.DEFAULTS, "random": random_policy.DEFAULTS, "gpis": gpis_policy.DEFAULTS,
                "random_free": random_policy.FREE_DEFAULTS, "actvh_paper": actvh_policy.PAPER_DEFAULTS,
                "oracle": oracle.DEFAULTS}
    assert_same(episode.DEFAULTS, {k: v for k, v in ep.items() if k not in set(policies)}, "episodes")
    for name, defaults in policies.items():
        assert_same(defaults, ep[name], f"episodes.{name}")
    from actvh.policies import BUILTIN_POLICIES

    assert {n: c.defaults for n, c in BUILTIN_POLICIES.items()} == policies  # every built-in, its own defaults
    assert set(uncertainty.DEFAULTS) <= set(actvh_policy.DEFAULTS)


def test_methods(schema):
    block = schema_defaults(schema["method_params"])
    for name in available_methods():
        assert_same(get_method(name).params, block[name], f"method_params.{name}")
    assert_same(gpis.DEFAULTS, block["gpis"], "method_params.gpis (actvh.shape.gpis)")
