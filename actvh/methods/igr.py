"""IGR: the episode's own reconstruction after k touches (``igr_k{k}.ply`` of the episode folder,
written by :mod:`actvh.episode.run` from the latent that chose the touches); nothing is recomputed."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import trimesh

from actvh.data import episode_files as files
from actvh.core.files import read_mesh
from actvh.methods import MethodFailed

DEFAULTS: dict = {}


def reconstruct(points_m: np.ndarray, normals_m: np.ndarray, params: dict, context: dict) -> trimesh.Trimesh:
    """Reads ``<episode_dir>/igr_k{k}.ply`` (metres, world frame); ``igr_k{k}.failed.json`` -> failure."""
    episode = Path(context["episode_dir"])
    k = int(context["k"])
    failed = episode / files.igr_failed(k)
    path = episode / files.igr_mesh(k)
    if failed.exists():
        try:
            reason = json.loads(failed.read_text()).get("reason", "no reason given")
        except (json.JSONDecodeError, AttributeError):
            reason = f"unreadable {failed.name}"
        raise MethodFailed(f"IGR reconstruction failed in the episode: {reason}")
    if not path.exists():
        raise MethodFailed(f"episode has neither {path.name} nor {failed.name}")
    mesh = read_mesh(path)  # read completely: a damaged file stops the job, naming it (actvh.core.files)
    return trimesh.Trimesh(mesh.vertices, mesh.faces, process=True)
