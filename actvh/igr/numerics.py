"""The network's numerics on a CPU: flushing denormal floats around its work, and which library does
its matrix products where no autograd graph is needed.

**Denormals** (:func:`denormals_flushed`): Softplus with beta 100 drives activations and their
gradients into the denormal range, which is many times slower on a CPU; the network's work
(completion, SDF evaluations, training steps) runs with them flushed to zero, and nothing else does
(scipy's k-d trees can crash under the flush).

**Products** (``igr.blas``): the manual gradient (``igr.completion.gradient: manual``) and the SDF grids
run the network without autograd, so their products can go through any BLAS. torch's pip wheels bring
MKL, numpy's bring OpenBLAS; on the AMD EPYC machines of this project OpenBLAS does the completion's
products 1.26-1.64x faster on one thread where the CPU has AVX2 only, 2.1-2.8x where it has AVX-512
(docs/igr.md). ``auto`` picks numpy's OpenBLAS on AMD CPUs (``AuthenticAMD`` in ``/proc/cpuinfo``) when
numpy's BLAS is OpenBLAS, torch's elsewhere (MKL, and oneDNN's AMX kernels on Intel CPUs that have them).
The choice is read from the machine and the environment, not timed, so one machine always makes the same
choice. What it changes: the products' sums run in another order, so values differ in the last bits
(about 1e-7 relative), as between two CPUs; the completion follows the same path otherwise.
"""

from __future__ import annotations

import contextlib
import functools
import threading
from pathlib import Path

import numpy as np
import torch

CHOICES = ("auto", "torch", "numpy")
#: ``igr.blas``'s schema default (the library when the config does not name one).
DEFAULT = "auto"


def cpu_vendor(cpuinfo: str | None = None) -> str:
    """The CPU's ``vendor_id`` from ``/proc/cpuinfo`` (or the text given), '' where it cannot be read."""
    if cpuinfo is None:
        try:
            cpuinfo = Path("/proc/cpuinfo").read_text()
        except OSError:
            return ""
    for line in cpuinfo.splitlines():
        if line.startswith("vendor_id"):
            return line.split(":", 1)[1].strip()
    return ""


@functools.lru_cache(maxsize=None)
def _vendor_here() -> str:
    return cpu_vendor()


@functools.lru_cache(maxsize=None)
def numpy_blas() -> str:
    """The BLAS numpy calls (``openblas``, ``mkl``, ...) as threadpoolctl names it, '' if unknown."""
    try:
        from threadpoolctl import threadpool_info
    except ImportError:  # pragma: no cover - threadpoolctl is a dependency
        return ""
    apis = [i.get("internal_api", "") for i in threadpool_info() if i.get("user_api") == "blas"
            and "numpy" in str(i.get("filepath", ""))]
    return apis[0] if apis else ""


def resolve_blas(setting: str, device: str = "cpu", key: str = "igr.blas",
                 cpuinfo: str | None = None) -> tuple[str, str]:
    """``(blas, why)`` for a setting in :data:`CHOICES`: ``torch`` or ``numpy``, and the evidence for the logs.
    ``auto`` is ``numpy`` on an AMD CPU whose numpy uses OpenBLAS, else ``torch``; off the CPU always ``torch``."""
    if setting not in CHOICES:
        raise ValueError(f"{key} must be one of {list(CHOICES)}, got {setting!r}")
    if torch.device(device).type != "cpu":
        return "torch", f"{key}: {setting} -> torch (device {device})"
    if setting != "auto":
        return setting, f"{key}: {setting}"
    vendor, lib = (_vendor_here() if cpuinfo is None else cpu_vendor(cpuinfo)), numpy_blas()
    use = "numpy" if vendor == "AuthenticAMD" and lib == "openblas" else "torch"
    return use, f"{key}: auto -> {use} (CPU vendor {vendor or 'unknown'}, numpy's BLAS {lib or 'unknown'})"


def _np(t: torch.Tensor) -> np.ndarray:
    return t.detach().numpy()


