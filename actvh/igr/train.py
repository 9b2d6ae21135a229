"""Training of the multi-shape IGR auto-decoder (paper section III-B).

Every (object, rotation) slice of ``results/dataset/<object>/samples.npz`` is one training shape
with its own learned latent. Each step takes a mini-batch of ``shapes_per_batch`` shapes and
``points_per_shape`` random surface points of each, adds the Eikonal samples and minimises
:func:`actvh.igr.loss.igr_loss`. Adam on the network, SparseAdam on the latents (only the rows of
the batch move), both learning rates multiplied by ``lr_gamma`` every ``lr_step_epochs`` epochs.

The run writes a checkpoint (network, latents, optimiser states, loss history) every
``checkpoint_every`` epochs, atomically (temporary file + ``os.replace``), and resumes from it
when restarted with the same configuration and data. Given the seed, training on the CPU is
deterministic (per-epoch random generators derived from ``(seed, epoch)``), including across a
resume.
"""

from __future__ import annotations

import csv
import logging
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

import numpy as np
import torch

from actvh.core.files import DamagedFile, check_torch_file

from .loss import LossWeights, eikonal_points, igr_loss
from .network import NETWORK_KEYS, IGRNetwork, build_network, network_config
from .numerics import denormals_flushed
from .precision import resolve_precision

log = logging.getLogger(__name__)

#: schema defaults of the training keys of the ``igr:`` block (the network keys are in network.py).
TRAIN_DEFAULTS: dict[str, Any] = {
    "epochs": 35,
    "shapes_per_batch": 32,
    "points_per_shape": 256,
    "points_pool": 16384,
    "lr_network": 0.005,
    "lr_latent": 0.01,
    "lr_step_epochs": 35,
    "lr_gamma": 0.5,
    "normal_weight": 1.0,
    "eikonal_weight": 0.1,
    "latent_weight": 0.001,
    "local_sigma": 0.01,
    "global_extent": 1.8,
    "uniform_fraction": 0.125,
    "latent_init_std": None,
    "precision": "auto",
    "device": "cpu",
    "seed": 0,
    "checkpoint_every": 5,
    "rotations": None,
}

#: keys whose change makes an existing checkpoint unusable for resuming.
_RESUME_KEYS = NETWORK_KEYS + tuple(k for k in TRAIN_DEFAULTS if k not in ("epochs", "checkpoint_every", "device"))


def training_config(igr_config: dict[str, Any]) -> dict[str, Any]:
    """The training keys of an ``igr:`` block with defaults filled in."""
    cfg = dict(TRAIN_DEFAULTS)
    cfg.update({k: v for k, v in igr_config.items() if k in TRAIN_DEFAULTS})
    return cfg


def load_training_samples(
    paths: Sequence[str | os.PathLike], pool: int, seed: int, rotations: Sequence[str] | None = None,
) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """Read the training shapes from ``samples.npz`` files.

    Parameters
    ----------
    paths : files ``results/dataset/<object>/samples.npz`` with ``points`` (R, N, 3) float32,
        ``normals`` (R, N, 3) float32 (normalised frame, unit outward normals), ``rotations`` (R,).
    pool : points kept per shape (a random subset of the N, fixed by ``seed``; all if N <= pool).
    seed : seed of the subset.
    rotations : keep only these rotation labels (None: all).

    Returns
    -------
    points : (S, K, 3) float32, normals : (S, K, 3) float32, names : S labels ``"<object>@<rotation>"``.
    """
    if not paths:
        raise ValueError("IGR training got no samples.npz files (config train_objects is empty?)")
    rng = np.random.default_rng(seed)
    pts_all, nrm_all, names = [], [], []
    for path in paths:
        path = Path(path)
        obj = path.parent.name
        if not path.exists():
            raise FileNotFoundError(f"training samples of {obj}: {path} does not exist")
        with np.load(path, allow_pickle=False) as data:
            for key in ("points", "normals", "rotations"):
                if key not in data:
                    raise ValueError(f"{path}: no '{key}' array (expected points, normals, rotations)")
            pts, nrm, rots = data["points"], data["normals"], [str(r) for r in data["rotations"]]
        if pts.ndim != 3 or pts.shape[-1] != 3 or nrm.shape != pts.shape or len(rots) != pts.shape[0]:
            raise ValueError(f"{path}: points {pts.shape} / normals {nrm.shape} / rotations ({len(rots)}) "
                             "must be (R, N, 3), (R, N, 3), (R,)")
        if not (np.isfinite(pts).all() and np.isfinite(nrm).all()):
            raise ValueError(f"{path}: points or normals contain NaN/inf")
        n = pts.shape[1]
        for r, label in enumerate(rots):
            if rotations is not None and label not in rotations:
                continue
            idx = rng.choice(n, size=pool, replace=False) if n > pool else np.arange(n)
            pts_all.append(np.ascontiguousarray(pts[r, idx], dtype=np.float32))
            nrm_all.append(np.ascontiguousarray(nrm[r, idx], dtype=np.float32))
            names.append(f"{obj}@{label}")
    if not names:
        raise ValueError(f"no training shapes left after selecting rotations {rotations}")
    k = min(len(p) for p in pts_all)
    points = np.stack([p[:k] for p in pts_all])
    normals = np.stack([p[:k] for p in nrm_all])
    return points, normals, names


