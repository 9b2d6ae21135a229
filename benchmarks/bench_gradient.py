"""``igr.completion.gradient``: explicit against autograd on real episode clouds (run by hand).

    python benchmarks/bench_gradient.py --episodes results/episodes/actvh --model results/igr/model.pt \\
        [--runs 003_cracker_box,019_pitcher_base] [--rep 0] [--ks 0,5]

For each run and k, completes the episode's ``cloud_k{k}.ply`` twice from the same seed, with
``gradient: autograd`` and ``gradient: explicit`` (the default config's other completion settings: 3
chains, ``steps`` at k = 0 and ``steps_after_touch`` after), reconstructs the mesh and prints its
Chamfer distance to the episode's true mesh (mm, 30,000 samples) and the completion's CPU seconds
(one thread), then the means, the largest Chamfer difference and the median time ratio. The two
compute the same function with sums in another order (docs/igr.md), so the results should agree
to rounding, and explicit should be faster.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--episodes", default=str(REPO / "results/episodes/actvh"), help="a policy's episode folder")
    ap.add_argument("--model", default=str(REPO / "results/igr/model.pt"))
    ap.add_argument("--config", default=str(REPO / "config/config.yaml"))
    ap.add_argument("--runs", default="003_cracker_box,019_pitcher_base,035_power_drill,053_mini_soccer_ball")
    ap.add_argument("--rep", default="0")
    ap.add_argument("--ks", default="0,5")
    args = ap.parse_args(argv)

    import torch
    import trimesh

    from actvh import episode_files as files
    from actvh import igr, metrics
    from actvh.config_check import load_config
    from actvh.igr.precision import cpu_flags
    from actvh.step import completion_normals
    from actvh.touch_cloud import read_cloud

    torch.set_num_threads(1)
    cfg = load_config(args.config, workflow=False)  # the schema's defaults filled in
    model = igr.load_model(args.model, cfg["igr"])
    comp = igr.completion_config(model)
    flags = sorted(set(cpu_flags()) & {"amx_bf16", "avx512_bf16"})
    print(f"CPU flags: {flags}; one thread; {comp['chains']} chains, {comp['steps']} / "
          f"{comp['steps_after_touch']} steps, precision {comp['precision']}")
    rows = []
    for run in args.runs.split(","):
        ep = Path(args.episodes) / run / args.rep
        info = json.loads((ep / files.EPISODE_JSON).read_text())
        truth = trimesh.load(ep / files.OBJECT_WORLD, force="mesh")
        for k in (int(x) for x in args.ks.split(",")):
            pts, nrm = read_cloud(ep / files.cloud(k))
            nrm_c, w = completion_normals(pts, nrm, np.load(ep / files.touch_mask(k)), comp["touch_normals"])
            row = {"run": run, "k": k}
            for mode in ("autograd", "explicit"):
                t0 = time.process_time()
                steps = int(comp["steps"] if k == 0 else comp["steps_after_touch"])
                c = igr.complete(model, pts, nrm_c, steps=steps, seed=k, normal_weights=w,
                                 view_direction=np.asarray(info["view_direction"]),
                                 camera_position_m=np.asarray(info["camera_position_m"]), gradient=mode)
                row[f"cpu_{mode}"] = time.process_time() - t0
                mesh = igr.reconstruct_mesh(model, c.latent, c.frame)
                row[f"chamfer_{mode}"] = metrics.chamfer_mm(mesh, truth, 30000, 0)
            rows.append(row)
            print(f"{run:28s} k={k}  Chamfer autograd {row['chamfer_autograd']:.2f}  "
                  f"explicit {row['chamfer_explicit']:.2f} mm   CPU {row['cpu_autograd']:.1f} / "
                  f"{row['cpu_explicit']:.1f} s", flush=True)
    ca = np.array([r["chamfer_autograd"] for r in rows])
    ce = np.array([r["chamfer_explicit"] for r in rows])
    ratio = np.median([r["cpu_autograd"] / r["cpu_explicit"] for r in rows])
    print(f"{len(rows)} completions: mean Chamfer autograd {ca.mean():.2f}, explicit {ce.mean():.2f} mm; "
          f"largest |difference| {np.abs(ca - ce).max():.2f} mm; CPU time autograd / explicit, median {ratio:.2f}x")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
