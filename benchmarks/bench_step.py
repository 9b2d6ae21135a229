"""One completion step at the paper's network size: the plain IGR formulation against ours, one run.

    python benchmarks/bench_step.py [--size paper|default] [--points 1000] [--rounds 7] [--steps 6] [--chains 3]

Both sides optimise one shape latent of a randomly initialised network (geometric init; the speed does
not depend on the weights) on the same synthetic cloud (a sphere of radius 0.5, normalised frame,
``--points`` surface points per step, the Eikonal points of training: every surface point plus
N(0, 0.01^2) noise and 1/8 as many uniform in [-1.8, 1.8]^3), with Adam, on one thread.

* ``plain``: the formulation of IGR's published code, written here: separate forward passes for the
  surface and the Eikonal points, each gradient by autograd with ``create_graph``, fp32, denormals
  as the CPU leaves them.
* ``plain+ftz``: the same with denormals flushed to zero (to show that effect on its own).
* ``ours fp32`` / ``ours bf16``: :func:`actvh.igr.complete` (one forward pass for surface and
  Eikonal points, network weights frozen, denormals flushed around the network's work), with
  ``precision`` forced. ``ours auto`` is what ``igr.completion.precision: auto`` picks here.
* ``--chains C``: ours optimises C chains batched (``shape_samples: chains``), against C plain
  steps one after the other.

Time: CPU seconds (``time.process_time``) of the optimisation loop per step, one thread, so other work
on the machine disturbs it little; the rounds interleave the variants; medians and ratios to ``plain``
are printed with the CPU flags. Ours is timed as ``complete`` with ``2 * steps`` minus with ``steps``
steps, which removes its set-up.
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

from actvh.igr import build_network, complete  # noqa: E402
from actvh.igr.loss import eikonal_points  # noqa: E402
from actvh.igr.network import IGRModel, gradient  # noqa: E402
from actvh.igr.precision import cpu_flags, resolve_precision  # noqa: E402

SIZES = {
    "paper": {"latent_size": 256, "width": 512, "depth": 8, "skip_in": [4]},
    "default": {"latent_size": 128, "width": 192, "depth": 6, "skip_in": [3]},
}


def sphere_cloud(n: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """(n, 3) points on a sphere of radius 0.5 and their outward normals."""
    rng = np.random.default_rng(seed)
    x = rng.normal(size=(n, 3))
    nrm = x / np.linalg.norm(x, axis=1, keepdims=True)
    return (0.5 * nrm).astype(np.float32), nrm.astype(np.float32)


def plain_steps(net, points: np.ndarray, normals: np.ndarray, batch: int, steps: int, ftz: bool,
                seed: int = 0) -> float:
    """CPU seconds per step of the plain formulation (see the module docstring)."""
    gen = torch.Generator().manual_seed(seed)
    pts, nrm = torch.as_tensor(points), torch.as_tensor(normals)
    z = (torch.randn(net.latent_size, generator=gen) / net.latent_size).requires_grad_(True)
    opt = torch.optim.Adam([z], lr=0.005)
    for p in net.parameters():
        p.requires_grad_(False)
    torch.set_flush_denormal(ftz)
    try:
        t0 = time.process_time()
        for _ in range(steps):
            idx = torch.randperm(len(pts), generator=gen)[:batch]
            surf = pts[idx].clone().requires_grad_(True)
            eik = eikonal_points(surf.detach()[None], 0.01, 1.8, 0.125, generator=gen)[0].requires_grad_(True)
            f_s = net(z, surf)
            g_s = gradient(f_s, surf)
            f_e = net(z, eik)
            g_e = gradient(f_e, eik)
            loss = (f_s.abs().mean() + (g_s - nrm[idx]).norm(dim=-1).mean()
                    + 0.1 * ((g_e.norm(dim=-1) - 1.0) ** 2).mean() + 0.01 * z.norm())
            opt.zero_grad(set_to_none=True)
            loss.backward()
            opt.step()
        return (time.process_time() - t0) / steps
    finally:
        torch.set_flush_denormal(False)
        for p in net.parameters():
            p.requires_grad_(True)


def ours_steps(model: IGRModel, points: np.ndarray, normals: np.ndarray, batch: int, steps: int,
               precision: str, chains: int) -> float:
    """CPU seconds per step of :func:`actvh.igr.complete` (set-up removed, see the module docstring)."""
    kw = dict(normals_m=normals, points_per_step=batch, precision=precision, chains=chains,
              shape_samples="chains", seed=0)
    t0 = time.process_time()
    complete(model, points, steps=steps, **kw)
    t1 = time.process_time()
    complete(model, points, steps=2 * steps, **kw)
    t2 = time.process_time()
    return ((t2 - t1) - (t1 - t0)) / steps


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--size", choices=sorted(SIZES), default="paper")
    ap.add_argument("--points", type=int, default=1000, help="surface points per step")
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--steps", type=int, default=6, help="steps per timing")
    ap.add_argument("--chains", type=int, default=1)
    args = ap.parse_args(argv)
    torch.set_num_threads(1)
    flags = cpu_flags()
    auto, why = resolve_precision("auto", "cpu", "bench")
    print(f"CPU: torch capability {torch.backends.cpu.get_cpu_capability()}, "
          f"amx_bf16={'amx_bf16' in flags}, avx512_bf16={'avx512_bf16' in flags}; precision auto -> {auto} ({why})")
    size = SIZES[args.size]
    net = build_network(size, seed=0)
    net.eval()
    model = IGRModel(network=net, latents=torch.zeros(1, size["latent_size"]), config={"completion": {}})
    points, normals = sphere_cloud(max(4 * args.points, 4000))
    c = args.chains
    variants = {
        "plain": lambda: c * plain_steps(net, points, normals, args.points, args.steps, ftz=False),
        "plain+ftz": lambda: c * plain_steps(net, points, normals, args.points, args.steps, ftz=True),
        "ours fp32": lambda: ours_steps(model, points, normals, args.points, args.steps, "fp32", c),
        "ours bf16": lambda: ours_steps(model, points, normals, args.points, args.steps, "bf16", c),
    }
    times: dict[str, list[float]] = {k: [] for k in variants}
    for r in range(args.rounds + 1):  # round 0 warms up and is dropped
        for name, fn in variants.items():
            t = fn()
            if r:
                times[name].append(t)
    print(f"network {args.size} ({size}), {args.points} surface + {args.points + round(args.points / 8)} Eikonal "
          f"points per step, {c} chain(s), one thread, {args.rounds} rounds x {args.steps} steps")
    base = float(np.median(times["plain"]))
    print(f"{'variant':<12} {'ms/step (median)':>17} {'min':>7} {'max':>7} {'plain / this':>13}")
    for name, ts in times.items():
        med = float(np.median(ts))
        print(f"{name:<12} {1000 * med:>17.0f} {1000 * min(ts):>7.0f} {1000 * max(ts):>7.0f} {base / med:>12.2f}x")
    ours_auto = "ours bf16" if auto == "bf16" else "ours fp32"
    print(f"ours auto = {ours_auto}: {base / float(np.median(times[ours_auto])):.2f}x faster than plain")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
