"""The first completion (k = 0) at other step counts and learning rates, on finished episodes' camera clouds.

    python benchmarks/bench_first_lr.py [--episodes results/episodes/random] [--rep 0]
        [--variants 300@0.005,200@0.0075,150@0.005,150@0.01]

For each run's camera cloud (``cloud_k0.ply`` of repetition ``rep``) one completion per variant
(``steps@lr``; the frame shift's learning rate set to the same value, the default config's other
``igr.completion`` settings, one chain, the same seed), its mesh against the true object
(``object_world.ply``): Chamfer (mm, 30,000 samples), volume (cm^3), frame shift (normalised) and
the latent's norm; at the end each variant paired against the first (mean difference, t-test p,
median volume ratio). Run by hand; docs/igr.md, "Fewer first steps with a larger learning rate".
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--episodes", default=str(REPO / "results/episodes/random"))
    ap.add_argument("--rep", default="0")
    ap.add_argument("--model", default=str(REPO / "results/igr/model.pt"))
    ap.add_argument("--config", default=str(REPO / "config/config.yaml"))
    ap.add_argument("--variants", default="300@0.005,200@0.0075,150@0.005,150@0.01")
    args = ap.parse_args(argv)
    import torch
    import trimesh
    from scipy import stats

    from actvh.config_check import load_config
    from actvh.igr import complete, estimate_normals, reconstruct_mesh
    from actvh.igr.network import load_model
    from actvh.metrics import chamfer_mm

    torch.set_num_threads(1)
    igr_cfg = load_config(args.config, workflow=False)["igr"]  # the schema's defaults filled in
    model = load_model(args.model, igr_cfg)
    over = {k: v for k, v in igr_cfg["completion"].items() if k not in ("steps", "lr", "offset_lr")}
    over["chains"] = 1
    variants = [(int(s), float(lr)) for s, lr in (v.split("@") for v in args.variants.split(","))]
    cd, vol = [], []
    for ep in sorted(Path(args.episodes).glob(f"*/{args.rep}/")):
        pts = np.asarray(trimesh.load(ep / "cloud_k0.ply").vertices)
        gt = trimesh.load(ep / "object_world.ply")
        e = json.loads((ep / "episode.json").read_text())
        nrm = estimate_normals(pts, np.array(e["camera_position_m"]))
        kw = dict(view_direction=np.array(e["view_direction"]), camera_position_m=np.array(e["camera_position_m"]))
        row_cd, row_vol, cells = [], [], []
        for steps, lr in variants:
            c = complete(model, pts, nrm, steps=steps, seed=int(e["seed"]) % 100000, lr=lr, offset_lr=lr, **kw, **over)
            mesh = reconstruct_mesh(model, c.latent, c.frame)
            row_cd.append(chamfer_mm(mesh, gt, 30000))
            row_vol.append(mesh.volume * 1e6)
            cells.append(f"{steps}@{lr:g} cd {row_cd[-1]:.2f} vol {row_vol[-1]:.1f} off {c.offset_norm:.3f} "
                         f"|z| {np.linalg.norm(c.latent):.2f}")
        cd.append(row_cd)
        vol.append(row_vol)
        print(f"{ep.parent.name[:22]:<22} " + " | ".join(cells), flush=True)
    cd, vol = np.array(cd), np.array(vol)
    for i, (steps, lr) in enumerate(variants[1:], start=1):
        p = stats.ttest_rel(cd[:, i], cd[:, 0]).pvalue
        print(f"# {steps}@{lr:g} against {variants[0][0]}@{variants[0][1]:g}: Chamfer {cd[:, i].mean():.2f} mm, "
              f"{(cd[:, i] - cd[:, 0]).mean():+.2f} mm (p = {p:.2f}, {len(cd)} clouds), volume ratio median "
              f"{np.median(vol[:, i] / vol[:, 0]):.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
