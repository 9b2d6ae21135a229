"""One completion step at the paper's network size: the plain IGR formulation against ours, one run.

    python benchmarks/bench_step.py [--size paper|default] [--points 1000] [--rounds 7] [--steps 6] [--chains 3]
        [--variants "plain,ours fp32 man"]

Both sides optimise one shape latent of a randomly initialised network (geometric init; the speed does
not depend on the weights) on the same synthetic cloud (a sphere of radius 0.5, normalised frame,
``--points`` surface points per step, the Eikonal points of training: every surface point plus
N(0, 0.01^2) noise and 1/8 as many uniform in [-1.8, 1.8]^3), with Adam, on one thread.

* ``reference``: the step as IGR's published code computes it (``code/shapespace/latent_optimizer.py``
  of amosgropp/IGR), written here: separate forward passes for the surface and the Eikonal points;
  each gradient by autograd with ``create_graph`` with respect to the whole network input, the
  latent and the point concatenated, and then cut to the point's three coordinates; the network's
  weights left trainable, as that code leaves them (only the latent is in the optimiser, but every
  backward pass also computes and accumulates the weights' gradients); the latent penalty
  ``mean |z|``; fp32, denormals as the CPU leaves them. The ratios are to this one.
* ``plain``: the same formulation with the weights frozen and the gradients taken with respect to
  the points only (what the reference wastes, removed; everything else the same).
* ``plain+ftz``: ``plain`` with denormals flushed to zero (to show that effect on its own).
* ``ours fp32`` / ``ours bf16``: :func:`actvh.igr.complete` (one forward pass for surface and
  Eikonal points, network weights frozen, denormals flushed around the network's work), with
  ``precision`` forced. ``ours auto`` is what ``igr.completion.precision: auto`` picks here.
  ``... man``: the same with ``gradient: manual`` (:func:`actvh.igr.loss.igr_loss_manual`: the
  latent's share of the first and skip layers once per chain, the gradient by an explicit reverse pass
  instead of ``create_graph``, and then the loss's derivatives with respect to the latent by hand,
  :class:`actvh.igr.tape.GradientTape`, no graph; the ``expl`` variants of earlier records were
  ``gradient: explicit``, retired on 2026-12-24);
  ``... man np`` the same with the hidden layers' products in numpy's BLAS (``igr.blas: numpy``).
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

from actvh.igr import CompletionSettings, Observation, build_network, complete  # noqa: E402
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


def formulation_steps(net, points: np.ndarray, normals: np.ndarray, batch: int, steps: int, *,
                      reference: bool, ftz: bool = False, seed: int = 0) -> float:
    """CPU seconds per step of the ``reference`` formulation (IGR's published code: weights left
    trainable, gradients with respect to the whole input [latent, point], latent penalty ``mean |z|``)
    or the ``plain`` one (weights frozen, gradients with respect to the points, ``|z|``); module
    docstring. ``ftz``: denormals flushed to zero during the steps."""
    gen = torch.Generator().manual_seed(seed)
    pts, nrm = torch.as_tensor(points), torch.as_tensor(normals)
    d = net.latent_size
    z = (torch.randn(d, generator=gen) / d).requires_grad_(True)
    opt = torch.optim.Adam([z], lr=0.005)
    for p in net.parameters():
        p.requires_grad_(reference)
    torch.set_flush_denormal(ftz)

    def sdf_and_gradient(x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        if reference:  # as the reference: differentiate with respect to [latent, point], keep the point's part
            x_in = torch.cat([z.expand(len(x), d), x], dim=1).requires_grad_()
            f = net.forward_input(x_in)
            return f, gradient(f, x_in)[:, -3:]
        x = x.clone().requires_grad_(True)
        f = net(z, x)
        return f, gradient(f, x)

    try:
        t0 = time.process_time()
        for _ in range(steps):
            idx = torch.randperm(len(pts), generator=gen)[:batch]
            surf = pts[idx]
            eik = eikonal_points(surf[None], 0.01, 1.8, 0.125, generator=gen)[0]
            f_s, g_s = sdf_and_gradient(surf)
            _, g_e = sdf_and_gradient(eik)
            penalty = 0.01 * (z.abs().mean() if reference else z.norm())
            loss = (f_s.abs().mean() + penalty + (g_s - nrm[idx]).norm(dim=-1).mean()
                    + 0.1 * ((g_e.norm(dim=-1) - 1.0) ** 2).mean())
            opt.zero_grad()  # the latent's only: with reference, the weights' gradients accumulate, as there
            loss.backward()
            opt.step()
        return (time.process_time() - t0) / steps
    finally:
        torch.set_flush_denormal(False)
        for p in net.parameters():
            p.grad = None
            p.requires_grad_(True)


def ours_steps(model: IGRModel, points: np.ndarray, normals: np.ndarray, batch: int, steps: int,
               precision: str, chains: int, gradient_mode: str = "autograd") -> float:
    """CPU seconds per step of :func:`actvh.igr.complete` (set-up removed, see the module docstring)."""
    settings = CompletionSettings(points_per_step=batch, precision=precision, chains=chains, shape_samples="chains",
                                  gradient=gradient_mode)
    obs = Observation(points, normals)
    t0 = time.process_time()
    complete(model, obs, settings.replace(steps=steps), seed=0)
    t1 = time.process_time()
    complete(model, obs, settings.replace(steps=2 * steps), seed=0)
    t2 = time.process_time()
    return ((t2 - t1) - (t1 - t0)) / steps


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--size", choices=sorted(SIZES), default="paper")
    ap.add_argument("--points", type=int, default=1000, help="surface points per step")
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--steps", type=int, default=6, help="steps per timing")
    ap.add_argument("--chains", type=int, default=1)
    ap.add_argument("--variants", default=None,
                    help="comma-separated variants to time (default all; reference is always timed), e.g. without the "
                         "bf16 ones on a CPU where bf16 is slow")
    args = ap.parse_args(argv)
    torch.set_num_threads(1)
    flags = cpu_flags()
    auto, why = resolve_precision("auto", "cpu", "bench")
    print(f"CPU: torch capability {torch.backends.cpu.get_cpu_capability()}, "
          f"amx_bf16={'amx_bf16' in flags}, avx512_bf16={'avx512_bf16' in flags}; precision auto -> {auto} ({why})")
    size = SIZES[args.size]
    net = build_network(size, seed=0)
    net.eval()
    model = IGRModel(network=net, latents=torch.zeros(1, size["latent_size"]))
    model_np = IGRModel(network=net, latents=model.latents, blas="numpy")
    points, normals = sphere_cloud(max(4 * args.points, 4000))
    c = args.chains
    variants = {
        "reference": lambda: c * formulation_steps(net, points, normals, args.points, args.steps, reference=True),
        "plain": lambda: c * formulation_steps(net, points, normals, args.points, args.steps, reference=False),
        "plain+ftz": lambda: c * formulation_steps(net, points, normals, args.points, args.steps, reference=False,
                                                   ftz=True),
        "ours fp32": lambda: ours_steps(model, points, normals, args.points, args.steps, "fp32", c),
        "ours bf16": lambda: ours_steps(model, points, normals, args.points, args.steps, "bf16", c),
        "ours fp32 man": lambda: ours_steps(model, points, normals, args.points, args.steps, "fp32", c, "manual"),
        "ours fp32 man np": lambda: ours_steps(model_np, points, normals, args.points, args.steps, "fp32", c, "manual"),
        "ours bf16 man": lambda: ours_steps(model, points, normals, args.points, args.steps, "bf16", c, "manual"),
    }
    if args.variants:
        keep = {"reference", *(v.strip() for v in args.variants.split(","))}
        unknown = keep - set(variants)
        if unknown:
            ap.error(f"unknown variants {sorted(unknown)}; choose from {sorted(variants)}")
        variants = {k: v for k, v in variants.items() if k in keep}
    times: dict[str, list[float]] = {k: [] for k in variants}
    for r in range(args.rounds + 1):  # round 0 warms up and is dropped
        for name, fn in variants.items():
            t = fn()
            if r:
                times[name].append(t)
    print(f"network {args.size} ({size}), {args.points} surface + {args.points + round(args.points / 8)} Eikonal "
          f"points per step, {c} chain(s), one thread, {args.rounds} rounds x {args.steps} steps")
    base = float(np.median(times["reference"]))
    print(f"{'variant':<15} {'ms/step (median)':>17} {'min':>7} {'max':>7} {'reference / this':>17}")
    for name, ts in times.items():
        med = float(np.median(ts))
        print(f"{name:<15} {1000 * med:>17.0f} {1000 * min(ts):>7.0f} {1000 * max(ts):>7.0f} {base / med:>16.2f}x")
    ours_auto = "ours bf16" if auto == "bf16" else "ours fp32"
    if ours_auto not in times or "plain" not in times:
        return 0
    auto_s = float(np.median(times[ours_auto]))
    print(f"ours auto = {ours_auto}: {base / auto_s:.2f}x faster than the reference's step, "
          f"{float(np.median(times['plain'])) / auto_s:.2f}x faster than plain")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
