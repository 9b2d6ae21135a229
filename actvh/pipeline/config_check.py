"""Checks of the configuration that a JSON schema cannot express (run before any job starts)."""

from __future__ import annotations

import copy
from pathlib import Path

from actvh.data.dataset import MESH_SUFFIXES, ObjectError, catalogue, check_split, family, split_run
from actvh.pipeline.provenance import POLICY_BLOCKS
from actvh.core.rotations import rotation_matrix
from actvh.core.files import DamagedFile, check_torch_file


class ConfigError(ValueError):
    """The configuration is wrong; the message names the key."""


def resolve_pretrained(pretrained: str | None, workdir: str | Path,
                       workflow_dir: str | Path | None = None) -> Path | None:
    """The file ``igr.pretrained`` names, or None when it is not set.

    A relative path is read from the working directory (``workdir``, where ``--directory`` points),
    and, when it is not there, from the workflow's own folder (``workflow_dir``, where
    ``models/igr_default/`` ships), so that docs/running.md's ``igr.pretrained: models/igr_default/model.pt``
    also works with ``--directory``. ConfigError names the key and every folder looked in.
    """
    if not pretrained:
        return None
    path = Path(pretrained).expanduser()
    if path.is_absolute():
        if path.is_file():
            return path
        raise ConfigError(f"igr.pretrained: checkpoint {str(path)!r} does not exist")
    tried = [Path(workdir).resolve()]
    if workflow_dir is not None and Path(workflow_dir).resolve() not in tried:
        tried.append(Path(workflow_dir).resolve())
    if (tried[0] / path).is_file():
        return path  # as written: the same input path for Snakemake as before
    for folder in tried[1:]:
        if (folder / path).is_file():
            return folder / path
    where = " nor in the workflow folder ".join(str(f) for f in tried)
    raise ConfigError(
        f"igr.pretrained: checkpoint {str(path)!r} does not exist in the working directory {where} "
        f"(a relative path is read from the working directory, which --directory sets); give an "
        f"absolute path, or set igr.pretrained: null to train the model")


def resolve_custom_objects(custom_objects: dict[str, str], workdir: str | Path,
                           workflow_dir: str | Path | None = None) -> dict[str, str]:
    """``custom_objects`` with each relative mesh path that is not in the working directory (``workdir``)
    but is in the workflow's folder (``workflow_dir``, where ``data/own_objects/`` ships) replaced by
    that file's path, as :func:`resolve_pretrained` does for the checkpoint; every other entry as
    written (a missing file is reported by :func:`check_config`)."""
    out = {}
    for name, path in custom_objects.items():
        p = Path(path).expanduser()
        if (not p.is_absolute() and not (Path(workdir) / p).is_file() and workflow_dir is not None
                and (Path(workflow_dir) / p).is_file()):
            out[name] = str(Path(workflow_dir).resolve() / p)
        else:
            out[name] = path
    return out


