"""The IGR loss (paper section III-B; weights in ``docs/igr.md`` and the ``igr:`` config block).

    loss = mean |f(x_s)|                                   surface points x_s
         + normal_weight  * mean w(x_s) || grad f(x_s) - n(x_s) ||   w: per-point weight (1 by default)
         + eikonal_weight * mean (|| grad f(x_e) || - 1)^2    x_e: x_s + N(0, sigma^2), uniform in the box
         + latent_weight  * mean || z ||
         + free_space_weight * mean relu(r - f(x_f))           x_f: points on the finger's free paths

The last term only in completion with ``igr.completion.free_space`` (:mod:`actvh.free_space`): the
finger swept those points, so the surface is at least its radius ``r`` away. All coordinates, and
``r``, are in the normalised frame.
"""

from __future__ import annotations

import contextlib
from dataclasses import dataclass

import torch

from .network import IGRNetwork, gradient


@dataclass
class LossWeights:
    """Weights of the loss terms (protocol: normals 1.0, Eikonal 0.1, latent 1e-3 training / 0.01 completion)."""

    normal: float = 1.0
    eikonal: float = 0.1
    latent: float = 1e-3
    free_space: float = 0.0


def eikonal_points(
    surface: torch.Tensor, local_sigma: float, global_extent: float, uniform_fraction: float,
    generator: torch.Generator | None = None,
) -> torch.Tensor:
    """Eikonal sample points (B, N + M, 3): every surface point plus N(0, local_sigma^2) noise, and
    ``M = round(N * uniform_fraction)`` points uniform in ``[-global_extent, global_extent]^3`` per shape.

    surface : (B, N, 3) tensor, normalised frame.
    """
    b, n, _ = surface.shape
    near = surface + local_sigma * torch.randn(surface.shape, generator=generator, dtype=surface.dtype,
                                               device=surface.device)
    m = max(1, int(round(n * uniform_fraction)))
    far = (torch.rand((b, m, 3), generator=generator, dtype=surface.dtype, device=surface.device) * 2 - 1)
    return torch.cat([near, far * global_extent], dim=1)


def autocast_context(precision: str, device: torch.device | str = "cpu"):
    """Autocast context for ``precision`` in {"fp32", "bf16"} (bf16 autocast: about 2x faster on CPU)."""
    if precision == "fp32":
        return contextlib.nullcontext()
    if precision == "bf16":
        return torch.autocast(device_type=torch.device(device).type, dtype=torch.bfloat16)
    raise ValueError(f"igr.precision must be 'fp32' or 'bf16', got {precision!r}")


def igr_loss(
    network: IGRNetwork,
    latent: torch.Tensor,
    surface: torch.Tensor,
    normals: torch.Tensor,
    eikonal: torch.Tensor,
    weights: LossWeights,
    precision: str = "fp32",
    normal_weights: torch.Tensor | None = None,
    free_points: torch.Tensor | None = None,
    free_clearance: float = 0.0,
    gradient_mode: str = "autograd",
) -> tuple[torch.Tensor, dict[str, float]]:
    """The IGR loss of a batch of shapes.

    Parameters
    ----------
    network : the IGR network.
    latent : (B, d) tensor, one latent per shape of the batch.
    surface : (B, N, 3) tensor, surface points, normalised frame (may require grad, e.g. through a
        frame offset being optimised).
    normals : (B, N, 3) tensor, unit outward normals at ``surface``.
    eikonal : (B, M, 3) tensor, Eikonal sample points.
    weights : :class:`LossWeights`.
    precision : "fp32" or "bf16" (autocast of the network evaluation).
    normal_weights : (B, N) or (N,) tensor of per-point weights of the normal term, or None (all 1):
        the term is ``mean_i w_i || grad f(x_i) - n_i ||`` (a point of weight 0 constrains only the
        position, e.g. a touch whose normal is only a guess).
    free_points : (B, P, 3) tensor or None, points known to be at least ``free_clearance`` outside the
        surface (normalised); adds ``weights.free_space * mean relu(free_clearance - f(x))``.
    free_clearance : float, normalised units (the finger radius times the frame's scale).
    gradient_mode : "autograd" (:func:`gradient` with ``create_graph``) or "explicit"
        (:meth:`IGRNetwork.sdf_and_gradient`: the latent terms once per shape and an explicit reverse
        pass; the same function, faster, last bits differ; ``igr.completion.gradient``).

    Returns
    -------
    total : scalar tensor.
    terms : dict of floats ``surface, normal, eikonal, latent, total`` (unweighted terms, weighted total),
        and ``free_space`` when ``free_points`` are given.
    """
    n = surface.shape[1]
    if not surface.requires_grad:
        surface = surface.requires_grad_(True)
    eikonal = eikonal.detach().requires_grad_(True)
    parts = [surface, eikonal]
    if free_points is not None:
        parts.append(free_points.to(surface.dtype))
    points = torch.cat(parts, dim=1)
    if gradient_mode == "explicit":
        with autocast_context(precision, points.device):
            f, g = network.sdf_and_gradient(latent[:, None, :], points)
        f, g = f.float(), g.float()
    elif gradient_mode == "autograd":
        with autocast_context(precision, points.device):
            f = network(latent[:, None, :], points)
        f = f.float()
        g = gradient(f, points).float()
    else:
        raise ValueError(f"igr.completion.gradient must be 'autograd' or 'explicit', got {gradient_mode!r}")
    f_surf = f[:, :n]
    m = eikonal.shape[1]
    g_surf, g_eik = g[:, :n], g[:, n:n + m]
    surface_term = f_surf.abs().mean()
    normal_err = (g_surf - normals).norm(dim=-1)
    if normal_weights is not None:
        normal_err = normal_err * normal_weights.to(normal_err.dtype)
    normal_term = normal_err.mean()
    eikonal_term = ((g_eik.norm(dim=-1) - 1.0) ** 2).mean()
    latent_term = latent.norm(dim=-1).mean() if latent.shape[-1] else torch.zeros((), device=latent.device)
    total = surface_term + weights.normal * normal_term + weights.eikonal * eikonal_term + weights.latent * latent_term
    free_term = None
    if free_points is not None:
        free_term = torch.relu(float(free_clearance) - f[:, n + m:]).mean()
        total = total + weights.free_space * free_term
    terms = {
        "surface": float(surface_term.detach()),
        "normal": float(normal_term.detach()),
        "eikonal": float(eikonal_term.detach()),
        "latent": float(latent_term.detach()),
        "total": float(total.detach()),
    }
    if free_term is not None:
        terms["free_space"] = float(free_term.detach())
    return total, terms
