"""Checks of the configuration that a JSON schema cannot express (run before any job starts)."""

from __future__ import annotations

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
