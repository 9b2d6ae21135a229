"""The manual gradient's pass: the SDF, its point gradient and a tape for the loss's derivatives, by hand.

``igr.completion.gradient: manual`` (the default) computes the network's SDF and its gradient with
respect to the points without autograd (:func:`sdf_gradient_tape`), and then the loss's derivatives
with respect to the latents and the points by hand (:func:`actvh.igr.loss.igr_loss_manual`, through
:meth:`GradientTape.backward`): no graph, no second computation of an activation's slope. The same
function as the network's forward pass and autograd; the sums run in another order, so values differ
in the last bits (``tests/test_igr_network.py`` checks both against autograd in float64).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import torch

from .numerics import Products

if TYPE_CHECKING:
    from .network import IGRNetwork


def sdf_gradient_tape(network: "IGRNetwork", latent: torch.Tensor, points: torch.Tensor, grad_rows: int | None = None,
                      blas: str = "torch") -> tuple[torch.Tensor, torch.Tensor, "GradientTape"]:
    """SDF values and their point gradients without autograd, for a loss whose derivatives are taken by
    hand (``igr.completion.gradient: manual``).

    The layers that read the network input are split into their latent and point columns (in a
    latent optimisation every point of a shape has the same latent, so the latent's share is
    computed once per shape), and the gradient is a reverse pass over the activation slopes
    (``sigmoid(beta a)``) kept from the forward pass.

    latent : (B, 1, d) (or broadcastable to it); points : (B, R, 3); grad_rows : the point gradient
    is computed for the first ``grad_rows`` rows only (None: all), e.g. not for points whose loss
    reads the SDF alone. Returns the SDF (B, R), its point gradient (B, grad_rows, 3) and a
    :class:`GradientTape` whose :meth:`~GradientTape.backward` takes the loss's derivatives with
    respect to both and returns those with respect to the latents and the points: the reverse
    pass's own derivative and the forward pass's, with the activation slopes kept here (no graph,
    no second computation of a slope). The network's weights get no gradient (a latent
    optimisation keeps them fixed). The same function as the network's forward pass and autograd's gradient;
    the sums run in another order, so values differ in the last bits. ``blas``: which library does
    the products of the hidden layers here and in the tape's backward (:mod:`actvh.igr.numerics`).
    """
    prod = Products(blas)
    d = network.latent_size
    beta = float(network.activation.beta)
    rows = points.shape[-2]
    grad_rows = rows if grad_rows is None else int(grad_rows)
    if not 0 <= grad_rows <= rows:
        raise ValueError(f"sdf_gradient_tape: grad_rows {grad_rows} must lie in 0..{rows}")
    latent = latent.to(points.dtype)
    last = len(network.layers) - 1
    slopes, x = [], points
    with torch.no_grad():
        for i, lin in enumerate(network.layers):
            w, b = lin.weight, lin.bias
            if i == 0:
                a = torch.addmm(b, points.reshape(-1, 3), w[:, d:].T).view(*points.shape[:-1], -1)
                if d:
                    a = a + latent @ w[:, :d].T
            elif i in network.skip_in:
                k = w.shape[1] - network.d_in  # the hidden features' columns, then [latent, point]
                a = prod.mm(x, w[:, :k].T) + points @ w[:, k + d:].T
                if d:
                    a = a + latent @ w[:, k:k + d].T
                a = a.div_(math.sqrt(2.0)).add_(b)
            else:
                a = prod.addmm(b, x, w.T)
            if i < last:
                slope = torch.sigmoid(a * beta)
                slopes.append(slope)
                x = _softplus_from_slope(a, slope, beta)
        f = a[..., 0]
        # the reverse pass over the first grad_rows rows: e_i = df / dh_i, u_i = e_i * s_i = df / da_i
        outs = []
        e = network.layers[last].weight[0]
        grad = None
        for i in range(last - 1, -1, -1):
            u = e * slopes[i][..., :grad_rows, :]
            outs.append(e)
            w = network.layers[i].weight
            if i == 0:
                part = u @ w[:, d:]
            elif i in network.skip_in:
                k = w.shape[1] - network.d_in
                part = (u @ w[:, k + d:]).div_(math.sqrt(2.0))
                e = prod.mm(u, w[:, :k]).div_(math.sqrt(2.0))
            else:
                e = prod.mm(u, w)
                continue
            grad = part if grad is None else grad.add_(part)
    es = outs[::-1]  # es[i] = df / dh_i on the gradient rows (es[last - 1] is the last layer's row)
    return f, grad, GradientTape(network, slopes, es, grad_rows, beta, latent.shape[:-2], prod)


def _softplus_from_slope(a: torch.Tensor, slope: torch.Tensor, beta: float) -> torch.Tensor:
    """Softplus ``log(1 + exp(beta a)) / beta`` from its slope ``s = sigmoid(beta a)``, already computed:
    ``relu(a) + log1p(exp(-beta |a|)) / beta = relu(a) - log(max(s, 1 - s)) / beta``. One logarithm per
    value instead of torch's exponential and log1p; where ``beta |a|`` exceeds 17 the fp32 slope
    rounds to 1 (or 1 - s does) and the value is ``relu(a)`` exactly, as torch's linear branch beyond
    20 gives it; elsewhere it differs from torch's by about 1e-9 (absolute, normalised units)."""
    m = torch.maximum(slope, torch.rsub(slope, 1.0))
    return torch.relu(a).sub_(m.log_().div_(beta))