def _atomic_save(obj: Any, path: Path) -> None:
    tmp = path.with_name(path.name + f".tmp{os.getpid()}")
    torch.save(obj, tmp)
    os.replace(tmp, path)


def _lr_factor(cfg: dict[str, Any], epoch: int) -> float:
    return float(cfg["lr_gamma"]) ** (epoch // max(1, int(cfg["lr_step_epochs"])))


def resolve_device(name: str) -> torch.device:
    """``torch.device`` for ``igr.device``; a clear error when CUDA is asked for but absent."""
    if name == "cpu":
        return torch.device("cpu")
    if name.startswith("cuda"):
        if not torch.cuda.is_available():
            raise RuntimeError(f"igr.device is {name!r} but this torch build sees no CUDA device; set igr.device: cpu")
        return torch.device(name)
    raise ValueError(f"igr.device must be 'cpu' or 'cuda', got {name!r}")


@dataclass
class _TrainingState:
    """What one training run updates and its checkpoint keeps.

    ``latents`` is an (S, d) sparse embedding, one row per name of ``names``; ``config`` is the full
    ``igr:`` block with defaults (``precision_chosen`` added) that a checkpoint must match to resume;
    ``history`` holds one row per epoch trained, this run's and the resumed ones'. ``start_epoch``
    and ``elapsed_before`` (seconds) come from the checkpoint resumed (0 when starting over);
    ``t0`` is the wall-clock time this run's epochs started.
    """

    network: IGRNetwork
    latents: torch.nn.Embedding
    opt_net: torch.optim.Adam
    opt_lat: torch.optim.SparseAdam
    names: list[str]
    config: dict[str, Any]
    history: list[dict[str, float]] = field(default_factory=list)
    start_epoch: int = 0
    elapsed_before: float = 0.0
    t0: float = 0.0

    def elapsed_s(self) -> float:
        """Seconds of training so far, the resumed runs' included."""
        return self.elapsed_before + time.time() - self.t0


def _resolved_config(igr_config: dict[str, Any]) -> tuple[dict[str, Any], dict[str, Any], torch.device]:
    """``(cfg, full_cfg, device)``: the training keys with defaults and ``precision`` resolved from
    ``auto``, the whole block as the checkpoint records it, and the torch device."""
    cfg = training_config(igr_config)
    full_cfg = {**igr_config, **network_config(igr_config), **cfg}
    device = resolve_device(str(cfg["device"]))
    cfg["precision"], why = resolve_precision(str(cfg["precision"]), str(device))
    full_cfg["precision_chosen"] = cfg["precision"]
    log.info("precision: %s", why)
    return cfg, full_cfg, device


def _training_tensors(
    sample_paths: Sequence[str | os.PathLike], data: tuple[np.ndarray, np.ndarray, list[str]] | None,
    cfg: dict[str, Any], device: torch.device,
) -> tuple[torch.Tensor, torch.Tensor, list[str]]:
    """The point pool on ``device``: points (S, K, 3), normals (S, K, 3) (normalised frame) and the S
    shape names, read from ``sample_paths`` unless ``data`` gives them."""
    t_load = time.time()
    if data is None:
        points_np, normals_np, names = load_training_samples(sample_paths, int(cfg["points_pool"]), int(cfg["seed"]),
                                                             cfg["rotations"])
    else:
        points_np, normals_np, names = data
    n_shapes, pool = points_np.shape[:2]
    p = int(cfg["points_per_shape"])
    if pool < p:
        raise ValueError(f"igr.points_per_shape ({p}) exceeds the points available per shape ({pool})")
    log.info("training data: %d shapes x %d points (%.1f s to load)", n_shapes, pool, time.time() - t_load)
    return torch.from_numpy(points_np).to(device), torch.from_numpy(normals_np).to(device), names


def _new_state(full_cfg: dict[str, Any], cfg: dict[str, Any], names: list[str], n_shapes: int,
               device: torch.device) -> _TrainingState:
    """The initialised network (weights from ``seed``), ``n_shapes`` latents from
    N(0, ``latent_init_std``^2) (default 1/d; generator ``seed + 1``) and their optimisers."""
    seed = int(cfg["seed"])
    network = build_network(full_cfg, seed=seed).to(device)
    d = network.latent_size
    std = cfg["latent_init_std"] if cfg["latent_init_std"] is not None else 1.0 / max(1, d)
    gen0 = torch.Generator().manual_seed(seed + 1)
    latents = torch.nn.Embedding(n_shapes, d, sparse=True).to(device)
    with torch.no_grad():
        latents.weight.copy_(torch.randn((n_shapes, d), generator=gen0) * float(std))
    opt_net = torch.optim.Adam(network.parameters(), lr=float(cfg["lr_network"]))
    opt_lat = torch.optim.SparseAdam(latents.parameters(), lr=float(cfg["lr_latent"]))
    return _TrainingState(network, latents, opt_net, opt_lat, names, full_cfg)


def _resume(state: _TrainingState, checkpoint_path: Path, device: torch.device) -> None:
    """Load the network, latents, optimiser states and history of ``checkpoint_path`` into ``state``
    when it was made with the same resume keys and shapes; else leave ``state`` as it is (and say so)."""
    if not checkpoint_path.exists():
        return
    try:
        check_torch_file(checkpoint_path, fix=None)
        ckpt = torch.load(checkpoint_path, map_location=device, weights_only=False)
        if not isinstance(ckpt, dict) or not {"network", "latents", "epoch", "history"} <= set(ckpt):
            raise DamagedFile(checkpoint_path, "is not a training checkpoint of actvh.igr.train", None)
    except Exception as exc:  # a damaged checkpoint costs the epochs since the start, not the run
        why = exc.problem if isinstance(exc, DamagedFile) else f"{type(exc).__name__}: {exc}"
        log.warning("checkpoint %s cannot be read (%s); training starts over", checkpoint_path, why)
        print(f"WARNING checkpoint {checkpoint_path} cannot be read ({why}); training starts over",
              file=sys.__stderr__ or sys.stderr, flush=True)
        return
    same_cfg = all(ckpt.get("config", {}).get(k) == state.config.get(k) for k in _RESUME_KEYS)
    if not (same_cfg and ckpt.get("shape_names") == state.names):
        log.warning("checkpoint %s was made with another configuration or data; starting over", checkpoint_path)
        return
    state.network.load_state_dict(ckpt["network"])
    with torch.no_grad():
        state.latents.weight.copy_(ckpt["latents"])
    state.opt_net.load_state_dict(ckpt["optimizer_network"])
    state.opt_lat.load_state_dict(ckpt["optimizer_latent"])
    state.history = list(ckpt["history"])
    state.start_epoch = int(ckpt["epoch"])
    state.elapsed_before = float(ckpt.get("elapsed_s", 0.0))
    log.info("resuming from %s at epoch %d", checkpoint_path, state.start_epoch)


def _train_step(
    state: _TrainingState, points_t: torch.Tensor, normals_t: torch.Tensor, idx: torch.Tensor,
    gen: torch.Generator, cfg: dict[str, Any], weights: LossWeights, epoch: int, device: torch.device,
) -> dict[str, float]:
    """One optimiser step on the shapes ``idx`` (B,): ``points_per_shape`` random pool points of each
    (drawn from ``gen``, then the Eikonal samples from ``gen``). Returns the loss terms."""
    pidx = torch.randint(points_t.shape[1], (len(idx), int(cfg["points_per_shape"])), generator=gen).to(device)
    surf = points_t[idx[:, None], pidx]
    nrm = normals_t[idx[:, None], pidx]
    eik = eikonal_points(surf.cpu(), float(cfg["local_sigma"]), float(cfg["global_extent"]),
                         float(cfg["uniform_fraction"]), generator=gen).to(device)
    z = state.latents(idx)
    loss, terms = igr_loss(state.network, z, surf, nrm, eik, weights, str(cfg["precision"]))
    if not np.isfinite(terms["total"]):
        raise FloatingPointError(f"IGR training loss became {terms['total']} at epoch {epoch + 1}")
    state.opt_net.zero_grad(set_to_none=True)
    state.opt_lat.zero_grad(set_to_none=True)
    loss.backward()
    state.opt_net.step()
    state.opt_lat.step()
    return terms


def _train_epoch(
    state: _TrainingState, points_t: torch.Tensor, normals_t: torch.Tensor, cfg: dict[str, Any],
    weights: LossWeights, epoch: int, device: torch.device,
) -> tuple[dict[str, float], int]:
    """One pass over the shapes in a random order (generator from ``(seed, epoch)``), in batches of
    ``shapes_per_batch``, at the learning rates of ``epoch``. Returns the history row of the epoch
    (mean loss terms, learning rates, ``elapsed_s``) and the number of steps."""
    factor = _lr_factor(cfg, epoch)
    for g in state.opt_net.param_groups:
        g["lr"] = float(cfg["lr_network"]) * factor
    for g in state.opt_lat.param_groups:
        g["lr"] = float(cfg["lr_latent"]) * factor
    gen = torch.Generator().manual_seed(int(cfg["seed"]) * 1_000_003 + epoch)
    n_shapes, b = points_t.shape[0], int(cfg["shapes_per_batch"])
    order = torch.randperm(n_shapes, generator=gen)
    sums: dict[str, float] = {}
    steps = 0
    state.network.train()
    with denormals_flushed():  # the network's work only (actvh.igr.numerics.denormals_flushed)
        for a in range(0, n_shapes, b):
            terms = _train_step(state, points_t, normals_t, order[a:a + b].to(device), gen, cfg, weights, epoch,
                                device)
            for k, v in terms.items():
                sums[k] = sums.get(k, 0.0) + v
            steps += 1
    elapsed = state.elapsed_s()
    row = {"epoch": epoch + 1, **{k: v / steps for k, v in sums.items()},
           "lr_network": float(cfg["lr_network"]) * factor, "lr_latent": float(cfg["lr_latent"]) * factor,
           "elapsed_s": elapsed}
    return row, steps


def _log_epoch(state: _TrainingState, row: dict[str, float], epochs: int, steps: int) -> None:
    """The progress line of the epoch of ``row``: loss terms, learning rate, seconds, steps per second."""
    log.info("epoch %d/%d loss %.5f (surface %.5f normal %.4f eikonal %.4f latent %.4f) lr %.2g "
             "elapsed %.0f s (%.2f steps/s)", row["epoch"], epochs, row["total"], row["surface"], row["normal"],
             row["eikonal"], row["latent"], row["lr_network"], row["elapsed_s"],
             steps * (row["epoch"] - state.start_epoch) / max(1e-9, time.time() - state.t0))


def _snapshot(state: _TrainingState, epoch: int, with_optimizer: bool) -> dict[str, Any]:
    """The checkpoint dict after ``epoch`` epochs (tensors on the CPU); the optimiser states only
    in the resumable checkpoint."""
    out = {
        "network": {k: v.detach().cpu() for k, v in state.network.state_dict().items()},
        "latents": state.latents.weight.detach().cpu().clone(),
        "shape_names": list(state.names),
        "config": state.config,
        "epoch": epoch,
        "history": list(state.history),
        "elapsed_s": state.elapsed_s(),
    }
    if with_optimizer:
        out["optimizer_network"] = state.opt_net.state_dict()
        out["optimizer_latent"] = state.opt_lat.state_dict()
    return out


def _write_model(final: dict[str, Any], model_path: Path, loss_csv: str | os.PathLike | None,
                 loss_png: str | os.PathLike | None) -> None:
    """The outputs of a finished training: ``model_path``, ``loss_csv`` and ``loss_png``."""
    _atomic_save(final, model_path)
    if loss_csv:
        write_loss_csv(final["history"], loss_csv)
    if loss_png:
        plot_loss(final["history"], loss_png)
    log.info("wrote %s after %d epochs, %.0f s of training", model_path, len(final["history"]), final["elapsed_s"])


def train(
    sample_paths: Sequence[str | os.PathLike],
    igr_config: dict[str, Any],
    model_path: str | os.PathLike,
    loss_csv: str | os.PathLike | None = None,
    loss_png: str | os.PathLike | None = None,
    checkpoint_path: str | os.PathLike | None = None,
    data: tuple[np.ndarray, np.ndarray, list[str]] | None = None,
    max_epochs_this_run: int | None = None,
) -> dict[str, Any]:
    """Train the IGR auto-decoder and write ``model_path`` (checkpoint without optimiser states).

    Parameters
    ----------
    sample_paths : the ``samples.npz`` of every training object (ignored when ``data`` is given).
    igr_config : the ``igr:`` config block.
    model_path : output checkpoint: ``network`` (state dict), ``latents`` (S, d), ``shape_names``,
        ``config``, ``epoch``, ``history``, ``elapsed_s``.
    loss_csv, loss_png : per-epoch loss table and its plot.
    checkpoint_path : resumable checkpoint (default ``<model_path dir>/checkpoint.pt``).
    data : (points (S, K, 3), normals (S, K, 3), names) instead of reading files (tests).
    max_epochs_this_run : stop after this many epochs in this call (to test resuming).

    Returns the final checkpoint dict.
    """
    with denormals_flushed():  # before any parallel work: torch's worker threads start flushing too
        pass
    cfg, full_cfg, device = _resolved_config(igr_config)
    model_path = Path(model_path)
    model_path.parent.mkdir(parents=True, exist_ok=True)
    checkpoint_path = Path(checkpoint_path) if checkpoint_path else model_path.parent / "checkpoint.pt"
    points_t, normals_t, names = _training_tensors(sample_paths, data, cfg, device)
    state = _new_state(full_cfg, cfg, names, points_t.shape[0], device)
    weights = LossWeights(normal=float(cfg["normal_weight"]), eikonal=float(cfg["eikonal_weight"]),
                          latent=float(cfg["latent_weight"]))
    _resume(state, checkpoint_path, device)

    epochs = int(cfg["epochs"])
    end_epoch = epochs if max_epochs_this_run is None else min(epochs, state.start_epoch + max_epochs_this_run)
    state.t0 = time.time()
    for epoch in range(state.start_epoch, end_epoch):
        row, steps = _train_epoch(state, points_t, normals_t, cfg, weights, epoch, device)
        state.history.append(row)
        _log_epoch(state, row, epochs, steps)
        if (epoch + 1) % max(1, int(cfg["checkpoint_every"])) == 0 or epoch + 1 == end_epoch:
            _atomic_save(_snapshot(state, epoch + 1, True), checkpoint_path)
            if loss_csv:
                write_loss_csv(state.history, loss_csv)

    final = _snapshot(state, len(state.history), False)
    if len(state.history) >= epochs:
        _write_model(final, model_path, loss_csv, loss_png)
    return final


def write_loss_csv(history: list[dict[str, float]], path: str | os.PathLike) -> None:
    """One row per epoch: epoch, total, surface, normal, eikonal, latent, lr_network, lr_latent, elapsed_s."""
    cols = ["epoch", "total", "surface", "normal", "eikonal", "latent", "lr_network", "lr_latent", "elapsed_s"]
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=cols, extrasaction="ignore")
        w.writeheader()
        w.writerows(history)
    os.replace(tmp, path)


