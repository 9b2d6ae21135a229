"""Checks of the configuration that a JSON schema cannot express (run before any job starts)."""

from __future__ import annotations

from pathlib import Path

from actvh.dataset import MESH_SUFFIXES, ObjectError, catalogue, check_split
from actvh.rotations import rotation_matrix


class ConfigError(ValueError):
    """The configuration is wrong; the message names the key."""


def resolve_pretrained(pretrained: str | None, workdir: str | Path, workflow_dir: str | Path | None = None) -> Path | None:
    """The file ``igr.pretrained`` names, or None when it is not set.

    A relative path is read from the working directory (``workdir``, where ``--directory`` points),
    and, when it is not there, from the workflow's own folder (``workflow_dir``, where
    ``models/igr_default/`` ships), so that the README's ``igr.pretrained: models/igr_default/model.pt``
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


def check_pretrained(path: str | Path, igr_config: dict) -> None:
    """ConfigError unless ``path`` is an IGR checkpoint that loads into the network of ``igr_config``
    (the ``igr:`` block); a mismatch lists the keys with the checkpoint's values to set."""
    import torch

    from actvh.igr.network import NETWORK_KEYS, load_model, network_config

    path = Path(path)
    try:
        ckpt = torch.load(path, map_location="cpu", weights_only=False)
    except Exception as exc:  # torch raises RuntimeError, EOFError, UnpicklingError, ... for a bad file
        raise ConfigError(
            f"igr.pretrained: {str(path)!r} cannot be read as a torch checkpoint ({type(exc).__name__}: "
            f"{str(exc).splitlines()[0] if str(exc) else 'no detail'}); is the file truncated or not a model.pt? "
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