class GradientTape:
    """What :func:`sdf_gradient_tape` keeps for the loss's derivatives: the activation
    slopes ``s_i = sigmoid(beta a_i)`` of every row and the reverse pass's ``e_i = df/dh_i`` of the
    gradient rows."""

    def __init__(self, network: "IGRNetwork", slopes: list, es: list, grad_rows: int, beta: float,
                 batch_shape: torch.Size, products=None):
        self.network, self.slopes, self.es = network, slopes, es
        self.grad_rows, self.beta, self.batch_shape = grad_rows, beta, batch_shape
        self.products = products if products is not None else Products("torch")

    @torch.no_grad()
    def backward(self, f_bar: torch.Tensor, g_bar: torch.Tensor | None) -> tuple[torch.Tensor, torch.Tensor]:
        """The derivatives of a loss with respect to the latents (B, d) and the points (B, R, 3), from its
        derivatives with respect to the SDF ``f_bar`` (B, R) and the point gradient ``g_bar``
        (B, grad_rows, 3) (None: the loss does not read the gradient).

        Two passes, four products per layer in all: the reverse pass's derivative (``u_bar``, from the
        first layer up; it gives every slope's derivative ``s_bar = u_bar * e``), then the forward pass's
        (from the output down), where a pre-activation's derivative is ``s * h_bar`` (softplus' slope)
        plus ``beta s (1 - s) s_bar`` on the gradient rows (the slope's own)."""
        net = self.network
        d, layers, r2 = net.latent_size, net.layers, math.sqrt(2.0)
        last, g, prod = len(layers) - 1, self.grad_rows, self.products
        s_bars = [None] * last
        if g_bar is not None and g:
            u_bar = g_bar @ layers[0].weight[:, d:].T  # grad = u_0 W_0,p + ...: d grad / d u_0
            for i in range(last):
                s = self.slopes[i][..., :g, :]
                s_bars[i] = u_bar * self.es[i]
                if i + 1 == last:
                    break
                e_bar = u_bar.mul_(s)  # u_i = e_i * s_i
                w = layers[i + 1].weight
                if (i + 1) in net.skip_in:
                    k = w.shape[1] - net.d_in
                    u_bar = prod.mm(e_bar, w[:, :k].T).add_(g_bar @ w[:, k + d:].T).div_(r2)
                else:
                    u_bar = prod.mm(e_bar, w.T)
        h_bar = f_bar[..., None] * layers[last].weight[0]
        p_bar = None
        z_bar = torch.zeros(*self.batch_shape, d, dtype=f_bar.dtype, device=f_bar.device)
        for i in range(last - 1, -1, -1):
            s = self.slopes[i]
            a_bar = h_bar.mul_(s)  # softplus' slope
            if s_bars[i] is not None:
                sg = s[..., :g, :]
                a_bar[..., :g, :].add_(s_bars[i].mul_(sg).mul_(torch.rsub(sg, 1.0)), alpha=self.beta)  # the slope's own
            w = layers[i].weight
            if i == 0:
                part = a_bar @ w[:, d:]
                if d:
                    z_bar += a_bar.sum(dim=-2) @ w[:, :d]
            elif i in net.skip_in:
                k = w.shape[1] - net.d_in
                a_bar = a_bar.div_(r2)
                part = a_bar @ w[:, k + d:]
                if d:
                    z_bar += a_bar.sum(dim=-2) @ w[:, k:k + d]
                h_bar = prod.mm(a_bar, w[:, :k])
            else:
                h_bar = prod.mm(a_bar, w)
                continue
            p_bar = part if p_bar is None else p_bar.add_(part)
        return z_bar, p_bar
