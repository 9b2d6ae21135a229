"""The IGR shape prior of Act-VH (paper section III-B): a multi-shape implicit geometric
regularisation network (auto-decoder), its training, and shape completion with shape samples
by latent optimisation. See ``docs/igr.md``.

One concept per module: ``network`` (the net, :class:`IGRModel`, :func:`load_model`), ``tape`` (the
manual gradient's pass and :class:`~actvh.igr.tape.GradientTape`), ``loss`` (the IGR loss, by
autograd and by hand), ``numerics`` (denormal flushing, the products' library), ``precision`` (bf16 or
fp32), ``adam``, ``settings`` (the completion's settings, one object), ``complete`` (the latent
optimisation), ``grid`` (the SDF grid, meshes, occupancy),
``train``; the frame is :mod:`actvh.core.frame`.

Public API (``docs/architecture.md``): :func:`load_model`, :func:`complete` (with :class:`Observation`,
:class:`Start`, :class:`FreeSegments`, :class:`CompletionSettings`), :class:`Completion`,
:class:`NormFrame`, :func:`reconstruct_mesh`, :func:`occupancy_grids`, :class:`NoSurfaceError`,
:func:`train`, :class:`IGRModel`, :class:`IGRNetwork`, :func:`gradient`, :func:`igr_loss`.
"""

from actvh.core.frame import NormFrame

from . import precision
from .complete import Completion, FreeSegments, Observation, Start, complete, estimate_normals
from .grid import (NoSurfaceError, grid_points, mean_sdf_grid, mesh_from_sdf, occupancy_grids, reconstruct_mesh,
                   sdf_grid)
from .loss import LossWeights, igr_loss
from .network import IGRModel, IGRNetwork, build_network, gradient, load_model
from .numerics import denormals_flushed
from .settings import CompletionSettings
from .train import load_training_samples, train

__all__ = [
    "Completion", "CompletionSettings", "FreeSegments", "NoSurfaceError", "NormFrame", "Observation", "Start",
    "complete", "estimate_normals", "grid_points", "mean_sdf_grid",
    "occupancy_grids", "mesh_from_sdf", "reconstruct_mesh", "sdf_grid", "LossWeights", "igr_loss", "IGRModel",
    "IGRNetwork", "build_network", "denormals_flushed", "gradient", "load_model", "load_training_samples", "train",
]