class Products:
    """``mm(a, w)`` = ``a @ w`` for a (..., k) tensor and a (k, n) matrix, and ``addmm(bias, a, w)``
    = ``bias + a @ w`` (bias (n,)), in torch or, for ``blas == 'numpy'``, in numpy's BLAS on the same
    memory (float32 CPU tensors; the result is a new tensor)."""

    def __init__(self, blas: str = "torch"):
        if blas not in ("torch", "numpy"):
            raise ValueError(f"Products: blas must be 'torch' or 'numpy', got {blas!r}")
        self.blas = blas

    def mm(self, a: torch.Tensor, w: torch.Tensor) -> torch.Tensor:
        if self.blas == "torch" or a.dtype != torch.float32 or w.dtype != torch.float32:
            return a @ w
        a2 = a.reshape(-1, a.shape[-1])
        out = torch.empty(a2.shape[0], w.shape[-1], dtype=torch.float32)  # torch's allocator, 64-byte aligned
        np.matmul(_np(a2), _np(w), out=out.numpy())
        return out.view(*a.shape[:-1], w.shape[-1])

    def addmm(self, bias: torch.Tensor, a: torch.Tensor, w: torch.Tensor) -> torch.Tensor:
        if self.blas == "torch" or a.dtype != torch.float32 or w.dtype != torch.float32:
            return torch.addmm(bias, a.reshape(-1, a.shape[-1]), w).view(*a.shape[:-1], w.shape[-1])
        return self.mm(a, w).add_(bias)

    @contextlib.contextmanager
    def threads(self):
        """numpy's BLAS on as many threads as torch's pool while the block runs (``numpy`` only)."""
        if self.blas != "numpy":
            yield
            return
        from threadpoolctl import threadpool_limits

        with threadpool_limits(limits=max(1, torch.get_num_threads()), user_api="blas"):
            yield


# --------------------------------------------------------------------------- denormals
_FLUSH = threading.local()
_POOL = {"checked": False, "flushes": None}  # torch's worker threads: checked once per process


def pool_flushes_denormals() -> bool:
    """Whether every thread of torch's intra-op pool (``torch.get_num_threads()``) flushes denormal
    floats to zero now: one multiplication of 2^16 denormals per thread, split across the pool."""
    n = max(1, torch.get_num_threads()) * 65536
    # a denormal float32 from its bits (a float conversion under the flush would already give 0)
    x = torch.full((n,), 0x000AAAAA, dtype=torch.int32).view(torch.float32)
    return bool(((x * 1.0) == 0).all())


def _flush_pool_once() -> None:
    """``torch.set_flush_denormal`` sets the calling thread only. Worker threads inherit it when the
    pool starts, so the first flushed block of a process with more than one torch thread starts the
    pool under the flush (when it has not started yet) and checks it; a pool started earlier keeps
    denormals, which is logged once (the network's work there is then slower, not different)."""
    if _POOL["checked"] or torch.get_num_threads() <= 1:
        return
    _POOL["checked"] = True
    _POOL["flushes"] = pool_flushes_denormals()
    if not _POOL["flushes"]:
        import logging

        logging.getLogger(__name__).warning(
            "torch's %d worker threads keep denormal floats (their pool started before the first "
            "flushed block of this process): the network's work on them is slower", torch.get_num_threads())


@contextlib.contextmanager
def denormals_flushed():
    """While the block runs, the CPU flushes denormal floats to zero in this thread; torch's worker
    threads flush from the first block on (started under it, :func:`_flush_pool_once`).

    Softplus with beta 100 drives activations and their gradients into the denormal range far from
    the surface; without flushing, the first 300-step completion of an episode took 26.8 s instead
    of 6.4 s on one core here (benchmarks/speed.py episode, 2026-12-15). Values below 1.2e-38
    become 0, far below any SDF we resolve. Used around network evaluations only (completion,
    :meth:`IGRModel.sdf`, :meth:`IGRModel.sign_sdf`, the training steps): scipy's
    ``cKDTree.query_pairs`` crashes under flush-to-zero (seen in trimesh's ``sample_surface_even``);
    it runs on the calling thread (or threads started from it), whose setting is restored after the
    block, never on torch's pool. Training steps from a trained network's state (one thread,
    2026-12-17): fp32 12.6 s per step without, 0.81 s with; bf16 1.4 s and 0.47 s, with the same
    parameters to the bit (docs/igr.md). Nested blocks are fine.
    """
    depth = getattr(_FLUSH, "depth", 0)
    if depth == 0:
        torch.set_flush_denormal(True)
        _flush_pool_once()
    _FLUSH.depth = depth + 1
    try:
        yield
    finally:
        _FLUSH.depth = depth
        if depth == 0:
            torch.set_flush_denormal(False)
