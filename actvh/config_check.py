"""Checks of the configuration that a JSON schema cannot express (run before any job starts)."""

from __future__ import annotations

import copy
from pathlib import Path

from actvh.dataset import MESH_SUFFIXES, ObjectError, catalogue, check_split
from actvh.rotations import rotation_matrix


class ConfigError(ValueError):
    """The configuration is wrong; the message names the key."""


def check_config(config: dict) -> None:
    """Raise ConfigError listing every problem: unknown objects, family leakage, bad rotations,
    custom mesh files that are missing or of an unknown type."""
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
    problems += check_split(config.get("train_objects", []), config.get("test_objects", []), known)
    for label in config.get("dataset", {}).get("rotations", []):
        try:
            rotation_matrix(label)
        except ValueError as exc:
            problems.append(f"dataset.rotations: {exc}")
    if problems:
        raise ConfigError("invalid configuration:\n  " + "\n  ".join(problems))


#: the workflow's config schema, the one source of every default (found next to the package: a
#: source checkout or an editable install)
SCHEMA_PATH = Path(__file__).resolve().parents[1] / "workflow" / "schemas" / "config.schema.yaml"


def load_config(path: str | Path | None, schema_path: str | Path | None = None) -> dict:
    """A config YAML validated against the workflow's schema, with every default filled in (as
    ``snakemake.utils.validate(config, schema, set_default=True)`` does, without importing Snakemake).

    path : the YAML file, or None for the schema's defaults alone. Raises :class:`ConfigError` naming
    the file and the key (``igr.completion.steps: 'x' is not of type 'integer'``) for a file that is
    missing, not a mapping, or does not match the schema.
    """
    import jsonschema
    import yaml
    from jsonschema import validators

    schema_path = Path(schema_path) if schema_path is not None else SCHEMA_PATH
    if not schema_path.is_file():
        raise ConfigError(f"config schema {schema_path} not found (run from a source checkout or an editable "
                          "install, or pass the schema's path)")
    schema = yaml.safe_load(schema_path.read_text())
    config: dict = {}
    if path is not None:
        path = Path(path)
        if not path.is_file():
            raise ConfigError(f"config file {path} does not exist")
        try:
            config = yaml.safe_load(path.read_text()) or {}
        except yaml.YAMLError as exc:
            raise ConfigError(f"config file {path} is not valid YAML: {exc}") from exc
        if not isinstance(config, dict):
            raise ConfigError(f"config file {path} must hold a mapping of keys, got {type(config).__name__}")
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
        where = path if path is not None else "the defaults"
        lines = [f"{'.'.join(str(p) for p in e.absolute_path) or '(top level)'}: {e.message}" for e in errors]
        raise ConfigError(f"invalid configuration {where} (schema {schema_path}):\n  " + "\n  ".join(lines))
    return config
