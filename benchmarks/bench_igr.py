"""IGR benchmarks, run by hand (not a timed test).

    python benchmarks/bench_igr.py speed [--threads 1]
        training steps/s and completion steps/s of the default (config/config.yaml) and the paper's
        (config/paper.yaml) network sizes on this machine, with random weights and synthetic shapes.

    python benchmarks/bench_igr.py accuracy --model results/igr/model.pt [--configfile config/config.yaml]
            [--objects 003_cracker_box 004_sugar_box ...] [--points 3000] [--out table.csv]
        completion accuracy on test objects (results/dataset/<object>/mesh.ply, never trained on):
        Chamfer (mm) and Jaccard of the IGR reconstruction from the complete cloud and from a one-view
        partial cloud (the half of the points farther from a camera on the -x side removed), and of the
        convex hull of the same clouds; completion seconds.

Jaccard: both meshes voxelised at 40^3 on a common world-aligned grid (the cube around the union of
their bounding boxes), occupancy by Open3D ray casting. Chamfer: 30,000 surface samples per mesh,
mean(d rec->gt) + mean(d gt->rec), not squared, millimetres.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import torch
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from actvh.igr import (CompletionSettings, NoSurfaceError, Observation, build_network, complete,  # noqa: E402
                       igr_loss, load_model, reconstruct_mesh)
from actvh.igr.loss import LossWeights, eikonal_points  # noqa: E402
from actvh.igr.network import IGRModel  # noqa: E402
from actvh.igr.synthetic import synthetic_dataset  # noqa: E402
from actvh.igr.train import training_config  # noqa: E402


def load_igr_config(files: list[str]) -> dict:
    """The ``igr:`` block of config files applied in order (nested dicts merged)."""
    out: dict = {}
    for f in files:
        block = (yaml.safe_load(open(f)) or {}).get("igr", {}) or {}
        for k, v in block.items():
            if isinstance(v, dict):
                out[k] = {**out.get(k, {}), **v}
            else:
                out[k] = v
    return out


def training_speed(cfg: dict, steps: int = 5) -> float:
    """Training steps/s of the configured batch (shapes_per_batch x points_per_shape) and precision."""
    tcfg = training_config(cfg)
    net = build_network(cfg)
    b, p = int(tcfg["shapes_per_batch"]), int(tcfg["points_per_shape"])
    z = torch.nn.Embedding(b, net.latent_size, sparse=True)
    opt = torch.optim.Adam(net.parameters(), lr=1e-4)
    opt_z = torch.optim.SparseAdam(z.parameters(), lr=1e-4)
    pts, nrm, _ = synthetic_dataset(p, seed=0)
    surf = torch.as_tensor(np.resize(pts, (b, p, 3)))
    nr = torch.as_tensor(np.resize(nrm, (b, p, 3)))
    times, cpu = [], []
    for i in range(steps + 1):
        t, c = time.perf_counter(), time.process_time()
        eik = eikonal_points(surf, 0.01, 1.8, 0.125)
        loss, _ = igr_loss(net, z(torch.arange(b)), surf, nr, eik, LossWeights(), tcfg["precision"])
        opt.zero_grad()
        opt_z.zero_grad()
        loss.backward()
        opt.step()
        opt_z.step()
        if i:
            times.append(time.perf_counter() - t)
            cpu.append(time.process_time() - c)
    return 1.0 / float(np.median(times)), 1.0 / float(np.median(cpu))


def completion_speed(cfg: dict, steps: int = 40) -> float:
    """Completion steps/s (one cloud of 3000 points, igr.completion settings)."""
    net = build_network(cfg)
    model = IGRModel(network=net, latents=torch.zeros(1, net.latent_size), blas=cfg.get("blas", "auto"))
    settings = CompletionSettings.from_config(cfg)
    pts, nrm, _ = synthetic_dataset(3000, seed=0)
    obs = Observation(pts[2] * 0.05, nrm[2])
    complete(model, obs, settings.replace(steps=5, sample_every=5))  # warm-up
    t, c = time.perf_counter(), time.process_time()
    complete(model, obs, settings.replace(steps=steps, sample_every=10))
    return steps / (time.perf_counter() - t), steps / (time.process_time() - c)


def cmd_speed(args) -> None:
    torch.set_num_threads(args.threads)
    rows = []
    sizes = {"default": [str(ROOT / "config/config.yaml")],
             "paper": [str(ROOT / "config/config.yaml"), str(ROOT / "config/paper.yaml")]}
    for name in args.sizes:
        cfg = load_igr_config(sizes[name])
        cfg["device"] = "cpu"
        tc, cc = training_config(cfg), CompletionSettings.from_config(cfg).record()
        tr = training_speed(cfg, steps=args.train_steps)
        co = completion_speed(cfg, steps=args.completion_steps)
        rows.append((name, f"{cfg['depth']}x{cfg['width']}", cfg["latent_size"],
                     f"{tc['shapes_per_batch']}x{tc['points_per_shape']}", tc["precision"], tr,
                     cc["points_per_step"], cc["precision"], co, int(cc["steps"]) / co[0]))
    print(f"threads {args.threads}, torch {torch.__version__}; wall-clock rates (a shared machine gives less)")
    print("steps/s as wall (per CPU second of this process)")
    print("size     net     latent batch       prec  train_steps/s     compl_pts prec  compl_steps/s   s/300steps")
    for r in rows:
        print(f"{r[0]:8s} {r[1]:7s} {r[2]:6d} {r[3]:11s} {r[4]:5s} {r[5][0]:6.3f} ({r[5][1]:6.3f})  {r[6]:9d} {r[7]:5s}"
              f" {r[8][0]:6.2f} ({r[8][1]:6.2f})  {r[9]:9.1f}")


# ---------------------------------------------------------------- accuracy
def sample_cloud(mesh, n: int, seed: int):
    """(n, 3) points and face normals on a mesh."""
    import trimesh

    pts, face = trimesh.sample.sample_surface(mesh, n, seed=seed)
    return np.asarray(pts), np.asarray(mesh.face_normals[face])


def chamfer_mm(a, b, n: int = 30000, seed: int = 0) -> float:
    """Chamfer distance (mm) between two meshes in metres: mean(d a->b) + mean(d b->a) of surface samples."""
    import trimesh
    from scipy.spatial import cKDTree

    pa, _ = trimesh.sample.sample_surface(a, n, seed=seed)
    pb, _ = trimesh.sample.sample_surface(b, n, seed=seed + 1)
    return 1000.0 * float(cKDTree(pb).query(pa)[0].mean() + cKDTree(pa).query(pb)[0].mean())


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


def cmd_accuracy(args) -> None:
    import trimesh

    torch.set_num_threads(args.threads)
    cfg = load_igr_config(args.configfile)
    model, settings = load_model(args.model, cfg), CompletionSettings.from_config(cfg)
    tests = yaml.safe_load(open(ROOT / "config/config.yaml"))["test_objects"]
    for f in args.configfile:
        tests = (yaml.safe_load(open(f)) or {}).get("test_objects", tests)
    objects = args.objects or sorted({o.split("@")[0] for o in tests})
    view = np.array([1.0, 0.0, 0.0])  # camera on the -x side looking along +x
    rows = []
    for obj in objects:
        gt = trimesh.load(ROOT / "results/dataset" / obj / "mesh.ply", process=False)
        pts, nrm = sample_cloud(gt, args.points, seed=0)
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
    sub = ap.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("speed")
    s.add_argument("--threads", type=int, default=1)
    s.add_argument("--sizes", nargs="+", choices=["default", "paper"], default=["default", "paper"])
    s.add_argument("--train-steps", type=int, default=3)
    s.add_argument("--completion-steps", type=int, default=40)
    a = sub.add_parser("accuracy")
    a.add_argument("--model", required=True)
    a.add_argument("--configfile", nargs="+", default=[str(ROOT / "config/config.yaml")])
    a.add_argument("--objects", nargs="*")
    a.add_argument("--points", type=int, default=3000)
    a.add_argument("--threads", type=int, default=1)
    a.add_argument("--out")
    args = ap.parse_args()
    cmd_speed(args) if args.cmd == "speed" else cmd_accuracy(args)


if __name__ == "__main__":
    main()
