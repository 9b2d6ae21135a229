"""Start-up checks of the configuration (actvh.pipeline.config_check) that the schema cannot express."""

import shutil
from pathlib import Path

import pytest
import yaml

from actvh.pipeline.config_check import (
    ConfigError, check_config, check_lists, check_pretrained, load_config, resolve_custom_objects, resolve_pretrained,
)


@pytest.fixture
def shipped(repo):
    return repo / "models" / "igr_default" / "model.pt"


@pytest.fixture
def default_igr(repo):
    return load_config(repo / "config" / "config.yaml")["igr"]


def _merged(repo, *names):
    """config/config.yaml with config/<name> on top, as snakemake --configfile merges them (nested blocks
    key by key), validated with the schema's defaults filled in."""
    from snakemake.utils import update_config, validate

    cfg = yaml.safe_load((repo / "config" / "config.yaml").read_text())
    for name in names:
        update_config(cfg, yaml.safe_load((repo / "config" / name).read_text()))
    validate(cfg, str(repo / "workflow" / "schemas" / "config.schema.yaml"), set_default=True)
    return cfg


def test_pretrained_relative_path_is_read_from_the_working_directory_then_the_workflow(tmp_path, repo):
    rel = "models/igr_default/model.pt"
    # not in the working directory (--directory tmp_path): the workflow folder's copy
    assert resolve_pretrained(rel, tmp_path, repo) == repo / rel
    # in the working directory: that one, as written
    (tmp_path / "models" / "igr_default").mkdir(parents=True)
    shutil.copy(repo / rel, tmp_path / rel)
    assert str(resolve_pretrained(rel, tmp_path, repo)) == rel
    assert resolve_pretrained(None, tmp_path, repo) is None


def test_custom_mesh_paths_are_read_from_the_working_directory_then_the_workflow(tmp_path, repo):
    rel = "data/own_objects/own_mug.ply"
    custom = {"own_mug": rel, "ghost": "ghost.stl", "abs": "/no/such.stl"}
    # not in the working directory (--directory tmp_path): the workflow folder's file; others as written
    assert resolve_custom_objects(custom, tmp_path, repo) == {**custom, "own_mug": str(repo / rel)}
    # in the working directory: that one, as written
    (tmp_path / "data" / "own_objects").mkdir(parents=True)
    shutil.copy(repo / rel, tmp_path / rel)
    assert resolve_custom_objects(custom, tmp_path, repo) == custom


def test_a_missing_pretrained_names_the_key_and_the_folders(tmp_path, repo):
    with pytest.raises(ConfigError) as err:
        resolve_pretrained("models/mine.pt", tmp_path / "work", repo)
    text = str(err.value)
    assert "igr.pretrained" in text and "models/mine.pt" in text
    assert str(tmp_path / "work") in text and str(repo) in text and "--directory" in text
    with pytest.raises(ConfigError, match="igr.pretrained: checkpoint '/no/such.pt' does not exist"):
        resolve_pretrained("/no/such.pt", tmp_path, repo)


def test_a_truncated_checkpoint_is_named_not_torch_s_raw_error(tmp_path, shipped, default_igr):
    bad = tmp_path / "model.pt"
    bad.write_bytes(shipped.read_bytes()[:4096])
    with pytest.raises(ConfigError,
                       match=r"igr.pretrained: .*model.pt' cannot be read as a torch checkpoint.*truncated"):
        check_pretrained(bad, default_igr)


def test_a_checkpoint_of_another_network_says_what_to_set(shipped, repo):
    quick = yaml.safe_load((repo / "config" / "quick.yaml").read_text())["igr"]
    with pytest.raises(ConfigError) as err:
        check_pretrained(shipped, quick)
    text = str(err.value)
    assert "igr.width: checkpoint 192, config 128" in text
    assert "Set igr: {latent_size: 128, width: 192, depth: 6, skip_in: [3]}" in text
    assert "igr.pretrained: null" in text


def test_the_shipped_checkpoint_fits_the_default_network(shipped, default_igr):
    check_pretrained(shipped, default_igr)


def _default(repo, **change):
    cfg = yaml.safe_load((repo / "config" / "config.yaml").read_text())
    for key, value in change.items():
        if isinstance(value, dict):
            cfg[key] = {**cfg.get(key, {}), **value}
        else:
            cfg[key] = value
    return cfg


