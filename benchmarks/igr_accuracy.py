"""IGR's completion accuracy on whole objects, without episodes (run by hand).

    python benchmarks/igr_accuracy.py --model results/igr/model.pt [--configfile config/config.yaml]
        [--objects 003_cracker_box 004_sugar_box ...] [--points 3000] [--out table.csv]

On test objects (results/dataset/<object>/mesh.ply, never trained on): Chamfer (mm) and Jaccard of the IGR
reconstruction from the complete cloud and from a one-view partial cloud (the half of the points farther
from a camera on the -x side removed), and of the convex hull of the same clouds; completion seconds.

Chamfer: the evaluation's (actvh.core.metrics.chamfer_mm) with 30,000 surface samples per mesh,
mean(d rec->gt) + mean(d gt->rec), not squared, millimetres. Jaccard: not the evaluation's voxel carving but
both meshes' occupancy by Open3D ray casting at the centres of a 40^3 world-aligned grid (the cube around the
union of their bounding boxes). The training and completion speeds this script once printed too are
``python benchmarks/speed.py sizes``.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import torch

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from actvh.core.metrics import chamfer_mm as evaluation_chamfer_mm  # noqa: E402
from actvh.core.sample import sample_surface  # noqa: E402
from actvh.pipeline.config_check import load_config  # noqa: E402
from actvh.igr import (CompletionSettings, NoSurfaceError, Observation, complete, load_model,  # noqa: E402
                       reconstruct_mesh)


def chamfer_mm(rec, gt) -> float:
    """Chamfer distance (mm) of two meshes in metres, 30,000 samples each (the evaluation's with fewer samples)."""
    return evaluation_chamfer_mm(rec, gt, n_samples=30000, seed=0)


def occupancy(mesh, points: np.ndarray) -> np.ndarray:
    import open3d as o3d

    scene = o3d.t.geometry.RaycastingScene()
    scene.add_triangles(o3d.core.Tensor(np.asarray(mesh.vertices, dtype=np.float32)),
                        o3d.core.Tensor(np.asarray(mesh.faces, dtype=np.uint32)))
    occ = scene.compute_occupancy(o3d.core.Tensor(points.astype(np.float32)), nsamples=3)
    return occ.numpy().astype(bool)


def jaccard(a, b, resolution: int = 40) -> float:
    """IoU of two meshes voxelised at resolution^3 on a common world-aligned cube around both."""
    lo = np.minimum(a.bounds[0], b.bounds[0])
    hi = np.maximum(a.bounds[1], b.bounds[1])
    side = float((hi - lo).max())
    centre = (lo + hi) / 2
    c = (np.arange(resolution) + 0.5) / resolution * side - side / 2
    g = np.stack(np.meshgrid(c, c, c, indexing="ij"), -1).reshape(-1, 3) + centre
    oa, ob = occupancy(a, g), occupancy(b, g)
    union = np.logical_or(oa, ob).sum()
    return float(np.logical_and(oa, ob).sum() / union) if union else 0.0


def accuracy(args) -> None:
    import trimesh

    torch.set_num_threads(args.threads)
    config = load_config(args.configfile)  # merged in order, the schema's defaults filled in
    cfg = config["igr"]
    model, settings = load_model(args.model, cfg), CompletionSettings.from_config(cfg)
    objects = args.objects or sorted({o.split("@")[0] for o in config["test_objects"]})
    view = np.array([1.0, 0.0, 0.0])  # camera on the -x side looking along +x
    rows = []
    for obj in objects:
        gt = trimesh.load(ROOT / "results/dataset" / obj / "mesh.ply", process=False)
        pts, nrm = sample_surface(gt, args.points, seed=0)  # points and their faces' normals
        centre = (gt.bounds[0] + gt.bounds[1]) / 2
        front = (pts - centre) @ view <= 0
        for kind, p, n, v in [("complete", pts, nrm, None), ("partial", pts[front], nrm[front], view)]:
            t = time.perf_counter()
            c = complete(model, Observation(p, n, view_direction=v), settings, seed=0)
            secs = time.perf_counter() - t
            try:
                rec = reconstruct_mesh(model, c.latent, c.frame)
                cd, jac, status = chamfer_mm(rec, gt), jaccard(rec, gt), "ok"
            except NoSurfaceError as exc:
                cd, jac, status = float("nan"), 0.0, f"no surface: {exc}"
            hull = trimesh.convex.convex_hull(p)
            rows.append({"object": obj, "cloud": kind, "points": len(p), "igr_chamfer_mm": cd, "igr_jaccard": jac,
                         "hull_chamfer_mm": chamfer_mm(hull, gt), "hull_jaccard": jaccard(hull, gt),
                         "completion_s": secs, "offset_mm": 1000 * c.offset_norm / c.frame.scale, "status": status})
            r = rows[-1]
            print(f"{obj:24s} {kind:8s} n={len(p):5d} IGR CD {cd:7.2f} mm J {jac:.3f} | hull CD "
                  f"{r['hull_chamfer_mm']:7.2f} J {r['hull_jaccard']:.3f} | {secs:5.1f} s offset "
                  f"{r['offset_mm']:5.1f} mm", flush=True)
    import pandas as pd

    df = pd.DataFrame(rows)
    print(df.groupby("cloud")[["igr_chamfer_mm", "igr_jaccard", "hull_chamfer_mm", "hull_jaccard",
                               "completion_s"]].mean().round(3).to_string())
    if args.out:
        df.to_csv(args.out, index=False)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--model", required=True)
    ap.add_argument("--configfile", nargs="+", default=[str(ROOT / "config/config.yaml")])
    ap.add_argument("--objects", nargs="*")
    ap.add_argument("--points", type=int, default=3000)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--out")
    accuracy(ap.parse_args())


if __name__ == "__main__":
    main()
