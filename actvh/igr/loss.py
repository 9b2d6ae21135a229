"""The IGR loss (paper section III-B; weights in ``docs/igr.md`` and the ``igr:`` config block).

    loss = mean |f(x_s)|                                   surface points x_s
         + normal_weight  * mean w(x_s) || grad f(x_s) - n(x_s) ||   w: per-point weight (1 by default)
         + eikonal_weight * mean (|| grad f(x_e) || - 1)^2    x_e: x_s + N(0, sigma^2), uniform in the box
         + latent_weight  * mean || z ||
         + free_space_weight * mean relu(r - f(x_f))           x_f: points on the finger's free paths

The last term only in completion with ``igr.completion.free_space`` (:mod:`actvh.shape.free_space`): the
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


@dataclass
class _Terms:
    """The loss terms of :func:`igr_loss` (tensors) and the values their derivatives are made of
    (:func:`igr_loss_manual`)."""

    surface: torch.Tensor
    normal: torch.Tensor
    eikonal: torch.Tensor
    latent: torch.Tensor
    total: torch.Tensor
    free_space: torch.Tensor | None
    normal_diff: torch.Tensor  # (B, N, 3) grad f - n at the surface points
    normal_err: torch.Tensor  # (B, N) its norm, unweighted
    eikonal_norm: torch.Tensor  # (B, M) ||grad f|| at the Eikonal points
    latent_norm: torch.Tensor  # (B,) ||z||
    free_gap: torch.Tensor | None  # (B, P) clearance - f at the free-space points

    def floats(self) -> dict[str, float]:
        """``surface, normal, eikonal, latent, total`` and ``free_space`` when there is one, as floats."""
        out = {k: float(getattr(self, k).detach()) for k in ("surface", "normal", "eikonal", "latent", "total")}
        if self.free_space is not None:
            out["free_space"] = float(self.free_space.detach())
        return out


def _loss_terms(f: torch.Tensor, g: torch.Tensor, n: int, m: int, normals: torch.Tensor,
                normal_weights: torch.Tensor | None, latent: torch.Tensor, weights: LossWeights,
                free_clearance: float | None) -> _Terms:
    """The terms of the loss from the SDF ``f`` (B, R) of the rows [surface (n), Eikonal (m), free
    space (the rest)] and its point gradient ``g`` (B, >= n + m, 3); ``free_clearance`` None: no free
    space rows."""
    f_surf = f[:, :n]
    g_surf, g_eik = g[:, :n], g[:, n:n + m]
    surface_term = f_surf.abs().mean()
    diff = g_surf - normals
    normal_err = diff.norm(dim=-1)
    weighted = normal_err if normal_weights is None else normal_err * normal_weights.to(normal_err.dtype)
    normal_term = weighted.mean()
    g_norm = g_eik.norm(dim=-1)
    eikonal_term = ((g_norm - 1.0) ** 2).mean()
    z_norm = latent.norm(dim=-1)
    latent_term = z_norm.mean() if latent.shape[-1] else torch.zeros((), device=latent.device)
    total = surface_term + weights.normal * normal_term + weights.eikonal * eikonal_term + weights.latent * latent_term
    gap = free_term = None
    if free_clearance is not None:
        gap = float(free_clearance) - f[:, n + m:]
        free_term = torch.relu(gap).mean()
        total = total + weights.free_space * free_term
    return _Terms(surface_term, normal_term, eikonal_term, latent_term, total, free_term, diff, normal_err, g_norm,
                  z_norm, gap)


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
    gradient_mode : "autograd" (:func:`gradient` with ``create_graph``, IGR's own arithmetic); the
        default completion's ``manual`` is :func:`igr_loss_manual`.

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
    if gradient_mode != "autograd":
        raise ValueError(f"igr_loss: igr.completion.gradient must be 'autograd' here ('manual' is igr_loss_manual), "
                         f"got {gradient_mode!r}")
    with autocast_context(precision, points.device):
        f = network(latent[:, None, :], points)
    f = f.float()
    g = gradient(f, points).float()
    t = _loss_terms(f, g, n, eikonal.shape[1], normals, normal_weights, latent, weights,
                    free_clearance if free_points is not None else None)
    return t.total, t.floats()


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
    blas: str = "torch",
) -> tuple[dict[str, float], torch.Tensor, torch.Tensor, torch.Tensor | None]:
    """:func:`igr_loss` and its derivatives without autograd (``igr.completion.gradient: manual``).

    The same terms (arguments as there; ``latent`` (B, d)), computed with
    :meth:`IGRNetwork.sdf_gradient_tape`: the SDF of every row, its point gradient for the surface and
    Eikonal rows only (the free-space term reads the SDF alone), and the loss's derivatives taken by
    hand (each term's, then :meth:`GradientTape.backward`). Returns ``(terms, latent_grad (B, d),
    surface_grad (B, N, 3), free_grad (B, P, 3) or None)``: the derivatives of ``terms["total"]`` with
    respect to the latents, the surface points and the free-space points (a frame shift moves both);
    the Eikonal points are samples, not parameters. The same function as :func:`igr_loss` with either
    gradient mode, summed in another order (last bits). ``blas``: the library of the hidden layers'
    products in fp32 (:mod:`actvh.igr.numerics`; bf16 keeps torch's).
    """
    b, n = surface.shape[0], surface.shape[1]
    m = eikonal.shape[1]
    parts = [surface.detach(), eikonal.detach()]
    if free_points is not None:
        parts.append(free_points.detach().to(surface.dtype))
    points = torch.cat(parts, dim=1)
    with torch.no_grad():
        with autocast_context(precision, points.device):
            f, g, tape = network.sdf_gradient_tape(latent.detach()[:, None, :], points, grad_rows=n + m,
                                                        blas=blas if precision == "fp32" else "torch")
        f, g = f.to(points.dtype), g.to(points.dtype)  # from bf16 under autocast
        z = latent.detach()
        t = _loss_terms(f, g, n, m, normals, normal_weights, z, weights,
                        free_clearance if free_points is not None else None)
        # d total / d f and d total / d grad f, row by row (norms of 0 have derivative 0, as in autograd)
        err, g_norm, z_norm = t.normal_err, t.eikonal_norm, t.latent_norm
        f_bar = torch.zeros_like(f)
        f_bar[:, :n] = torch.sign(f[:, :n]) / (b * n)
        coef = weights.normal / (b * n) / torch.where(err > 0, err, torch.ones_like(err))
        coef = torch.where(err > 0, coef, torch.zeros_like(coef))
        if normal_weights is not None:
            coef = coef * normal_weights.to(err.dtype).expand(b, n)
        g_bar = torch.empty_like(g)
        g_bar[:, :n] = t.normal_diff * coef[..., None]
        ecoef = (2.0 * weights.eikonal / (b * m)) * (g_norm - 1.0) \
            / torch.where(g_norm > 0, g_norm, torch.ones_like(g_norm))
        g_bar[:, n:] = g[:, n:] * torch.where(g_norm > 0, ecoef, torch.zeros_like(ecoef))[..., None]
        if t.free_gap is not None:
            f_bar[:, n + m:] = (t.free_gap > 0).to(f.dtype) * (-weights.free_space / t.free_gap.numel())
        z_bar, p_bar = tape.backward(f_bar, g_bar)
        if z.shape[-1]:
            z_bar = z_bar + (weights.latent / b) * z / torch.where(z_norm > 0, z_norm, torch.ones_like(z_norm))[:, None]
    return t.floats(), z_bar, p_bar[:, :n], (p_bar[:, n + m:] if free_points is not None else None)