@pytest.mark.parametrize("change, message", [
    ({"policies": []}, "policies: is empty"),
    ({"test_objects": []}, "test_objects: is empty"),
    ({"methods": []}, "methods: is empty"),
    ({"methods": ["bpa", "hull"]}, "methods: ['bpa', 'hull'] lack 'igr': Fig. 7"),
    ({"methods": ["igr", "bpa"]}, "grasping.methods: ['hull'] are not in methods"),
    ({"policies": ["random"]}, "figures.mesh_policy: 'actvh' is not in policies ['random']"),
    ({"policies": ["random"]}, "grasping.policy: 'actvh' is not in policies"),
    ({"train_objects": []}, "train_objects: is empty and igr.pretrained is not set"),
    ({"figures": {"sequence_run": "013_apple"}}, "figures.sequence_run: '013_apple' is not in test_objects"),
    ({"figures": {"mesh_runs": ["013_apple"]}}, "figures.mesh_runs: '013_apple' is not in test_objects"),
    ({"repetitions": 1, "figures": {"mesh_rep": "2"}}, "figures.mesh_rep: '2' is not a repetition folder"),
    ({"policy_repetitions": {"nobody": 1}}, "policy_repetitions.nobody: 'nobody' is neither in policies"),
    ({"policy_repetitions": {"oracle": 4}}, "policy_repetitions.oracle: 4 exceeds repetitions = 3"),
    ({"policy_repetitions": {"actvh": 1}}, "grasping.repetitions: 3 exceeds policy_repetitions.actvh = 1"),
    ({"policy_repetitions": {"actvh": 1}, "figures": {"mesh_rep": "1"}},
     "figures.mesh_rep: '1' is not a repetition folder of figures.mesh_policy 'actvh'"),
    ({"touches": 3}, "figures.summary_touches: [5] exceed touches = 3"),
    ({"touches": 3, "grasping": {"touches": [0, 4]}}, "grasping.touches: [4] exceed touches = 3"),
    ({"grasping": {"objects": ["013_apple"]}}, "grasping.objects: ['013_apple'] are not in test_objects"),
    ({"long_exploration": {"runs": ["003_cracker_box"], "folder": "random"}}, "long_exploration.folder: 'random'"),
    ({"long_exploration": {"runs": ["nothing_here"]}}, "long_exploration.runs: unknown object 'nothing_here'"),
    ({"long_exploration": {"runs": ["013_apple"]}}, "long_exploration.runs: '013_apple' is of the family"),
])
def test_lists_that_cannot_work_are_named(repo, change, message):
    cfg = _default(repo, **change)
    with pytest.raises(ConfigError) as err:
        check_config(cfg)
    assert message in str(err.value)


def test_the_overlays_on_the_default_config_are_valid(repo):
    """config/paper.yaml and config/fast.yaml are used on top of config/config.yaml (snakemake
    --configfile config/config.yaml config/X.yaml, nested blocks merged key by key): each merge passes
    the schema and the start-up checks, and fast.yaml changes only the completion's work."""
    from snakemake.utils import update_config, validate

    schema = str(repo / "workflow" / "schemas" / "config.schema.yaml")
    merged = {}
    for name in ("paper.yaml", "fast.yaml"):
        cfg = yaml.safe_load((repo / "config" / "config.yaml").read_text())
        update_config(cfg, yaml.safe_load((repo / "config" / name).read_text()))
        validate(cfg, schema, set_default=True)
        assert check_lists(cfg) == []
        merged[name] = cfg
    default = yaml.safe_load((repo / "config" / "config.yaml").read_text())
    validate(default, schema, set_default=True)
    fast = merged["fast.yaml"]
    dc, fc = default["igr"]["completion"], fast["igr"]["completion"]
    changed = {k for k in dc if dc[k] != fc[k]}
    assert changed == {"steps", "points_per_step", "free_space_points_per_step"}
    assert {k: v for k, v in fast.items() if k != "igr"} == {k: v for k, v in default.items() if k != "igr"}
    # half the points per step (cloud, Eikonal and free space) and, at k = 0, half the steps too
    assert fc["points_per_step"] * 2 == dc["points_per_step"] and fc["steps"] * 2 == dc["steps"]
    assert fc["free_space_points_per_step"] * 2 == dc["free_space_points_per_step"]


@pytest.mark.parametrize("name", sorted(p.name for p in (Path(__file__).resolve().parents[1] / "config"
                                                       / "ablations").glob("*.yaml")))
def test_each_ablation_changes_a_setting_and_not_the_network(repo, name):
    """config/ablations/*.yaml (config/ablations/README.md) merge onto config/config.yaml and pass the schema and
    the start-up checks; each changes at least one setting, and none changes the training (so the default run's
    network can be reused) or the study's lists (so the episodes pair)."""
    from snakemake.utils import update_config, validate

    schema = str(repo / "workflow" / "schemas" / "config.schema.yaml")
    default = yaml.safe_load((repo / "config" / "config.yaml").read_text())
    cfg = yaml.safe_load((repo / "config" / "config.yaml").read_text())
    update_config(cfg, yaml.safe_load((repo / "config" / "ablations" / name).read_text()))
    validate(default, schema, set_default=True)
    validate(cfg, schema, set_default=True)
    assert check_lists(cfg) == []
    before = dict(_leaves(default))
    changed = {path for path, value in _leaves(cfg) if before.get(path) != value}
    assert changed, f"{name} changes nothing"
    assert all(path[:2] == ("igr", "completion") or path[0] == "episodes" for path in changed), sorted(changed)
    assert {k: cfg[k] for k in ("train_objects", "test_objects", "touches", "repetitions", "policies")} == \
        {k: default[k] for k in ("train_objects", "test_objects", "touches", "repetitions", "policies")}


