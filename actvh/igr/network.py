"""The multi-shape IGR network (Gropp et al. 2020, as used by Act-VH section III-B).

An auto-decoder: an MLP ``f(x; theta, z)`` maps a point ``x`` (normalised frame, [-1, 1]) and a
shape latent ``z`` (one learned vector per training shape) to a signed distance (normalised units,
negative inside). Input is ``[z, x]``; a skip connection re-injects the input at the ``skip_in``
layers (concatenated, divided by sqrt 2); Softplus(beta) activations; geometric initialisation makes
the untrained network (with ``z = 0``) the SDF of a sphere of radius ``radius_init``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import torch
from torch import nn

from actvh.core.files import DamagedFile, check_torch_file

from .numerics import DEFAULT, Products, denormals_flushed, resolve_blas
from .precision import bf16_is_fast
from .tape import GradientTape, sdf_gradient_tape

#: the network keys of the ``igr:`` config block; a checkpoint must match them all.
NETWORK_KEYS = ("latent_size", "width", "depth", "skip_in", "softplus_beta", "geometric_init", "radius_init")
#: their schema defaults (the default config's network; the paper's is 256 / 512 / 8 / [4]).
NETWORK_DEFAULTS = {"latent_size": 128, "width": 192, "depth": 6, "skip_in": [3], "softplus_beta": 100.0,
                    "geometric_init": True, "radius_init": 1.0}


#: Points per network evaluation in :meth:`IGRModel.sdf` and :meth:`IGRModel.sign_sdf`. Each row is its
#: own dot products, so the chunk changes a value at most in its last bits, where the BLAS picks another
#: kernel for another row count (``tests/test_igr_network.py``: within 1e-6, the same signs). What it changes
#: is the memory the activations take (a 40^3 grid of 64,000 points, 192 wide, in one chunk streams about
#: 50 MB per layer) and so the time: measured in docs/figures/touch_step_avx2.txt.
SDF_CHUNK = 8192
#: ``igr.grid``: ``dense`` evaluates every voxel centre with :meth:`IGRModel.sdf`; ``band`` evaluates a
#: coarse grid and the voxels near its zero level set with :meth:`IGRModel.sdf_split`
#: (:func:`actvh.igr.grid.sdf_grid`).
GRID_METHODS = ("dense", "band")
GRID_DEFAULT = "band"  # igr.grid's schema default

class IGRNetwork(nn.Module):
    """MLP ``f(z, x) -> sdf``.

    Parameters
    ----------
    latent_size : int
        Size ``d`` of the shape latent (0 for a single-shape network).
    width : int
        Hidden layer width.
    depth : int
        Number of hidden layers.
    skip_in : sequence of int
        Hidden layers (1-based, as in IGR) whose input gets the network input concatenated.
    softplus_beta : float
        Beta of the Softplus activations (100 in the paper).
    geometric_init : bool
        Initialise so that the network is the SDF of a sphere of radius ``radius_init``.
    radius_init : float
        Radius of that sphere, normalised units.
    """

    def __init__(
        self,
        latent_size: int = NETWORK_DEFAULTS["latent_size"],
        width: int = NETWORK_DEFAULTS["width"],
        depth: int = NETWORK_DEFAULTS["depth"],
        skip_in: tuple[int, ...] | list[int] = tuple(NETWORK_DEFAULTS["skip_in"]),
        softplus_beta: float = NETWORK_DEFAULTS["softplus_beta"],
        geometric_init: bool = NETWORK_DEFAULTS["geometric_init"],
        radius_init: float = NETWORK_DEFAULTS["radius_init"],
    ) -> None:
        super().__init__()
        if depth < 1 or width < 1 or latent_size < 0:
            raise ValueError(f"invalid IGR network size: depth={depth}, width={width}, latent_size={latent_size}")
        for s in skip_in:
            if not 1 <= s < depth:
                raise ValueError(f"igr.skip_in layer {s} must lie in 1..{depth - 1} for depth {depth}")
        self.latent_size = int(latent_size)
        self.d_in = 3 + self.latent_size
        self.skip_in = tuple(int(s) for s in skip_in)
        dims = [self.d_in] + [int(width)] * int(depth) + [1]
        self.layers = nn.ModuleList()
        for layer in range(len(dims) - 1):
            out_dim = dims[layer + 1] - self.d_in if (layer + 1) in self.skip_in else dims[layer + 1]
            if out_dim < 1:
                raise ValueError(f"igr.width {width} must exceed the input size {self.d_in} before a skip layer")
            lin = nn.Linear(dims[layer], out_dim)
            if geometric_init:
                if layer == len(dims) - 2:
                    nn.init.normal_(lin.weight, mean=math.sqrt(math.pi) / math.sqrt(dims[layer]), std=1e-5)
                    nn.init.constant_(lin.bias, -float(radius_init))
                else:
                    nn.init.constant_(lin.bias, 0.0)
                    nn.init.normal_(lin.weight, 0.0, math.sqrt(2.0) / math.sqrt(out_dim))
            self.layers.append(lin)
        self.activation = nn.Softplus(beta=float(softplus_beta))

    def forward(self, latent: torch.Tensor, points: torch.Tensor) -> torch.Tensor:
        """SDF values.

        Parameters
        ----------
        latent : (..., d) or (d,) tensor, broadcast against ``points``.
        points : (..., 3) tensor, normalised frame.

        Returns
        -------
        (...,) tensor of signed distances, normalised units.
        """
        if self.latent_size:
            latent = latent.to(points.dtype).expand(*points.shape[:-1], self.latent_size)
            x_in = torch.cat([latent, points], dim=-1)
        else:
            x_in = points
        return self.forward_input(x_in)

    def forward_input(self, x_in: torch.Tensor) -> torch.Tensor:
        """SDF values (...,) of the whole network input ``x_in`` (..., d + 3), the latent and the point
        concatenated (what :meth:`forward` builds), e.g. to differentiate with respect to both."""
        x = x_in
        last = len(self.layers) - 1
        for i, lin in enumerate(self.layers):
            if i in self.skip_in:
                x = torch.cat([x, x_in], dim=-1) / math.sqrt(2.0)
            x = lin(x)
            if i < last:
                x = self.activation(x)
        return x[..., 0]

    def sdf_split(self, latent: torch.Tensor, points: torch.Tensor, blas: str = "torch") -> torch.Tensor:
        """SDF values (n,) of one latent (d,) at points (n, 3), without autograd: :meth:`forward`'s function
        with the layers that read the input split into latent and point columns (``W [z, x] = W_z z + W_x x``:
        the latent's share once, not once per point) and the hidden products in ``blas``
        (:mod:`actvh.igr.numerics`). Sums run in another order than :meth:`forward`'s: values differ in the
        last bits (about 1e-7 relative)."""
        prod, d, r2 = Products(blas), self.latent_size, math.sqrt(2.0)
        beta, threshold = float(self.activation.beta), float(self.activation.threshold)
        last = len(self.layers) - 1
        with torch.no_grad():
            z = latent.reshape(-1).to(points.dtype)
            x = points
            for i, lin in enumerate(self.layers):
                w, b = lin.weight, lin.bias
                if i == 0:
                    a = torch.addmm(b + z @ w[:, :d].T if d else b, points, w[:, d:].T)
                elif i in self.skip_in:
                    k = w.shape[1] - self.d_in  # the hidden features' columns, then [latent, point]
                    a = prod.mm(x, w[:, :k].T).add_(points @ w[:, k + d:].T)
                    if d:
                        a = a.add_(z @ w[:, k:k + d].T)
                    a = a.div_(r2).add_(b)
                else:
                    a = prod.addmm(b, x, w.T)
                if i < last:
                    x = torch.nn.functional.softplus(a, beta, threshold)
        return a[:, 0]

    def sdf_gradient_tape(self, latent: torch.Tensor, points: torch.Tensor, grad_rows: int | None = None,
                          blas: str = "torch") -> tuple[torch.Tensor, torch.Tensor, "GradientTape"]:
        """:func:`actvh.igr.tape.sdf_gradient_tape` of this network (the manual gradient's pass)."""
        return sdf_gradient_tape(self, latent, points, grad_rows, blas)


def gradient(outputs: torch.Tensor, inputs: torch.Tensor, create_graph: bool = True) -> torch.Tensor:
    """Gradient of ``outputs`` (any shape) with respect to ``inputs`` (..., 3), same shape as ``inputs``.

    ``create_graph=True`` keeps the graph so that a loss on the gradient (normal and Eikonal
    terms) can be back-propagated.
    """
    (g,) = torch.autograd.grad(
        outputs,
        inputs,
        grad_outputs=torch.ones_like(outputs),
        create_graph=create_graph,
        retain_graph=create_graph,
        only_inputs=True,
    )
    return g


def network_config(igr_config: dict[str, Any]) -> dict[str, Any]:
    """The network keys of an ``igr:`` config block, with the schema defaults (:data:`NETWORK_DEFAULTS`) filled in."""
    defaults = NETWORK_DEFAULTS
    out = {k: igr_config.get(k, defaults[k]) for k in NETWORK_KEYS}
    out["skip_in"] = [int(s) for s in out["skip_in"]]
    return out


def build_network(igr_config: dict[str, Any], seed: int = 0) -> IGRNetwork:
    """An initialised :class:`IGRNetwork` from the ``igr:`` config block; weights depend only on ``seed``."""
    cfg = network_config(igr_config)
    gen_state = torch.random.get_rng_state()
    torch.manual_seed(seed)
    try:
        net = IGRNetwork(**cfg)
    finally:
        torch.random.set_rng_state(gen_state)
    return net


@dataclass
class IGRModel:
    """A trained multi-shape IGR model.

    Attributes
    ----------
    network : IGRNetwork
    latents : (n_shapes, d) tensor, the learned training-shape latents.
    shape_names : list of str, ``"<object>@<rotation>"`` per row of ``latents``.
    train_config : dict, the ``igr:`` block that trained the checkpoint.
    epoch : int, epochs trained.
    device : torch.device
    blas : ``igr.blas`` as set (``auto``, ``torch``, ``numpy``): the library of the manual gradient's and
        the banded grid's products; :attr:`blas_used` is what it resolves to here, :attr:`blas_why` why.
    grid : ``igr.grid`` (:data:`GRID_METHODS`): how :func:`actvh.igr.sdf_grid` evaluates a grid.

    How the network is evaluated lives here; how a cloud is completed is a
    :class:`actvh.igr.settings.CompletionSettings`, passed to :func:`actvh.igr.complete`.
    """

    network: IGRNetwork
    latents: torch.Tensor
    shape_names: list[str] = field(default_factory=list)
    train_config: dict[str, Any] = field(default_factory=dict)
    epoch: int = 0
    device: torch.device = torch.device("cpu")
    blas: str = DEFAULT
    grid: str = GRID_DEFAULT
    blas_used: str = field(init=False)
    blas_why: str = field(init=False)

    def __post_init__(self):
        self.blas_used, self.blas_why = resolve_blas(str(self.blas), str(self.device))
        if self.grid not in GRID_METHODS:
            raise ValueError(f"igr.grid must be one of {', '.join(GRID_METHODS)}, got {self.grid!r}")

    @property
    def latent_size(self) -> int:
        return self.network.latent_size

    def sdf(self, latent: np.ndarray | torch.Tensor, points_norm: np.ndarray, chunk: int = SDF_CHUNK) -> np.ndarray:
        """SDF (n,) float32 of one latent (d,) at points (n, 3), normalised frame, no gradients."""
        z = torch.as_tensor(np.asarray(latent, dtype=np.float32), device=self.device)
        pts = np.asarray(points_norm, dtype=np.float32)
        out = np.empty(len(pts), dtype=np.float32)
        self.network.eval()
        with torch.no_grad(), denormals_flushed():
            for a in range(0, len(pts), chunk):
                p = torch.as_tensor(pts[a:a + chunk], device=self.device)
                out[a:a + chunk] = self.network(z, p).float().cpu().numpy()
        return out

    def sdf_split(self, latent: np.ndarray | torch.Tensor, points_norm: np.ndarray,
                  chunk: int = SDF_CHUNK) -> np.ndarray:
        """:meth:`sdf` by :meth:`IGRNetwork.sdf_split` (latent columns once, products in ``igr.blas``'s library):
        the same function, about 1.3x faster on one AVX2 core; values differ in the last bits."""
        z = torch.as_tensor(np.asarray(latent, dtype=np.float32), device=self.device)
        pts = np.asarray(points_norm, dtype=np.float32)
        out = np.empty(len(pts), dtype=np.float32)
        blas = self.blas_used
        with denormals_flushed(), Products(blas).threads():
            for a in range(0, len(pts), chunk):
                p = torch.as_tensor(pts[a:a + chunk], device=self.device)
                out[a:a + chunk] = self.network.sdf_split(z, p, blas).float().cpu().numpy()
        return out

    def sign_sdf(self, latent: np.ndarray | torch.Tensor, points_norm: np.ndarray, band: float = 0.05,
                 chunk: int = SDF_CHUNK) -> np.ndarray:
        """SDF (n,) float32 whose sign equals :meth:`sdf`'s, faster on a CPU (one 40^3 grid
        0.55-0.6 s instead of 0.8 s here, 2026-12-13).

        Where bf16 is fast (:func:`actvh.igr.precision.bf16_is_fast`) the network is evaluated under
        bf16 autocast everywhere, then again in fp32 wherever the
        bf16 value lies within ``band`` of zero (normalised units). bf16 errs by at most about
        0.008 on these networks, so the sign (an occupancy) is the fp32 one; values farther than
        ``band`` from the surface keep their bf16 precision. Elsewhere it is :meth:`sdf` (fp32).
        """
        if not bf16_is_fast(str(self.device))[0]:  # no fast bf16 here: one fp32 pass is quicker
            return self.sdf(latent, points_norm, chunk)
        z = torch.as_tensor(np.asarray(latent, dtype=np.float32), device=self.device)
        pts = np.asarray(points_norm, dtype=np.float32)
        out = np.empty(len(pts), dtype=np.float32)
        self.network.eval()
        with torch.no_grad(), denormals_flushed():
            with torch.autocast(device_type=self.device.type, dtype=torch.bfloat16):
                for a in range(0, len(pts), chunk):
                    p = torch.as_tensor(pts[a:a + chunk], device=self.device)
                    out[a:a + chunk] = self.network(z, p).float().cpu().numpy()
        near = np.flatnonzero(np.abs(out) < band)
        if len(near):
            out[near] = self.sdf(z, pts[near], chunk)
        return out


def load_model(path, igr_config: dict[str, Any], device: str = "cpu") -> IGRModel:
    """Load a checkpoint written by :func:`actvh.igr.train.train` (``results/igr/model.pt``): its weights and
    latents, evaluated as ``igr_config``'s ``blas`` and ``grid`` say. The completion's settings are not the
    model's: build them from the same block (:meth:`actvh.igr.settings.CompletionSettings.from_config`).

    Raises ``ValueError`` naming the key when the checkpoint's network does not match the
    network keys of ``igr_config`` (latent_size, width, depth, skip_in, softplus_beta, ...),
    ``FileNotFoundError`` when the file is missing and :class:`actvh.core.files.DamagedFile` (a ValueError)
    when it is truncated or not a torch checkpoint.
    """
    import os

    if not os.path.exists(path):
        raise FileNotFoundError(f"IGR checkpoint {path} does not exist")
    check_torch_file(path)  # a truncated or damaged file: DamagedFile naming it and how to rebuild it
    try:
        ckpt = torch.load(path, map_location=device, weights_only=False)
    except Exception as exc:  # torch raises RuntimeError, EOFError, UnpicklingError, ... for a bad file
        raise DamagedFile(path, f"cannot be read as a torch checkpoint ({type(exc).__name__}: "
                                f"{str(exc).strip().splitlines()[0] if str(exc).strip() else 'no detail'})") from exc
    if not isinstance(ckpt, dict) or "network" not in ckpt or "latents" not in ckpt:
        raise ValueError(f"{path} is not an IGR checkpoint (no 'network'/'latents' entries)")
    want = network_config(igr_config)
    have = network_config(ckpt.get("config", {}))
    bad = [f"igr.{k}: checkpoint {have[k]!r}, config {want[k]!r}" for k in NETWORK_KEYS if have[k] != want[k]]
    if bad:
        raise ValueError(f"IGR checkpoint {path} does not match the configured network: " + "; ".join(bad))
    net = IGRNetwork(**have)
    try:
        net.load_state_dict(ckpt["network"])
    except RuntimeError as exc:
        raise ValueError(f"IGR checkpoint {path}: network weights do not fit the configured network: {exc}") from exc
    net.to(device).eval()
    latents = torch.as_tensor(ckpt["latents"]).to(device)
    return IGRModel(network=net, latents=latents, shape_names=list(ckpt.get("shape_names", [])),
                    train_config=dict(ckpt.get("config", {})), epoch=int(ckpt.get("epoch", 0)),
                    device=torch.device(device), blas=str(igr_config.get("blas", DEFAULT)),
                    grid=str(igr_config.get("grid", GRID_DEFAULT)))
