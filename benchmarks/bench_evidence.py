"""Which uncertainty points at the reconstruction's error: the shape samples' variance or the distance to
what was observed?

For each finished episode of a run (``--episodes``, e.g. ``results/episodes/actvh``) and touch count k,
points are sampled on the IGR reconstruction after k touches (``igr_k{k}.ply``) and each gets

- its error: the distance (mm) to the true object (``object_world.ply``, densely sampled);
- the shape samples' occupancy variance of its voxel (``uncertainty_k{k}.npz``; NaN where the episode
  computed none, episodes.uncertainty_policies);
- its distance (mm) to the observed cloud (``cloud_k{k}.ply``: camera points and touch discs), at most
  its height above the table top (z = 0): what ``episodes.actvh.candidates: evidence`` ranks by
  (:func:`actvh.shape.uncertainty.evidence_distance`, which measures it from voxel centres); and without the
  table rule (``corr_cloud_only``).

Per episode it prints the Spearman correlation of the error with each, and the mean error of the 5 %
of the surface each ranks highest, then the means over the episodes. The touch made after step k
(``touches.csv``, first attempt) is scored too: the error of the reconstruction at its target.

    python benchmarks/bench_evidence.py --episodes results/episodes/actvh --k 0
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import pandas as pd

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))


def score_episode(ep: Path, k: int, n_points: int = 4000, top: float = 0.05) -> dict | None:
    """The row of one episode folder, None when it has no reconstruction after ``k`` touches."""
    import trimesh
    from scipy.spatial import cKDTree
    from scipy.stats import spearmanr

    from actvh.data import episode_files as files
    from actvh.shape.touch_cloud import read_cloud

    if not (ep / files.igr_mesh(k)).is_file():
        return None
    recon = trimesh.load(ep / files.igr_mesh(k), force="mesh", process=False)
    truth = trimesh.load(ep / files.OBJECT_WORLD, force="mesh", process=False)
    cloud, _ = read_cloud(ep / files.cloud(k))
    truth_tree = cKDTree(trimesh.sample.sample_surface(truth, 60000, seed=1)[0])
    pts = trimesh.sample.sample_surface(recon, n_points, seed=2)[0]
    error = truth_tree.query(pts)[0] * 1e3
    cloud_only = cKDTree(cloud).query(pts)[0] * 1e3
    evidence = np.minimum(cloud_only, np.maximum(pts[:, 2], 0.0) * 1e3)
    u = np.load(ep / files.uncertainty(k))
    res, bounds = u["variance"].shape[0], float(u["bounds"])
    norm = (pts - u["centre_m"]) * float(u["scale"])
    idx = np.clip(np.floor((norm + bounds) / (2 * bounds / res)).astype(int), 0, res - 1)
    variance = u["variance"][idx[:, 0], idx[:, 1], idx[:, 2]].astype(float)
    has_variance = bool(np.isfinite(variance).all() and variance.std() > 0)

    def top_error(rank):
        return float(error[rank >= np.quantile(rank, 1 - top)].mean())

    row = {"episode": "/".join(ep.parts[-3:]), "k": k, "mean_error_mm": float(error.mean()),
           "corr_evidence": float(spearmanr(error, evidence)[0]),
           "corr_cloud_only": float(spearmanr(error, cloud_only)[0]),
           "corr_variance": float(spearmanr(error, variance)[0]) if has_variance else np.nan,
           "top_evidence_error_mm": top_error(evidence),
           "max_variance_error_mm": float(error[variance >= variance.max() - 1e-9].mean()) if has_variance else np.nan}
    touches = pd.read_csv(ep / files.TOUCHES_CSV)
    first = touches[(touches.k == k) & (touches.attempt == 0)]
    if len(first):
        target = first[["target_x_m", "target_y_m", "target_z_m"]].to_numpy(float)[0]
        row["touch_target_error_mm"] = float(truth_tree.query(target)[0] * 1e3)
    return row


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--episodes", required=True, help="a policy's episode folder: <policy>/<run>/<rep>/ below it")
    ap.add_argument("--k", type=int, default=0)
    ap.add_argument("--markdown", default=None, help="also write the tables here")
    args = ap.parse_args(argv)
    rows = [r for ep in sorted(Path(args.episodes).glob("*/*")) if (r := score_episode(ep, args.k)) is not None]
    if not rows:
        raise SystemExit(f"{args.episodes}: no episode with igr_k{args.k}.ply")
    df = pd.DataFrame(rows)
    text = "\n".join([
        f"{len(df)} episodes of {args.episodes}, reconstruction after k = {args.k} touches, "
        "4000 surface points each; error = distance to the true object (mm)", "",
        df.round(3).to_markdown(index=False), "",
        "Mean over the episodes:", "", df.drop(columns=["episode", "k"]).mean().round(3).to_frame("mean").to_markdown(),
        "", "Median over the episodes:", "",
        df.drop(columns=["episode", "k"]).median().round(3).to_frame("median").to_markdown()])
    print(text)
    if args.markdown:
        Path(args.markdown).write_text(text + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