def _first_sentence(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()[0] if str(exc).strip() else "no detail"
    return text.split(". ")[0].rstrip(".")


def check_pretrained(path: str | Path, igr_config: dict) -> None:
    """ConfigError unless ``path`` is an IGR checkpoint that loads into the network of ``igr_config``
    (the ``igr:`` block); a mismatch lists the keys with the checkpoint's values to set."""
    import torch

    from actvh.igr.network import NETWORK_KEYS, load_model, network_config  # torch only for a pretrained model

    path = Path(path)
    try:
        check_torch_file(path, fix=None)
    except DamagedFile as exc:
        raise ConfigError(f"igr.pretrained: {str(path)!r} cannot be read as a torch checkpoint (it {exc.problem}); "
                          f"is the file truncated or not a model.pt? "
                          f"Copy it again, or set igr.pretrained: null to train the model") from None
    try:
        ckpt = torch.load(path, map_location="cpu", weights_only=False)
    except Exception as exc:  # torch raises RuntimeError, EOFError, UnpicklingError, ... for a bad file
        raise ConfigError(
            f"igr.pretrained: {str(path)!r} cannot be read as a torch checkpoint ({type(exc).__name__}: "
            f"{_first_sentence(exc)}); is the file truncated or not a model.pt? "
            f"Copy it again, or set igr.pretrained: null to train the model") from exc
    if not isinstance(ckpt, dict) or "network" not in ckpt or "latents" not in ckpt:
        raise ConfigError(f"igr.pretrained: {str(path)!r} is not an IGR checkpoint of actvh.igr.train "
                          f"(no 'network'/'latents' entries)")
    have = network_config(ckpt.get("config", {}))
    want = network_config(igr_config)
    bad = [k for k in NETWORK_KEYS if have[k] != want[k]]
    if bad:
        differ = "; ".join(f"igr.{k}: checkpoint {have[k]!r}, config {want[k]!r}" for k in bad)
        fix = ", ".join(f"{k}: {have[k]!r}" for k in bad)
        raise ConfigError(
            f"igr.pretrained: the network of {str(path)!r} is not the configured one ({differ}). "
            f"Set igr: {{{fix}}} to use this checkpoint, or set igr.pretrained: null to train a network "
            f"of the configured size")
    try:
        load_model(path, igr_config)
    except ValueError as exc:
        raise ConfigError(f"igr.pretrained: {exc}") from exc


def check_trained_model(path: str | Path = "results/igr/model.pt") -> None:
    """ConfigError when the trained model the episodes would use (``results/igr/model.pt``, relative to
    the working directory) exists but is damaged (:func:`actvh.core.files.check_torch_file`, no torch
    import): checked while planning, before any episode job deletes its finished outputs. A missing
    file is no problem (the training rule makes it)."""
    path = Path(path)
    if not path.is_file():
        return
    try:
        check_torch_file(path, fix=None)
    except DamagedFile as exc:
        raise ConfigError(
            f"{path} {exc.problem}: the episodes cannot use it and nothing was run. Delete it and start the "
            f"same command again with `-R {path}` added: training rebuilds it (resuming from "
            f"{path.with_name('checkpoint.pt')} when that is whole) and the episodes rerun") from None


def _integer_type(sub: dict) -> bool:
    t = sub.get("type")
    return t == "integer" or (isinstance(t, list) and "integer" in t and "number" not in t)


def _integers(value, sub):
    if not isinstance(sub, dict):
        return value
    if isinstance(value, float) and value.is_integer() and _integer_type(sub):
        return int(value)
    if isinstance(value, dict):
        props, extra = sub.get("properties", {}), sub.get("additionalProperties")
        for key, v in value.items():
            s = props.get(key, extra if isinstance(extra, dict) else None)
            if s is not None:
                value[key] = _integers(v, s)
    elif isinstance(value, list) and isinstance(sub.get("items"), dict):
        value[:] = [_integers(v, sub["items"]) for v in value]
    return value


def normalise_integers(config: dict, schema: dict | None = None) -> dict:
    """``config`` with every whole float at a key whose schema type is ``integer`` made an int, in place
    (``touches: 2.0`` -> 2, as the schema already accepts it): the rules' params then equal those of a
    run with ``touches: 2`` and a finished run is not replanned. ``schema``: the workflow's
    (:data:`SCHEMA_PATH`) by default. Keys of type ``number`` are left as written."""
    import yaml

    if schema is None:
        schema = yaml.safe_load(SCHEMA_PATH.read_text())
    return _integers(config, schema)


def check_config(config: dict) -> None:
    """Raise ConfigError listing every problem: unknown objects, family leakage between the training,
    validation and test objects, bad rotations, custom mesh files that are missing or of an unknown type."""
    problems = []
    for name, path in config.get("custom_objects", {}).items():
        p = Path(path)
        if p.suffix.lower() not in MESH_SUFFIXES:
            problems.append(f"custom_objects.{name}: {path!r} must be a .stl, .obj or .ply file")
        elif not p.is_file():
            problems.append(f"custom_objects.{name}: mesh file {path!r} does not exist")
    try:
        known = set(catalogue(config.get("custom_objects")))
    except ObjectError as exc:
        raise ConfigError(str(exc)) from exc
    problems += check_split(config.get("train_objects", []), config.get("test_objects", []), known,
                            config.get("validation_objects", []))
    for label in config.get("dataset", {}).get("rotations", []):
        try:
            rotation_matrix(label)
        except ValueError as exc:
            problems.append(f"dataset.rotations: {exc}")
    problems += check_lists(config, known)
    if problems:
        raise ConfigError("invalid configuration:\n  " + "\n  ".join(problems))


def check_lists(config: dict, known: set[str] | None = None) -> list[str]:
    """Problems with lists that must agree with each other (each names its key): what the rules
    and figures ask for must be what the episodes and methods make. Empty lists that cannot work
    (``policies``, ``test_objects``, ``methods``) are also the schema's ``minItems``; they are
    repeated here for callers that do not validate against the schema."""
    problems = []
    policies = list(config.get("policies", []))
    tests = list(config.get("test_objects", []))
    methods = list(config.get("methods", []))
    igr = config.get("igr", {})
    touches = int(config.get("touches", 5))
    reps = int(config.get("repetitions", 3))
    for key, value in (("policies", policies), ("test_objects", tests), ("methods", methods)):
        if not value:
            problems.append(f"{key}: is empty; nothing would be run or scored "
                            "(results/metrics.csv would lose its rows)")
    if not config.get("train_objects") and not igr.get("pretrained"):
        problems.append("train_objects: is empty and igr.pretrained is not set: there is nothing to train the "
                        "IGR shape prior on; list training objects or set igr.pretrained")
    if methods and "igr" not in methods:
        problems.append(f"methods: {methods} lack 'igr': Fig. 7 (fig7_igr_sequence) and the grasps on IGR need "
                        f"its scores (it costs little: the episodes already made its meshes); add igr")
    problems += _figure_problems(config, policies, tests, touches, reps)
    problems += _repetition_problems(config, policies, reps)
    problems += _grasping_problems(config, policies, tests, methods, touches)
    problems += _long_exploration_problems(config, tests, known)
    return problems


def _figure_problems(config: dict, policies: list, tests: list, touches: int, reps: int) -> list[str]:
    """The figures block against the policies, test runs, touches and repetitions."""
    problems = []
    figures = config.get("figures", {})
    if policies and figures.get("mesh_policy", "actvh") not in policies:
        problems.append(f"figures.mesh_policy: {figures.get('mesh_policy', 'actvh')!r} is not in policies {policies} "
                        f"(Fig. 6 and 7 show its episodes)")
    for run in figures.get("mesh_runs", []) or []:
        if run not in tests:
            problems.append(f"figures.mesh_runs: {run!r} is not in test_objects")
    if figures.get("sequence_run") and figures["sequence_run"] not in tests:
        problems.append(f"figures.sequence_run: {figures['sequence_run']!r} is not in test_objects")
    rep = str(figures.get("mesh_rep", "0"))
    if not rep.isdigit() or int(rep) >= reps:
        problems.append(f"figures.mesh_rep: {rep!r} is not a repetition folder of repetitions = {reps} (0..{reps - 1})")
    late = [k for k in figures.get("summary_touches", []) if k > touches]
    if late:
        problems.append(f"figures.summary_touches: {late} exceed touches = {touches} (no episode has them); "
                        f"set figures.summary_touches")
    return problems


def _repetition_problems(config: dict, policies: list, reps: int) -> list[str]:
    """``policy_repetitions`` against the policies and repetitions, and the mesh figures' repetition."""
    problems = []
    figures = config.get("figures", {})
    rep = str(figures.get("mesh_rep", "0"))
    policy_reps = config.get("policy_repetitions", {}) or {}
    for policy, n in policy_reps.items():
        if policy not in policies and policy not in POLICY_BLOCKS:  # a built-in not run here: nothing to do
            problems.append(f"policy_repetitions.{policy}: {policy!r} is neither in policies {policies} nor a "
                            f"built-in policy {list(POLICY_BLOCKS)}")
        elif policy in policies and int(n) > reps:
            problems.append(f"policy_repetitions.{policy}: {n} exceeds repetitions = {reps} (its episodes are "
                            f"paired with the other policies' of the same repetition)")
    name = figures.get("mesh_policy", "actvh")
    if name in policy_reps and rep.isdigit() and int(rep) >= int(policy_reps[name]):
        problems.append(f"figures.mesh_rep: {rep!r} is not a repetition folder of figures.mesh_policy {name!r} "
                        f"(policy_repetitions.{name} = {policy_reps[name]})")
    return problems


def _grasping_problems(config: dict, policies: list, tests: list, methods: list, touches: int) -> list[str]:
    """The grasping block against the policies, methods, touches, repetitions and test runs."""
    problems = []
    policy_reps = config.get("policy_repetitions", {}) or {}
    grasping = config.get("grasping", {})
    if policies and grasping.get("policy", "actvh") not in policies:
        problems.append(f"grasping.policy: {grasping.get('policy', 'actvh')!r} is not in policies {policies}")
    missing = [m for m in grasping.get("methods", []) if m not in methods]
    if methods and missing:
        problems.append(f"grasping.methods: {missing} are not in methods {methods} "
                        "(grasps are planned on their meshes)")
    late = [k for k in grasping.get("touches", []) if k > touches]
    if late:
        problems.append(f"grasping.touches: {late} exceed touches = {touches} (no episode has them); "
                        f"set grasping.touches")
    grasp_policy = grasping.get("policy", "actvh")
    if grasp_policy in policy_reps and int(grasping.get("repetitions", 3)) != 0 \
            and int(grasping.get("repetitions", 3)) > int(policy_reps[grasp_policy]):
        problems.append(f"grasping.repetitions: {grasping['repetitions']} exceeds policy_repetitions.{grasp_policy} = "
                        f"{policy_reps[grasp_policy]} (grasps use its episodes)")
    stray = [r for r in grasping.get("objects", []) if r not in tests]
    if tests and stray:
        problems.append(f"grasping.objects: {stray} are not in test_objects {tests} (grasps use their episodes)")
    return problems


def _long_exploration_problems(config: dict, tests: list, known: set[str] | None) -> list[str]:
    """The long exploration's folder and runs (known objects, none of a training family)."""
    problems = []
    long = config.get("long_exploration", {})
    if long.get("runs") and int(long.get("touches", 50)) > 0:
        folder = long.get("folder", "actvh_long")
        if folder in set(POLICY_BLOCKS) | set(config.get("policies", [])):
            problems.append(f"long_exploration.folder: {folder!r} is a policy's episode folder; choose another name")
        for run in long["runs"]:
            try:
                obj, _ = split_run(run)
            except ValueError as exc:
                problems.append(f"long_exploration.runs: {run!r}: {exc}")
                continue
            if known is not None and obj not in known:
                problems.append(f"long_exploration.runs: unknown object {obj!r} in run {run!r}")
            elif run not in tests and family(obj) in {family(t) for t in config.get("train_objects", [])}:
                problems.append(f"long_exploration.runs: {run!r} is of the family of a training object")
    return problems


#: the workflow's config schema, the one source of every default (found next to the package: a
#: source checkout or an editable install)
SCHEMA_PATH = Path(__file__).resolve().parents[2] / "workflow" / "schemas" / "config.schema.yaml"


#: top-level lists the workflow needs non-empty (schema ``minItems``) but a single step does not
WORKFLOW_LISTS = ("test_objects", "policies", "methods")


def _read_layer(path: Path) -> dict:
    """One config file's mapping; :class:`ConfigError` naming the file where it is missing or not a mapping."""
    import yaml

    if not path.is_file():
        raise ConfigError(f"config file {path} does not exist")
    try:
        layer = yaml.safe_load(path.read_text()) or {}
    except yaml.YAMLError as exc:
        raise ConfigError(f"config file {path} is not valid YAML: {exc}") from exc
    if not isinstance(layer, dict):
        raise ConfigError(f"config file {path} must hold a mapping of keys, got {type(layer).__name__}")
    return layer


def _merge(into: dict, layer: dict) -> None:
    """``layer``'s keys over ``into``'s, nested mappings key by key (as ``snakemake --configfile A B``)."""
    for key, value in layer.items():
        if isinstance(value, dict) and isinstance(into.get(key), dict):
            _merge(into[key], value)
        else:
            into[key] = copy.deepcopy(value)


def load_config(path, schema_path: str | Path | None = None, workflow: bool = True) -> dict:
    """A config YAML validated against the workflow's schema, with every default filled in (as
    ``snakemake.utils.validate(config, schema, set_default=True)`` does, without importing Snakemake).

    path : the YAML file, a list of them (overlays merged in order, nested blocks key by key, as
    ``snakemake --configfile A B`` merges them), or None for the schema's defaults alone. Raises
    :class:`ConfigError` naming the file and the key (``igr.completion.steps: 'x' is not of type
    'integer'``) for a file that is missing, not a mapping, or does not match the schema. workflow :
    False for a caller that runs one step outside the workflow (``python -m actvh next-touch``): the
    lists only the workflow uses (:data:`WORKFLOW_LISTS`: test objects, policies, methods) may then be empty.
    """
    import jsonschema
    import yaml
    from jsonschema import validators

    schema_path = Path(schema_path) if schema_path is not None else SCHEMA_PATH
    if not schema_path.is_file():
        raise ConfigError(f"config schema {schema_path} not found (run from a source checkout or an editable "
                          "install, or pass the schema's path)")
    schema = yaml.safe_load(schema_path.read_text())
    if not workflow:
        for key in WORKFLOW_LISTS:
            schema["properties"].get(key, {}).pop("minItems", None)
    paths = [] if path is None else [Path(p) for p in path] if isinstance(path, (list, tuple)) else [Path(path)]
    config: dict = {}
    for layer in paths:
        _merge(config, _read_layer(layer))
    base = validators.validator_for(schema)
    validate_properties = base.VALIDATORS["properties"]

    def set_defaults(validator, properties, instance, subschema):
        if isinstance(instance, dict):
            for key, sub in properties.items():
                if "default" in sub:
                    instance.setdefault(key, copy.deepcopy(sub["default"]))
        yield from validate_properties(validator, properties, instance, subschema)

    filling = validators.extend(base, {"properties": set_defaults})
    errors = sorted(filling(schema).iter_errors(config), key=lambda e: list(e.absolute_path))
    if errors:
        where = " + ".join(str(p) for p in paths) if paths else "the defaults"
        lines = [f"{'.'.join(str(p) for p in e.absolute_path) or '(top level)'}: {e.message}" for e in errors]
        raise ConfigError(f"invalid configuration {where} (schema {schema_path}):\n  " + "\n  ".join(lines))
    return normalise_integers(config, schema)