def plot_loss(history: list[dict[str, float]], path: str | os.PathLike) -> None:
    """Loss terms per epoch (log scale) to a PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ep = [h["epoch"] for h in history]
    fig, ax = plt.subplots(figsize=(6, 4))
    for k in ("total", "surface", "normal", "eikonal", "latent"):
        ax.plot(ep, [max(h[k], 1e-8) for h in history], label=k)
    ax.set_yscale("log")
    ax.set_xlabel("epoch")
    ax.set_ylabel("loss term")
    ax.set_title("IGR training loss")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def write_model_info(ckpt: dict[str, Any], path: str | os.PathLike, repo_dir: str | os.PathLike | None = None,
                     threads: int | None = None) -> dict[str, Any]:
    """Write ``model.json`` beside a checkpoint: the git commit (and whether the tree had local changes),
    the ``igr:`` config, epochs, training seconds, shapes, final loss terms, torch version, threads."""
    import json
    import platform
    import subprocess

    commit, dirty, changed = None, None, []
    if repo_dir is not None:
        try:
            commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=repo_dir, capture_output=True, text=True,
                                    check=True).stdout.strip()
            changed = subprocess.run(["git", "status", "--porcelain", "--", "actvh/igr", "workflow", "config"],
                                     cwd=repo_dir, capture_output=True, text=True, check=True).stdout.splitlines()
            dirty = bool(changed)
        except (OSError, subprocess.CalledProcessError):
            commit = None
    info = {
        "commit": commit,
        "uncommitted_changes": dirty,
        "changed_files": changed,
        "config": ckpt["config"],
        "epochs": ckpt["epoch"],
        "training_seconds": round(float(ckpt["elapsed_s"]), 1),
        "shapes": len(ckpt["shape_names"]),
        "final_loss": ckpt["history"][-1] if ckpt["history"] else None,
        "torch": torch.__version__,
        "machine": platform.machine(),
        "threads": threads,
    }
    Path(path).write_text(json.dumps(info, indent=2, default=str) + "\n")
    return info
