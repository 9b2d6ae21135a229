"""Seconds per IGR training step, fp32 and bf16, with denormal floats kept and flushed.

Steps of the configured network (``igr:`` of the config) on one batch of its training settings
(``shapes_per_batch`` x ``points_per_shape``) of real samples (``results/dataset/*/samples.npz``),
starting from a checkpoint's network and latents (a trained state: there Softplus with beta 100
fills activations and gradients with denormals), one torch thread (``torch.set_flush_denormal``
sets the calling thread only). The variants alternate, ``--rounds`` times ``--steps`` steps each;
prints the median per variant and the CPU's bf16 capability.

    python benchmarks/bench_train_step.py --model results/igr/model.pt
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--config", default=str(REPO / "config/config.yaml"))
    ap.add_argument("--model", default=str(REPO / "results/igr/model.pt"), help="the trained state to start from")
    ap.add_argument("--results", default=str(REPO / "results"), help="where results/dataset is")
    ap.add_argument("--shapes", type=int, default=6, help="training objects whose samples are read")
    ap.add_argument("--steps", type=int, default=4)
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args(argv)

    import torch

    from actvh.pipeline.config_check import load_config
    from actvh.igr import build_network, igr_loss, precision
    from actvh.igr.loss import LossWeights, eikonal_points
    from actvh.igr.train import load_training_samples, training_config

    torch.set_num_threads(1)
    igr_cfg = load_config(args.config, workflow=False)["igr"]  # the schema's defaults filled in
    cfg = training_config(igr_cfg)  # the training keys with their defaults, as train() reads them
    b, n = int(cfg["shapes_per_batch"]), int(cfg["points_per_shape"])
    paths = sorted(Path(args.results, "dataset").glob("*/samples.npz"))[: args.shapes]
    if not paths:
        raise SystemExit(f"no samples.npz under {args.results}/dataset (run the dataset stage first)")
    pts, nrm, _ = load_training_samples(paths, 4096, 0, None)
    points, normals = torch.from_numpy(pts), torch.from_numpy(nrm)
    ckpt = torch.load(args.model, map_location="cpu", weights_only=False)
    weights = LossWeights(normal=float(cfg["normal_weight"]), eikonal=float(cfg["eikonal_weight"]),
                          latent=float(cfg["latent_weight"]))
    gen = torch.Generator().manual_seed(0)

    def seconds_per_step(prec: str, flush: bool) -> float:
        net = build_network(igr_cfg, seed=0)
        net.load_state_dict(ckpt["network"])
        lat = ckpt["latents"][:b].clone().requires_grad_(True)
        opt = torch.optim.Adam(list(net.parameters()) + [lat], lr=1e-5)
        torch.set_flush_denormal(flush)
        try:
            t0 = time.perf_counter()
            for _ in range(args.steps):
                idx = torch.randint(len(points), (b,), generator=gen)
                pidx = torch.randint(points.shape[1], (b, n), generator=gen)
                surf, nr = points[idx[:, None], pidx], normals[idx[:, None], pidx]
                eik = eikonal_points(surf, float(cfg["local_sigma"]), float(cfg["global_extent"]),
                                     float(cfg["uniform_fraction"]), generator=gen)
                loss, _ = igr_loss(net, lat, surf, nr, eik, weights, prec)
                opt.zero_grad()
                loss.backward()
                opt.step()
            return (time.perf_counter() - t0) / args.steps
        finally:
            torch.set_flush_denormal(False)

    variants = [("fp32", False), ("fp32", True), ("bf16", False), ("bf16", True)]
    times: dict = {v: [] for v in variants}
    for _ in range(args.rounds):
        for v in variants:
            times[v].append(seconds_per_step(*v))
    print(f"# CPU: {precision.bf16_is_fast('cpu')[1]}; one thread; start: {args.model}")
    for (prec, flush), t in times.items():
        print(f"{prec} denormals {'flushed' if flush else 'kept   '}: median {statistics.median(t) * 1000:7.0f} ms "
              f"per step ({', '.join(f'{x * 1000:.0f}' for x in t)})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
