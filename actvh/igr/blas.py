"""Which library does the network's matrix products where no autograd graph is needed.

The manual gradient (``igr.completion.gradient: manual``) and the SDF grids run the network without
autograd, so their products can go through any BLAS. torch's pip wheels bring MKL, numpy's bring
OpenBLAS; on the AMD EPYC machines of this project OpenBLAS does the completion's products 1.26-1.64x
faster on one thread where the CPU has AVX2 only, 2.1-2.8x where it has AVX-512
(``benchmarks/bench_blas.py``, docs/igr.md). ``auto`` picks numpy's OpenBLAS on AMD CPUs
(``AuthenticAMD`` in ``/proc/cpuinfo``) when numpy's BLAS is OpenBLAS, torch's elsewhere (MKL, and
oneDNN's AMX kernels on Intel CPUs that have them). The choice is read from the machine and the
environment, not timed, so one machine always makes the same choice.

What the choice changes: the products' sums run in another order, so values differ in the last bits
(about 1e-7 relative), as between two CPUs; the completion follows the same path otherwise.
"""

from __future__ import annotations

import contextlib
import functools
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
