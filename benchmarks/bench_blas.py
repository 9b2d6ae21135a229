"""The completion's matrix products in torch's BLAS against numpy's, one thread (run by hand).

    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_blas.py [--rounds 3] [--repeat 300]

The products of one completion step of the default network (6 x 192, skip at 3) on 544 rows (256
surface + 288 Eikonal points, k = 0) and 672 rows (plus 128 free-space points after a touch):
``x @ w.T`` as ``IGRNetwork`` computes them, in torch (``torch.mm``; MKL in the pip wheels) and in
numpy (its own BLAS, OpenBLAS in the pip wheels; numpy's BLAS threads are not torch's, hence
``OPENBLAS_NUM_THREADS=1``). Prints GFLOP/s per shape (median over rounds), the ratio and the CPU flags.
A measurement for choosing a BLAS per CPU, which the completion does not do (torch's is used).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import torch

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

SHAPES = [(544, 192, 192), (544, 192, 61), (544, 64, 192), (672, 192, 192)]  # rows, in, out


def per_call_us(fn, repeat: int) -> float:
    fn()
    t0 = time.perf_counter()
    for _ in range(repeat):
        fn()
    return (time.perf_counter() - t0) / repeat * 1e6


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--repeat", type=int, default=300)
    args = ap.parse_args(argv)
    torch.set_num_threads(1)
    try:
        words = set(Path("/proc/cpuinfo").read_text().split())
    except OSError:
        words = set()
    flags = [f for f in ("avx2", "avx512f", "avx512_bf16", "amx_bf16") if f in words] or ["(unknown)"]
    print(f"CPU: torch capability {torch.backends.cpu.get_cpu_capability()}, flags {' '.join(flags)}; "
          "one torch thread")
    gflops: dict[tuple, list[float]] = {}
    gen = torch.Generator().manual_seed(0)
    for _ in range(args.rounds):
        for rows, k, n in SHAPES:
            x, w = torch.randn(rows, k, generator=gen), torch.randn(n, k, generator=gen)
            xn, wt = x.numpy(), w.numpy().T
            flop = 2.0 * rows * k * n
            for name, fn in (("torch", lambda: x @ w.T), ("numpy", lambda: xn @ wt)):
                gflops.setdefault((rows, k, n, name), []).append(flop / per_call_us(fn, args.repeat) / 1e3)
    print(f"{'rows x in -> out':<18} {'torch GFLOP/s':>14} {'numpy GFLOP/s':>14} {'numpy / torch':>14}")
    for rows, k, n in SHAPES:
        a, b = float(np.median(gflops[(rows, k, n, "torch")])), float(np.median(gflops[(rows, k, n, "numpy")]))
        print(f"{f'{rows} x {k} -> {n}':<18} {a:>14.1f} {b:>14.1f} {b / a:>13.2f}x")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
