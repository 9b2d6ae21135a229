"""Shape completion by latent optimisation, with shape samples (the grid, meshes and occupancy:
:mod:`actvh.igr.grid`).

A cloud in metres is mapped to the network frame (:class:`NormFrame`: centred on its bounding
box, longest side spanning 2, as the training meshes were). A latent is optimised from
N(0, init_std^2) (or warm-started from a previous latent plus N(0, warm_start_std^2) noise) with
the IGR loss plus ``gamma * ||z||`` on random mini-batches of the cloud; every ``sample_every``
steps the current latent is kept as a shape sample and the last latent is the reconstruction.

One-view clouds: the bounding box of the visible half lies nearer the camera than the object's
(10-43 mm on the YCB objects). When ``view_direction`` is given and no frame is fixed, a shift
``t`` of the frame centre along the view direction (normalised units, kept in
``[offset_min, offset_max]``) is optimised jointly with the latent; the returned frame includes
it. Later completions of the same object pass a :class:`Start` with its ``frame`` to reuse that frame
(no shift is then optimised) and its ``latents`` to warm-start.

The settings are one :class:`actvh.igr.settings.CompletionSettings` (``igr.completion``), built where
the config is read and passed in.

Free space (``free_space: true`` and :class:`FreeSegments` given): every step also draws
``free_space_points_per_step`` points uniformly along the finger's free paths
(:mod:`actvh.shape.free_space`) and adds ``free_space_weight * mean relu(r - f(x))``, ``r`` the finger
radius in normalised units, to the loss: the finger swept those points, so the surface is at least
``r`` away from them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import torch

from actvh.core.frame import NormFrame

from .adam import Adam
from .loss import LossWeights, eikonal_points, igr_loss, igr_loss_manual
from .network import IGRModel
from .numerics import Products, denormals_flushed
from .precision import resolve_precision
from .settings import CompletionSettings

#: values of ``igr.completion.gradient`` (docs/igr.md): autograd with ``create_graph`` (IGR's own
#: arithmetic), ``manual`` (:func:`actvh.igr.loss.igr_loss_manual`: every derivative by hand, no graph; the
#: default). ``explicit`` (an explicit reverse pass, then autograd for the loss's derivatives), the default
#: between commits 7011ef4 and f8d4da7, was retired on 2026-12-24: no config used it since.
GRADIENT_MODES = ("autograd", "manual")


@dataclass
class Completion:
    """Result of :func:`complete`.

    latent : (d,) float32, the reconstruction's latent.
    shape_samples : (S, d) float32, the latents kept every ``sample_every`` steps (S = steps // sample_every;
        the last one equals ``latent`` when ``sample_every`` divides ``steps``).
    sample_steps : (S,) int, the step after which each sample was kept.
    frame : NormFrame of the completion (including the optimised shift along the view axis).
    losses : (steps,) float, the loss of each step.
    offset_norm : float, the optimised shift along the view direction, normalised units (0 when fixed).
    sample_offsets_norm : (S, 3) float, where each shape sample's frame centre lies relative to ``frame``'s
        (normalised): sample s is evaluated at ``x_norm - sample_offsets_norm[s]`` (zeros for trajectory
        samples; a chain's own frame shift otherwise).
    chain_latents : (C, d) float32, the final latent of every chain (row 0 is ``latent``).
    chain_offsets_norm : (C,) float, each chain's frame shift along the view direction relative to ``frame``.
    chain_centres_m : (C, 3) float, metres, each chain's frame centre.
    """

    latent: np.ndarray
    shape_samples: np.ndarray
    sample_steps: np.ndarray
    frame: NormFrame
    losses: np.ndarray
    offset_norm: float = 0.0
    sample_offsets_norm: np.ndarray | None = None
    chain_latents: np.ndarray | None = None
    chain_offsets_norm: np.ndarray | None = None
    chain_centres_m: np.ndarray | None = None
    info: dict[str, Any] = field(default_factory=dict)


def estimate_normals(points_m: np.ndarray, camera_position_m: np.ndarray | None = None, knn: int = 20) -> np.ndarray:
    """Unit normals (n, 3) of a cloud (n, 3) metres, estimated with Open3D and oriented consistently:
    towards ``camera_position_m`` when given (a one-view cloud), else by a consistent tangent plane
    propagation, flipped so that most normals point away from the centroid."""
    import open3d as o3d

    pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.asarray(points_m, dtype=float)))
    pcd.estimate_normals(o3d.geometry.KDTreeSearchParamKNN(knn=knn))
    if camera_position_m is not None:
        pcd.orient_normals_towards_camera_location(np.asarray(camera_position_m, dtype=float).reshape(3))
        normals = np.asarray(pcd.normals)
    else:
        pcd.orient_normals_consistent_tangent_plane(min(knn, 15))
        normals = np.asarray(pcd.normals)
        outward = np.einsum("ij,ij->i", normals, np.asarray(points_m) - np.mean(points_m, axis=0))
        if np.mean(outward > 0) < 0.5:
            normals = -normals
    return normals / np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-12)


def _check_cloud(points_m: np.ndarray, normals_m: np.ndarray | None,
                 batch: int) -> tuple[np.ndarray, np.ndarray | None]:
    pts = np.asarray(points_m, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 3:
        raise ValueError(f"complete: points_m must be (n, 3), got shape {pts.shape}")
    if len(pts) == 0:
        raise ValueError("complete: the point cloud is empty")
    if not np.isfinite(pts).all():
        raise ValueError(f"complete: the point cloud has {int((~np.isfinite(pts)).any(axis=1).sum())} points "
                         "with NaN/inf coordinates")
    if len(pts) < batch:
        raise ValueError(f"complete: the cloud has {len(pts)} points, fewer than a mini-batch "
                         f"(igr.completion.points_per_step = {batch})")
    nrm = None
    if normals_m is not None:
        nrm = np.asarray(normals_m, dtype=float)
        if nrm.shape != pts.shape:
            raise ValueError(f"complete: normals_m {nrm.shape} must have the shape of points_m {pts.shape}")
        if not np.isfinite(nrm).all():
            raise ValueError("complete: normals_m contain NaN/inf")
        nrm = nrm / np.maximum(np.linalg.norm(nrm, axis=1, keepdims=True), 1e-12)
    return pts, nrm


def _initial_latents(cfg: CompletionSettings, d: int, chains: int, init_latent, gen: torch.Generator) -> torch.Tensor:
    """(chains, d) starting latents: chain c warm-starts from row c of ``init_latent`` (plus
    N(0, warm_start_std^2) noise) where it has one, else from N(0, init_std^2)."""
    std = cfg.init_std if cfg.init_std is not None else 1.0 / max(1, d)
    warm = np.zeros((0, d), dtype=np.float32)
    if init_latent is not None:
        warm = np.asarray(init_latent, dtype=np.float32)
        warm = warm.reshape(1, -1) if warm.ndim == 1 else warm
        if warm.shape[1] != d:
            raise ValueError(f"complete: the warm-start latent has {warm.shape[1]} values per latent, "
                             f"the model's latent has {d}")
    rows = []
    for c in range(chains):
        if c < len(warm):
            rows.append(torch.as_tensor(warm[c]) + torch.randn(d, generator=gen) * float(cfg.warm_start_std))
        else:
            rows.append(torch.randn(d, generator=gen) * float(std))
    return torch.stack(rows)


class _FreeSampler:
    """Points drawn uniformly along free segments (normalised frame of ``base``), ``points`` per draw."""

    def __init__(self, segments_norm: np.ndarray, points: int, clearance: float):
        a = segments_norm[:, 0]
        d = segments_norm[:, 1] - segments_norm[:, 0]
        lengths = np.linalg.norm(d, axis=1)
        self.a = torch.as_tensor(a, dtype=torch.float32)
        self.d = torch.as_tensor(d, dtype=torch.float32)
        self.lengths = torch.as_tensor(lengths, dtype=torch.float64)
        self.cum = torch.cumsum(self.lengths, 0)
        self.total = float(lengths.sum())
        self.points, self.clearance, self.paths = int(points), float(clearance), int(len(segments_norm))

    def sample(self, gen: torch.Generator) -> torch.Tensor:
        """(points, 3) float32: arc-length positions u * total, u ~ U[0, 1), located on their segments."""
        s = torch.rand(self.points, generator=gen, dtype=torch.float64) * self.total
        j = torch.searchsorted(self.cum, s, right=True).clamp_(max=len(self.cum) - 1)
        t = ((s - (self.cum[j] - self.lengths[j])) / self.lengths[j].clamp(min=1e-12)).clamp_(0.0, 1.0)
        return self.a[j] + t.to(torch.float32)[:, None] * self.d[j]


def _free_sampler(cfg: CompletionSettings, free: FreeSegments | None, base: NormFrame) -> _FreeSampler | None:
    """The free-space sampler of a completion, or None (``free_space`` off, no paths, or all of length 0)."""
    if not bool(cfg.free_space) or free is None or free.segments_m is None:
        return None
    seg, radius_m = np.asarray(free.segments_m, dtype=float), float(free.radius_m)
    if seg.size == 0:
        return None
    if seg.ndim != 3 or seg.shape[1:] != (2, 3) or not np.isfinite(seg).all():
        raise ValueError(f"complete: the free segments must be finite (m, 2, 3) metres, got shape {seg.shape}")
    if not (np.isfinite(radius_m) and radius_m >= 0):
        raise ValueError(f"complete: the free radius must be a finite value >= 0 (metres), got {radius_m}")
    points = int(cfg.free_space_points_per_step)
    if points < 1:
        raise ValueError(f"igr.completion.free_space_points_per_step must be >= 1, got {points}")
    seg_n = base.to_norm(seg.reshape(-1, 3)).reshape(-1, 2, 3)
    if np.linalg.norm(seg_n[:, 1] - seg_n[:, 0], axis=1).sum() <= 0:
        return None
    return _FreeSampler(seg_n, points, float(radius_m) * base.scale)


@dataclass(frozen=True)
class Observation:
    """What the completion fits: a cloud and what is known about how it was seen.

    points_m : (n, 3) cloud, metres (any frame; the result maps back to it).
    normals_m : (n, 3) unit outward normals, or None to estimate them (:func:`estimate_normals`).
    normal_weights : (n,) per-point weights of the normal term (None: all 1), e.g. 0 on touch points.
    view_direction : (3,) unit vector from the camera towards the object (one-view clouds): with no kept
        frame, the frame's centre is shifted along it by an optimised amount (``optimise_offset``).
    camera_position_m : (3,) camera position, used to orient estimated normals.
    """

    points_m: np.ndarray
    normals_m: np.ndarray | None = None
    normal_weights: np.ndarray | None = None
    view_direction: np.ndarray | None = None
    camera_position_m: np.ndarray | None = None


@dataclass(frozen=True)
class Start:
    """Where the optimisation starts (all None: random latents in a frame estimated from the cloud).

    latents : (d,) or (C', d) warm start (plus N(0, warm_start_std^2) noise), row c for chain c; chains
        without a row start from N(0, init_std^2).
    frame : a kept :class:`NormFrame` (e.g. the previous completion's); None: from the cloud's bounding
        box, plus the optimised shift along the view direction.
    offsets_norm : (C',) shifts along the view direction (normalised) of each chain's frame relative to a
        kept ``frame`` (the previous step's ``chain_offsets_norm``); ignored when the frame is estimated.
    centres_m : (C', 3) metres, the previous step's frame centre of each chain (``chain_centres_m``): when
        the frame is estimated anew, chain c's shift starts where it puts the centre nearest that point
        (clamped to [offset_min, offset_max]).
    """

    latents: np.ndarray | None = None
    frame: NormFrame | None = None
    offsets_norm: np.ndarray | None = None
    centres_m: np.ndarray | None = None


@dataclass(frozen=True)
class FreeSegments:
    """The finger's free paths for the free-space hinge (used when ``free_space`` is on).

    segments_m : (m, 2, 3) metres, tip-sphere centres (:class:`actvh.shape.free_space.FreePaths` ``segments_m``).
    radius_m : the finger tip's radius, metres: the clearance the hinge asks for along the paths.
    """

    segments_m: np.ndarray
    radius_m: float = 0.0


def complete(model: IGRModel, observation: Observation, settings: CompletionSettings | None = None, *,
             start: Start | None = None, free: FreeSegments | None = None, seed: int = 0) -> Completion:
    """Complete a cloud by optimising a latent; keep shape samples along the way.

    model : a loaded :class:`IGRModel` (its weights, latents and how to evaluate them).
    observation : the :class:`Observation` (cloud, normals, weights, view).
    settings : :class:`CompletionSettings` (``igr.completion``; None: the schema's defaults). ``steps``
        optimisation steps G; a shape sample is kept every ``sample_every`` (``shape_samples: trajectory``).
    start : :class:`Start`, a warm start and/or a kept frame; None: a fresh start.
    free : :class:`FreeSegments`, the finger's free paths, or None.
    seed : seed of the latent init, the noise and the mini-batches.

    With ``shape_samples: chains`` (``chains`` = C > 1) C latents (and frame shifts) are optimised
    side by side in one batch from independent starts, on the same mini-batches; chain 0 is the
    reconstruction and the C final latents are the shape samples. With ``shape_samples:
    trajectory`` (the paper) one chain runs and its latent is kept every ``sample_every`` steps.

    Raises ``ValueError`` for an empty cloud, NaN coordinates or fewer points than a mini-batch.
    """
    cfg = CompletionSettings() if settings is None else settings
    start = Start() if start is None else start
    obs = observation
    steps, every, batch = int(cfg.steps), int(cfg.sample_every), int(cfg.points_per_step)
    if steps < 1 or every < 1:
        raise ValueError(f"complete: steps ({steps}) and sample_every ({every}) must be positive")
    mode = str(cfg.shape_samples)
    if mode not in ("chains", "trajectory"):
        raise ValueError(f"igr.completion.shape_samples must be 'chains' or 'trajectory', got {mode!r}")
    chains = max(1, int(cfg.chains)) if mode == "chains" else 1
    precision, _ = resolve_precision(str(cfg.precision), str(model.device), "igr.completion.precision")
    pts_m, nrm = _check_cloud(obs.points_m, obs.normals_m, batch)
    if nrm is None:
        nrm = estimate_normals(pts_m, obs.camera_position_m)
    d = model.latent_size
    gen = torch.Generator().manual_seed(int(seed))

    fixed = start.frame is not None
    base = start.frame if fixed else NormFrame.from_points(pts_m)
    w_t = _normal_weights(obs.normal_weights, len(pts_m))
    optimise_offset = (not fixed) and obs.view_direction is not None and bool(cfg.optimise_offset)
    v = _unit(obs.view_direction)
    z = _initial_latents(cfg, d, chains, start.latents, gen).to(model.device).requires_grad_(True)
    offset0 = _initial_offsets(cfg, chains, fixed, optimise_offset, start.offsets_norm, start.centres_m, base, v)
    run = _Run(model=model, cfg=cfg, chains=chains, batch=batch, precision=precision, gen=gen,
               pts_n=torch.as_tensor(base.to_norm(pts_m), dtype=torch.float32),
               nrm_t=torch.as_tensor(nrm, dtype=torch.float32), w_t=w_t,
               v_t=torch.as_tensor(v if v is not None else np.zeros(3), dtype=torch.float32),
               free=_free_sampler(cfg, free, base))
    offset = torch.as_tensor(offset0).requires_grad_(optimise_offset)
    samples, sample_steps, losses, free_final = _optimise(run, z, offset, optimise_offset, bool(offset0.any()),
                                                          steps, every if mode == "trajectory" else 0)
    info = {"points": len(pts_m), "points_per_step": batch, "offset_optimised": optimise_offset, "chains": chains,
            "shape_samples": mode, "precision": precision,
            **({"blas": model.blas_used} if str(cfg.gradient) == "manual" else {})}
    if run.free is not None:
        info.update(free_paths=run.free.paths, free_points_per_step=run.free.points,
                    free_clearance_norm=run.free.clearance, free_space_final=float(free_final))
    return _result(z, offset, optimise_offset, base, v, samples if mode == "trajectory" else None,
                   sample_steps, steps, losses, info)


def _result(z: torch.Tensor, offset: torch.Tensor, optimise_offset: bool, base: NormFrame, v: np.ndarray | None,
            trajectory: list | None, trajectory_steps: list, steps: int, losses: np.ndarray,
            info: dict) -> Completion:
    """The :class:`Completion` of the optimised latents ``z`` (C, d) and frame shifts ``offset`` (C,):
    chain 0's latent and frame, and the shape samples (the kept ``trajectory`` latents, or with None the
    C final latents, each in its own chain's frame)."""
    offsets = offset.detach().cpu().numpy().astype(float)
    latents = z.detach().cpu().numpy().astype(np.float32)
    d = latents.shape[1]
    t = float(offsets[0]) if optimise_offset else 0.0
    out_frame = base if not optimise_offset else NormFrame(base.centre_m + v * t / base.scale, base.scale)
    axis = v if v is not None else np.zeros(3)
    if trajectory is None:
        samples, sample_steps = list(latents), [steps] * len(latents)
        rel = offsets - offsets[0]  # each chain's frame centre relative to chain 0's, along v
        sample_offsets = rel[:, None] * axis[None]
    else:
        samples, sample_steps = trajectory, trajectory_steps
        sample_offsets = np.zeros((len(samples), 3))
    return Completion(
        latent=latents[0],
        shape_samples=np.asarray(samples, dtype=np.float32).reshape(len(samples), d),
        sample_steps=np.asarray(sample_steps, dtype=int),
        frame=out_frame,
        losses=losses,
        offset_norm=t,
        sample_offsets_norm=np.asarray(sample_offsets, dtype=float).reshape(-1, 3),
        chain_latents=latents,
        chain_offsets_norm=(offsets - (offsets[0] if optimise_offset else 0.0)),
        chain_centres_m=base.centre_m[None] + (offsets[:, None] * axis[None]) / base.scale,
        info=info,
    )


def _normal_weights(normal_weights, n: int) -> torch.Tensor | None:
    """Per-point normal weights (n,) as a tensor, checked; None stays None (all 1)."""
    if normal_weights is None:
        return None
    w = np.asarray(normal_weights, dtype=float).reshape(-1)
    if len(w) != n or not np.isfinite(w).all() or (w < 0).any():
        raise ValueError(f"complete: normal_weights must be {n} finite values >= 0, got {w.shape}")
    return torch.as_tensor(w, dtype=torch.float32)


def _unit(view_direction) -> np.ndarray | None:
    """The view direction as a unit (3,) vector, or None."""
    if view_direction is None:
        return None
    v = np.asarray(view_direction, dtype=float).reshape(3)
    if not np.isfinite(v).all() or np.linalg.norm(v) == 0:
        raise ValueError(f"complete: view_direction {v} is not a finite non-zero vector")
    return v / np.linalg.norm(v)


def _initial_offsets(cfg: CompletionSettings, chains: int, fixed: bool, optimise_offset: bool, init_offsets,
                     init_centres_m, base: NormFrame, v: np.ndarray | None) -> np.ndarray:
    """(chains,) float32 starting shifts along the view axis: a fixed frame's previous shifts, or where the
    previous centres lie along the axis of a new frame (clamped to [offset_min, offset_max]), else 0."""
    offset0 = np.zeros(chains, dtype=np.float32)
    if fixed and init_offsets is not None and v is not None:
        prev = np.asarray(init_offsets, dtype=np.float32).reshape(-1)
        offset0[: min(chains, len(prev))] = prev[: min(chains, len(prev))]
    elif optimise_offset and init_centres_m is not None:
        prev_c = np.asarray(init_centres_m, dtype=float).reshape(-1, 3)
        t_prev = ((prev_c - base.centre_m) @ v) * base.scale
        t_prev = np.clip(t_prev, float(cfg.offset_min), float(cfg.offset_max))
        m = min(chains, len(t_prev))
        offset0[:m] = t_prev[:m]
    return offset0


@dataclass
class _Run:
    """What the optimisation loop of :func:`complete` reads: the model, the settings, the cloud in the
    normalised frame (points, normals, normal weights), the view axis, the free-space sampler."""

    model: IGRModel
    cfg: CompletionSettings
    chains: int
    batch: int
    precision: str
    gen: torch.Generator
    pts_n: torch.Tensor
    nrm_t: torch.Tensor
    w_t: torch.Tensor | None
    v_t: torch.Tensor
    free: "_FreeSampler | None"


def learning_rates(cfg: CompletionSettings, steps: int) -> np.ndarray | None:
    """(steps,) the factor of each step's learning rates under ``cool_fraction`` / ``cool_lr_factor``: 1 up
    to the cool end, then falling linearly to ``cool_lr_factor`` at the last step; None for constant rates
    (``cool_fraction`` 0, or too few steps to cool)."""
    n_cool = int(round(float(cfg.cool_fraction) * steps))
    if n_cool < 1:
        return None
    factors = np.ones(steps)
    end = float(cfg.cool_lr_factor)
    factors[steps - n_cool:] = 1.0 - (1.0 - end) * np.arange(1, n_cool + 1) / n_cool
    return factors


def _optimise(run: _Run, z: torch.Tensor, offset: torch.Tensor, optimise_offset: bool, shifted0: bool,
              steps: int, every: int) -> tuple[list, list, np.ndarray, float]:
    """Adam on the latents (and the frame shifts when ``optimise_offset``) for ``steps`` steps of the IGR
    loss on random mini-batches; with ``every`` > 0, chain 0's latent is kept after every ``every`` steps.
    Returns (kept latents, their steps, the loss of each step, the last free-space term or NaN)."""
    cfg, net, device = run.cfg, run.model.network, run.model.device
    params = [{"params": [z], "lr": float(cfg.lr)}]
    if optimise_offset:
        params.append({"params": [offset], "lr": float(cfg.offset_lr)})
    opt = Adam(params)  # torch.optim.Adam's update, bit for bit, without importing torch._dynamo (actvh.igr.adam)
    weights = LossWeights(normal=float(cfg.normal_weight), eikonal=float(cfg.eikonal_weight),
                          latent=float(cfg.latent_weight),
                          free_space=float(cfg.free_space_weight) if run.free is not None else 0.0)
    sampling = cfg.sampling(run.model.train_config)  # Eikonal samples as in training (igr.local_sigma, ...)
    net.eval()
    for p in net.parameters():
        p.requires_grad_(False)
    losses = np.empty(steps)
    free_final = float("nan")  # the free-space term of the last step (unweighted)
    samples, sample_steps = [], []
    shifted = optimise_offset or shifted0
    v_t = run.v_t
    mode = str(cfg.gradient)
    if mode not in GRADIENT_MODES:
        raise ValueError(f"igr.completion.gradient must be one of {', '.join(GRADIENT_MODES)}, got {mode!r}")
    manual = mode == "manual"
    shift = offset.detach() if manual else offset  # manual: the shift's derivative is taken by hand below
    blas = run.model.blas_used if manual else "torch"  # igr.blas: the manual gradient's products (actvh.igr.numerics)
    rates = learning_rates(cfg, steps)
    try:
        with denormals_flushed(), Products(blas).threads():  # flushed: 4x faster here (denormals_flushed)
            for step in range(steps):
                if rates is not None:
                    for group, base in zip(opt.groups, (float(cfg.lr), float(cfg.offset_lr))):
                        group["lr"] = base * float(rates[step])
                surf, nrm, eik, nw, fp, clearance = _mini_batch(run, shift if shifted else None, sampling)
                opt.zero_grad()
                if manual:  # the loss's derivatives by hand (actvh.igr.loss.igr_loss_manual), no graph
                    terms, z.grad, surf_grad, free_grad = igr_loss_manual(
                        net, z, surf.to(device), nrm, eik, weights, run.precision, normal_weights=nw,
                        free_points=fp, free_clearance=clearance, blas=blas)
                    if optimise_offset:  # the surface (and free-space) points move by -offset * v
                        o_grad = -(surf_grad @ v_t.to(surf_grad)).sum(dim=-1)
                        if free_grad is not None:
                            o_grad -= (free_grad @ v_t.to(free_grad)).sum(dim=-1)
                        offset.grad = o_grad.to(offset.dtype)
                else:
                    loss, terms = igr_loss(net, z, surf.to(device), nrm, eik, weights, run.precision,
                                           normal_weights=nw, free_points=fp, free_clearance=clearance,
                                           gradient_mode=mode)
                    loss.backward()
                opt.step()
                if optimise_offset:
                    with torch.no_grad():
                        offset.clamp_(float(cfg.offset_min), float(cfg.offset_max))
                losses[step] = terms["total"]
                free_final = terms.get("free_space", free_final)
                if every and (step + 1) % every == 0:
                    samples.append(z[0].detach().cpu().numpy().copy())
                    sample_steps.append(step + 1)
    finally:
        for p in net.parameters():
            p.requires_grad_(True)
    return samples, sample_steps, losses, free_final


def _mini_batch(run: _Run, shift: torch.Tensor | None, sampling: tuple[float, float, float]):
    """One step's points, drawn from ``run.gen`` in a fixed order: ``points_per_step`` cloud points (C, b, 3)
    and their normals and normal weights, the Eikonal samples around them, and the points along the free
    paths (or None) with the clearance; each chain's points moved by ``-shift * v`` into its frame."""
    chains, device = run.chains, run.model.device
    idx = torch.randperm(len(run.pts_n), generator=run.gen)[:run.batch]
    surf = run.pts_n[idx][None].expand(chains, -1, -1)
    if shift is not None:
        surf = surf - shift[:, None, None] * run.v_t
    eik = eikonal_points(surf.detach(), *sampling, generator=run.gen)
    nw = None if run.w_t is None else run.w_t[idx][None].expand(chains, -1)
    fp, clearance = None, 0.0
    if run.free is not None:  # points along the free paths, in each chain's frame
        fp = run.free.sample(run.gen)[None].expand(chains, -1, -1)
        if shift is not None:
            fp = fp - shift[:, None, None] * run.v_t
        fp, clearance = fp.to(device), run.free.clearance
    nrm = run.nrm_t[idx][None].expand(chains, -1, -1).to(device)
    return surf, nrm, eik.to(device), nw, fp, clearance
