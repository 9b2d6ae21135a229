"""Which precision the network runs in: bf16 where the CPU does it well, fp32 where it does not.

bf16 autocast is 3-4x faster than fp32 on CPUs with AMX (Intel Sapphire Rapids and later) and about 4x
*slower* on CPUs without bf16 units (measured on the same kind of machine: 46-50 GFLOP/s fp32 and 11-12
GFLOP/s bf16 for a 1024 x 1024 matmul on one thread). ``auto`` picks bf16 when ``/proc/cpuinfo`` lists
``amx_bf16``; elsewhere (no AMX, or no cpuinfo) it times a small matmul once per process in both
precisions and picks bf16 only when it is clearly (1.3x) faster. On an AMD EPYC with AVX-512 and
``avx512_bf16`` but no AMX (2026-12-20) that timing finds bf16 4x faster (0.27 against 1.0-1.1 ms), so
``auto`` trains in bf16 there, and the default training gives the shipped checkpoint
(``models/igr_default``, bf16 on the AMX machine the project then used) bit for bit (docs/igr.md). On a
CUDA device ``auto`` is bf16 where the GPU supports it.

What the choice changes (docs/igr.md): training follows another rounding path, so an ``auto``
checkpoint trained in bf16 and one trained in fp32 differ (both are recorded in ``model.json``);
the occupancy grids of :meth:`IGRModel.sign_sdf` are sign-exact either way (bf16 values near the
surface are recomputed in fp32); the completion is fp32 by default.
"""

from __future__ import annotations

import functools
import time
from pathlib import Path

import torch

CHOICES = ("auto", "fp32", "bf16")


#: the flags a timing is quoted with (the kinds of CPU these machines have differ in them)
TIMING_FLAGS = ("amx_bf16", "avx512_bf16", "avx512f", "avx2")


def cpu_flags(cpuinfo: str | None = None, names=("amx_bf16", "amx_tile", "avx512_bf16")) -> set[str]:
    """Which of ``names`` (default the bf16-related flags; :data:`TIMING_FLAGS` for a timing) this CPU
    has, from ``/proc/cpuinfo`` (or the text given); empty where it cannot be read."""
    if cpuinfo is None:
        try:
            cpuinfo = Path("/proc/cpuinfo").read_text()
        except OSError:
            return set()
    words = set(cpuinfo.split())
    return {f for f in names if f in words}


def _matmul_seconds(dtype: torch.dtype, n: int = 384, reps: int = 5) -> float:
    a = torch.randn(n, n).to(dtype)
    b = torch.randn(n, n).to(dtype)
    torch.mm(a, b)  # warm-up
    best = float("inf")
    for _ in range(reps):
        t0 = time.perf_counter()
        torch.mm(a, b)
        best = min(best, time.perf_counter() - t0)
    return best


@functools.lru_cache(maxsize=None)
def bf16_evidence(device: str = "cpu") -> dict:
    """Whether bf16 autocast pays on ``device``: ``fast``, ``why`` (the reason, without measured times)
    and, where a timing decided, ``matmul_fp32_s`` and ``matmul_bf16_s`` (a 384^2 product's best of 5),
    kept apart so that two runs' records differ only in keys named as times."""
    if torch.device(device).type == "cuda":
        ok = bool(torch.cuda.is_available() and torch.cuda.is_bf16_supported())
        return {"fast": ok, "why": f"cuda bf16 supported: {ok}"}
    flags = cpu_flags()
    capability = torch.backends.cpu.get_cpu_capability()
    if "amx_bf16" in flags:
        return {"fast": True, "why": f"CPU flags {sorted(flags)} (AMX), torch capability {capability}"}
    t32, t16 = _matmul_seconds(torch.float32), _matmul_seconds(torch.bfloat16)
    return {"fast": t16 * 1.3 < t32,
            "why": f"CPU flags {sorted(flags) or 'without amx_bf16/avx512_bf16'}, torch capability {capability}; "
                   "a 384^2 matmul in bf16 is fast when 1.3x faster than in fp32",
            "matmul_fp32_s": t32, "matmul_bf16_s": t16}


def bf16_is_fast(device: str = "cpu") -> tuple[bool, str]:
    """``(fast, why)``: whether bf16 autocast pays on ``device``, and the evidence with its times, for the logs."""
    e = bf16_evidence(device)
    times = (f"; 384^2 matmul fp32 {e['matmul_fp32_s'] * 1e3:.2f} ms, bf16 {e['matmul_bf16_s'] * 1e3:.2f} ms"
             if "matmul_fp32_s" in e else "")
    return e["fast"], e["why"] + times


def resolve_precision(setting: str, device: str = "cpu", key: str = "igr.precision") -> tuple[str, str]:
    """``(precision, why)`` for a config setting in :data:`CHOICES`: ``auto`` becomes ``bf16`` or
    ``fp32`` by :func:`bf16_is_fast`; an explicit setting is kept. ``key`` names the setting in errors."""
    if setting not in CHOICES:
        raise ValueError(f"{key} must be one of {list(CHOICES)}, got {setting!r}")
    if setting != "auto":
        return setting, f"{key}: {setting} (set explicitly)"
    fast, why = bf16_is_fast(str(device))
    return ("bf16" if fast else "fp32"), f"{key}: auto -> {'bf16' if fast else 'fp32'} ({why})"