def test_the_shipped_configs_pass(repo):
    assert check_lists(yaml.safe_load((repo / "config" / "config.yaml").read_text())) == []
    quick = _merged(repo, "quick.yaml")
    check_config(quick)
    assert check_lists(quick) == []
    assert check_lists(_default(repo, train_objects=[], igr={"pretrained": "models/igr_default/model.pt"})) == []


#: what config/quick.yaml may set: the study's lists and sizes (key paths; a block name allows all its keys)
QUICK_SIZES = {"train_objects", "test_objects", "validation_objects", "dataset.samples_per_mesh", "dataset.rotations",
               "dataset.manifest_objects", "igr.latent_size", "igr.width", "igr.depth", "igr.skip_in", "igr.epochs",
               "igr.shapes_per_batch", "igr.points_pool", "igr.lr_step_epochs", "touches", "repetitions", "policies",
               "episodes.gpis.resolution", "episodes.gpis.gpis.max_points", "long_exploration.runs",
               "method_params.gpis.max_points", "metrics.chamfer_samples", "figures", "sim.collision", "grasping",
               "resources"}


def _leaves(block, path=()):
    for key, value in block.items():
        if isinstance(value, dict) and value:
            yield from _leaves(value, (*path, key))
        else:
            yield (*path, key), value


def test_the_quick_config_only_shrinks_the_study(repo):
    """config/quick.yaml is an overlay on config/config.yaml that sets sizes only: the quick run and CI run the
    default science (completion, policies, how the network is evaluated)."""
    quick = yaml.safe_load((repo / "config" / "quick.yaml").read_text())
    science = [".".join(p) for p, _ in _leaves(quick)
               if not any(".".join(p[:n]) in QUICK_SIZES for n in range(1, len(p) + 1))]
    assert not science, f"config/quick.yaml sets keys that are not sizes: {science}"
    merged, default = _merged(repo, "quick.yaml"), _merged(repo)
    assert merged["igr"]["completion"] == default["igr"]["completion"]
    assert merged["episodes"]["actvh"] == default["episodes"]["actvh"]
    assert {k: merged["igr"][k] for k in ("blas", "grid")} == {k: default["igr"][k] for k in ("blas", "grid")}


#: what config/config.yaml holds at the schema's default value: keys that define the study
STUDY_KEYS = {"touches", "repetitions", "policy_repetitions", "methods", "long_exploration", "policy_methods",
              "figures", "grasping", "resources"}


def test_the_default_config_holds_the_study_and_the_schema_the_science(repo):
    """One meaning of default: a value of config/config.yaml equal to the schema's default is a key that defines
    the study (STUDY_KEYS); the science is the schema's."""
    config = yaml.safe_load((repo / "config" / "config.yaml").read_text())
    defaults = load_config(None, workflow=False)
    same = []
    for path, value in _leaves(config):
        block = defaults
        for key in path:
            block = block.get(key, {}) if isinstance(block, dict) else {}
        if value == block and path[0] not in STUDY_KEYS:
            same.append(".".join(path))
    assert not same, f"config/config.yaml repeats the schema's defaults: {same}"


@pytest.mark.parametrize("overlay", ["paper.yaml", "fast.yaml", "quick.yaml", "validation.yaml", "unseen.yaml",
                                     "ablations/warm_start.yaml"])
def test_layers_merge_as_snakemake_merges_them(repo, overlay):
    """load_config([A, B]) (the benchmarks' and one-step callers' merge) gives what snakemake --configfile A B
    gives: nested blocks key by key, the schema's defaults filled in."""
    ours = load_config([repo / "config" / "config.yaml", repo / "config" / overlay])
    assert ours == _merged(repo, overlay)
    assert ours != load_config(repo / "config" / "config.yaml")


def test_a_bad_layer_is_named_with_the_key(tmp_path, repo):
    bad = tmp_path / "bad.yaml"
    bad.write_text("igr:\n  completion:\n    steps: many\n")
    with pytest.raises(ConfigError, match=r"bad\.yaml.*\n.*igr\.completion\.steps: 'many'"):
        load_config([repo / "config" / "config.yaml", bad])
    with pytest.raises(ConfigError, match=r"missing\.yaml does not exist"):
        load_config([repo / "config" / "config.yaml", tmp_path / "missing.yaml"])
