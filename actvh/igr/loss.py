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


def igr_loss_manual(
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
) -> tuple[dict[str, float], torch.Tensor, torch.Tensor, torch.Tensor | None]:
    """:func:`igr_loss` and its derivatives without autograd (``igr.completion.gradient: manual``).

    The same terms (arguments as there; ``latent`` (B, d)), computed with
    :meth:`IGRNetwork.sdf_gradient_tape`: the SDF of every row, its point gradient for the surface and
    Eikonal rows only (the free-space term reads the SDF alone), and the loss's derivatives taken by
    hand (each term's, then :meth:`GradientTape.backward`). Returns ``(terms, latent_grad (B, d),
    surface_grad (B, N, 3), free_grad (B, P, 3) or None)``: the derivatives of ``terms["total"]`` with
    respect to the latents, the surface points and the free-space points (a frame shift moves both);
    the Eikonal points are samples, not parameters. The same function as :func:`igr_loss` with either
    gradient mode, summed in another order (last bits).
    """
    b, n = surface.shape[0], surface.shape[1]
    m = eikonal.shape[1]
    parts = [surface.detach(), eikonal.detach()]
    if free_points is not None:
        parts.append(free_points.detach().to(surface.dtype))
    points = torch.cat(parts, dim=1)
    with torch.no_grad():
        with autocast_context(precision, points.device):
            f, g, tape = network.sdf_gradient_tape(latent.detach()[:, None, :], points, grad_rows=n + m)
        f, g = f.to(points.dtype), g.to(points.dtype)  # from bf16 under autocast
        f_surf, g_surf, g_eik = f[:, :n], g[:, :n], g[:, n:]
        surface_term = f_surf.abs().mean()
        diff = g_surf - normals
        normal_err = diff.norm(dim=-1)
        w_n = None if normal_weights is None else normal_weights.to(normal_err.dtype).expand(b, n)
        normal_term = (normal_err if w_n is None else normal_err * w_n).mean()
        g_norm = g_eik.norm(dim=-1)
        eikonal_term = ((g_norm - 1.0) ** 2).mean()
        z = latent.detach()
        z_norm = z.norm(dim=-1)
        latent_term = z_norm.mean() if z.shape[-1] else torch.zeros((), device=z.device)
        total = surface_term + weights.normal * normal_term + weights.eikonal * eikonal_term \
            + weights.latent * latent_term
        # d total / d f and d total / d grad f, row by row (norms of 0 have derivative 0, as in autograd)
        f_bar = torch.zeros_like(f)
        f_bar[:, :n] = torch.sign(f_surf) / (b * n)
        coef = weights.normal / (b * n) / torch.where(normal_err > 0, normal_err, torch.ones_like(normal_err))
        coef = torch.where(normal_err > 0, coef, torch.zeros_like(coef))
        if w_n is not None:
            coef = coef * w_n
        g_bar = torch.empty_like(g)
        g_bar[:, :n] = diff * coef[..., None]
        ecoef = (2.0 * weights.eikonal / (b * m)) * (g_norm - 1.0) \
            / torch.where(g_norm > 0, g_norm, torch.ones_like(g_norm))
        g_bar[:, n:] = g_eik * torch.where(g_norm > 0, ecoef, torch.zeros_like(ecoef))[..., None]
        free_term = None
        if free_points is not None:
            gap = float(free_clearance) - f[:, n + m:]
            free_term = torch.relu(gap).mean()
            total = total + weights.free_space * free_term
            f_bar[:, n + m:] = (gap > 0).to(f.dtype) * (-weights.free_space / gap.numel())
        z_bar, p_bar = tape.backward(f_bar, g_bar)
        if z.shape[-1]:
            z_bar = z_bar + (weights.latent / b) * z / torch.where(z_norm > 0, z_norm, torch.ones_like(z_norm))[:, None]
    terms = {"surface": float(surface_term), "normal": float(normal_term), "eikonal": float(eikonal_term),
             "latent": float(latent_term), "total": float(total)}
    if free_term is not None:
        terms["free_space"] = float(free_term)
    return terms, z_bar, p_bar[:, :n], (p_bar[:, n + m:] if free_points is not None else None)
