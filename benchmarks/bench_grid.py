"""The reconstruction's SDF grid, dense against banded (``igr.grid``), and the products' library (``igr.blas``).

    python benchmarks/bench_grid.py [--model results/igr/model.pt] [--every 7] [--resolution 40]

For every ``every``-th training latent of the checkpoint: the wall time of the 40^3 grid of
:func:`actvh.igr.sdf_grid` with ``igr.grid: dense`` (every voxel, torch's forward pass) and with
``band`` (every second voxel, then the cells near the zero level set; :func:`band_sdf_grid`) in
torch's and numpy's BLAS, one thread, the fraction of voxels the band evaluated, whether every sign
(the occupancy) is the dense grid's, and the steepest step of the dense SDF between neighbouring voxels
(the slope the band's bound of :data:`actvh.igr.grid.GRID_LIPSCHITZ` must cover). Medians at the end.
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


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--model", default=str(REPO / "results/igr/model.pt"))
    ap.add_argument("--config", default=str(REPO / "config/config.yaml"))
    ap.add_argument("--every", type=int, default=7, help="every n-th training latent")
    ap.add_argument("--resolution", type=int, default=40)
    ap.add_argument("--bounds", type=float, default=1.2)
    args = ap.parse_args(argv)

    from actvh.pipeline.config_check import load_config
    from actvh.igr.numerics import resolve_blas
    from actvh.igr.grid import GRID_LIPSCHITZ, band_sdf_grid, sdf_grid
    from actvh.igr.network import load_model
    from actvh.igr.precision import bf16_is_fast

    torch.set_num_threads(1)
    igr_cfg = load_config(args.config, workflow=False)["igr"]  # the schema's defaults filled in
    models = {name: load_model(args.model, {**igr_cfg, "grid": grid, "blas": blas})
              for name, grid, blas in (("dense", "dense", "torch"), ("band torch", "band", "torch"),
                                       ("band numpy", "band", "numpy"))}
    print(f"# CPU: {bf16_is_fast('cpu')[1]}; igr.blas auto -> {resolve_blas('auto')[1]}")
    r, b = args.resolution, args.bounds
    h = 2 * b / r
    times: dict[str, list[float]] = {k: [] for k in models}
    fractions, slopes, mismatched = [], [], 0
    counted = []
    band_model = models["band numpy"]
    orig = type(band_model).sdf_split
    print(f"{'latent':>6} " + " ".join(f"{k:>11}" for k in models) + "  evaluated  signs  slope")
    latents = band_model.latents.numpy()[:: args.every]
    for i, z in enumerate(latents):
        grids = {}
        for name, model in models.items():
            t0 = time.perf_counter()
            grids[name] = sdf_grid(model, z, r, b)
            times[name].append(time.perf_counter() - t0)

        def counting(self, latent, pts, chunk=8192):
            counted.append(len(pts))
            return orig(self, latent, pts, chunk)

        counted.clear()
        type(band_model).sdf_split = counting
        try:
            band_sdf_grid(band_model, z, r, b)
        finally:
            type(band_model).sdf_split = orig
        fractions.append(sum(counted) / r ** 3)
        same = all(np.array_equal(grids["dense"] < 0, g < 0) for g in grids.values())
        mismatched += not same
        slope = max(np.abs(np.diff(grids["dense"], axis=a)).max() for a in range(3)) / h
        slopes.append(slope)
        print(f"{i * args.every:>6} " + " ".join(f"{times[k][-1]:>10.3f}s" for k in models)
              + f"  {fractions[-1]:>8.1%}  {'same' if same else 'DIFFER'}  {slope:.2f}")
    med = {k: float(np.median(v)) for k, v in times.items()}
    print(f"# {len(latents)} latents, {r}^3 grid, one thread: medians "
          + ", ".join(f"{k} {v:.3f} s" for k, v in med.items())
          + f"; dense / band numpy {med['dense'] / med['band numpy']:.2f}x; voxels evaluated median "
          f"{np.median(fractions):.1%}; signs differ on {mismatched} latents; steepest slope {max(slopes):.2f} "
          f"(the band's bound {GRID_LIPSCHITZ})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
