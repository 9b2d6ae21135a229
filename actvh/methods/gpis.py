"""Gaussian-process implicit surface (:mod:`actvh.shape.gpis`): zero level set of the GP mean, 100^3 grid."""

from __future__ import annotations

import numpy as np
import trimesh

from actvh.shape.gpis import DEFAULTS as GPIS_DEFAULTS
from actvh.shape.gpis import GPISError, fit_gpis
from actvh.methods import MethodFailed

DEFAULTS = dict(GPIS_DEFAULTS)


def CLOUD_ONLY(params: dict) -> bool:  # noqa: N802 (the methods' flag, see actvh.methods)
    """Only the "random" subsample uses the seed (seed + k); the optimiser has no restarts."""
    return params.get("subsample", "uniform") == "uniform"


def reconstruct(points_m: np.ndarray, normals_m: np.ndarray, params: dict, context: dict) -> trimesh.Trimesh:
    """points_m (n, 3) metres, normals_m (n, 3) unit outward -> mesh in metres."""
    try:
        model = fit_gpis(points_m, normals_m, seed=int(context.get("seed", 0)), **params)
        return model.mesh()
    except GPISError as err:
        raise MethodFailed(str(err)) from err
