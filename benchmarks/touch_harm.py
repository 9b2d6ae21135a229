"""Which touches make the IGR reconstruction worse: every touch of some episodes, what the robot knew about it,
and what it did to the Chamfer distance.

    python benchmarks/touch_harm.py /tmp/harm/results --policies actvh,random_free --out /tmp/harm.csv

For each touch with contact (made at step k, in the cloud of step k + 1) it reads the episode's own files and
computes what the robot could know before the next completion:

- ``depth_mm``: the perceived contact's signed distance to the step-k IGR mesh, millimetres (negative: the
  contact lies inside the reconstruction, which was too full there; positive: outside, too thin);
- ``path_inside_mm``: how much of the finger's free path (start pose to contact) ran through the step-k
  reconstruction, millimetres: space the reconstruction filled and the finger found empty;
- ``camera_gap_mm``: the contact's distance to the nearest camera point;
- ``outside_box``: whether the contact lies outside the bounding box of the step-k cloud (the frame grows);
- ``scale_ratio``: the step-(k+1) frame's scale over the step-k one (below 1: the frame grew);

and, for scoring only, ``delta_mm``: IGR Chamfer at k + 1 minus at k (``metrics.csv`` of the reconstruction
folder). It prints, for harmful touches (delta above ``--harm`` mm) against the rest, the median of each
feature, and each feature's Spearman correlation with delta, with the objects each group spans (touches of one
object are not independent). Nothing here feeds back into a decision: it is a diagnosis.

``--keep 1,2,3`` also replays, offline, the rule "when the reconstruction in effect explains every contact
and free path so far within MM (mismatch_m), keep it instead of the new completion" on the recorded
meshes (the same clouds and touches; in closed loop the policy would then choose from the kept mesh): each
episode's IGR Chamfer after its last step and whether it ends worse than at k = 0, against the recording.
"""
import argparse
import sys
from pathlib import Path

import numpy as np
import pandas as pd

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from actvh.data import episode_files as files  # noqa: E402
from actvh.shape.free_space import FreePaths  # noqa: E402
from actvh.methods import load_mesh  # noqa: E402
from actvh.shape.touch_cloud import read_cloud  # noqa: E402

FEATURES = ["depth_mm", "path_inside_mm", "camera_gap_mm", "outside_box", "scale_ratio"]


def touch_rows(ep: Path, metrics: pd.DataFrame) -> list[dict]:
    """One row per touch with contact of the episode folder ``ep`` (see the module docstring)."""
    from scipy.spatial import cKDTree

    touches = pd.read_csv(ep / "touches.csv")
    chamfer = dict(zip(metrics["touches"], metrics["chamfer_mm"]))
    rows = []
    for _, t in touches[touches["added"].astype(str).str.lower() == "true"].iterrows():
        k = int(t["k"])
        if not (ep / files.igr_mesh(k)).is_file() or k + 1 not in chamfer or k not in chamfer:
            continue
        mesh = load_mesh(ep / files.igr_mesh(k))
        contact = np.array([t["perceived_x_m"], t["perceived_y_m"], t["perceived_z_m"]], float)
        start = np.array([t["path_start_x_m"], t["path_start_y_m"], t["path_start_z_m"]], float)
        pts, _ = read_cloud(ep / files.cloud(k))
        camera = pts[~np.load(ep / files.touch_mask(k))]
        depth = -float(mesh.nearest.signed_distance(contact[None])[0])  # trimesh: positive inside
        if np.isfinite(start).all():
            line = start[None] + np.linspace(0.0, 1.0, 200)[:, None] * (contact - start)[None]
            inside = float(mesh.contains(line).mean() * np.linalg.norm(contact - start))
        else:
            inside = float("nan")
        grids = [np.load(ep / files.uncertainty(j)) for j in (k, k + 1)]
        rows.append({"policy": ep.parts[-3], "run": ep.parts[-2], "rep": int(ep.parts[-1]), "k": k,
                     "depth_mm": 1000 * depth, "path_inside_mm": 1000 * inside,
                     "camera_gap_mm": 1000 * float(cKDTree(camera).query(contact)[0]),
                     "outside_box": bool(((contact < pts.min(0)) | (contact > pts.max(0))).any()),
                     "scale_ratio": float(grids[1]["scale"] / grids[0]["scale"]),
                     "delta_mm": float(chamfer[k + 1] - chamfer[k])})
    return rows


def mismatch_m(mesh_m, contacts_m: np.ndarray, segments_m: np.ndarray, samples: int = 50) -> tuple[float, float]:
    """How far a reconstruction (a trimesh, metres) is from explaining the touches: (the largest distance of a
    contact from its surface, the deepest a free path's tip centre runs inside it), metres; 0 where there is
    none. Robot-knowable: the reconstruction, the perceived contacts and the finger's free paths."""
    contacts = np.asarray(contacts_m, dtype=float).reshape(-1, 3)
    seg = np.asarray(segments_m, dtype=float).reshape(-1, 2, 3)
    contact = float(np.abs(mesh_m.nearest.signed_distance(contacts)).max()) if len(contacts) else 0.0
    depth = 0.0
    if len(seg):
        t = np.linspace(0.0, 1.0, samples)[None, :, None]
        line = (seg[:, :1] + t * (seg[:, 1:] - seg[:, :1])).reshape(-1, 3)
        depth = max(0.0, float(mesh_m.nearest.signed_distance(line).max()))  # trimesh: positive inside
    return contact, depth


def keep_rule(ep: Path, metrics: pd.DataFrame, keep_mm: float) -> dict[int, float]:
    """{k: IGR Chamfer mm of the reconstruction in effect at step k} under the keep rule (module docstring):
    step k + 1 keeps the reconstruction in effect when it explains every contact and free path so far within
    ``keep_mm`` (:func:`mismatch_m`), else it is the episode's new completion."""
    touches = pd.read_csv(ep / "touches.csv")
    added = touches[touches["added"].astype(str).str.lower() == "true"]
    free = FreePaths.load(ep / "free_space.npz")
    chamfer = dict(zip(metrics["touches"], metrics["chamfer_mm"]))
    ks = sorted(chamfer)
    effect, out, meshes = ks[0], {ks[0]: chamfer[ks[0]]}, {}
    for k in ks[:-1]:
        keep = False
        if (ep / files.igr_mesh(effect)).is_file():
            if effect not in meshes:
                meshes[effect] = load_mesh(ep / files.igr_mesh(effect))
            so_far = added[added["k"] <= k]
            contacts = so_far[["perceived_x_m", "perceived_y_m", "perceived_z_m"]].to_numpy(float)
            contact, depth = mismatch_m(meshes[effect], contacts, free.before(k + 1).segments_m)
            keep = max(contact, depth) * 1000 <= keep_mm
        effect = effect if keep else k + 1
        out[k + 1] = chamfer[effect]
    return out


def keep_table(results: Path, policies: list[str], rep: int | None, keeps: list[float]) -> pd.DataFrame:
    """Per episode and keep threshold (0: as recorded): IGR Chamfer at k = 0 and at the last step."""
    rows = []
    for policy in policies:
        for ep in sorted((results / "episodes" / policy).glob("*/*")):
            m = results / "reconstructions" / policy / ep.parent.name / ep.name / "igr" / "metrics.csv"
            if (rep is not None and ep.name != str(rep)) or not m.is_file():
                continue
            metrics = pd.read_csv(m)
            for keep in [0.0] + keeps:
                eff = keep_rule(ep, metrics, keep) if keep > 0 else dict(zip(metrics["touches"],
                                                                             metrics["chamfer_mm"]))
                last = max(eff)
                rows.append({"policy": policy, "run": ep.parent.name, "rep": int(ep.name), "keep_mm": keep,
                             "chamfer_k0": eff[0], "chamfer_last": eff[last], "ends_worse": eff[last] > eff[0]})
    return pd.DataFrame(rows)


def keep_summary(table: pd.DataFrame) -> str:
    """Markdown: per policy and threshold, the mean Chamfer at the last step, its paired difference to the
    recording (mean and its range over runs), and the episodes that end worse than at k = 0."""
    lines = ["| policy | keep within (mm) | IGR Chamfer k=0 -> last (mm) | minus recorded (mm) | runs better / "
             "worse | episodes ending worse |", "|---|---|---|---|---|---|"]
    for (policy, keep), part in table.groupby(["policy", "keep_mm"]):
        base = table[(table["policy"] == policy) & (table["keep_mm"] == 0.0)].set_index(["run", "rep"])
        d = part.set_index(["run", "rep"])["chamfer_last"] - base["chamfer_last"]
        lines.append(f"| {policy} | {keep:g} | {part['chamfer_k0'].mean():.2f} -> {part['chamfer_last'].mean():.2f} "
                     f"| {d.mean():+.2f} | {int((d < 0).sum())} / {int((d > 0).sum())} | "
                     f"{int(part['ends_worse'].sum())} of {len(part)} |")
    return "\n".join(lines)


def collect(results: Path, policies: list[str], rep: int | None) -> pd.DataFrame:
    """Every touch row of the episodes under ``results/episodes/<policy>/`` that have IGR metrics."""
    rows = []
    for policy in policies:
        for ep in sorted((results / "episodes" / policy).glob("*/*")):
            if rep is not None and ep.name != str(rep):
                continue
            m = results / "reconstructions" / policy / ep.parent.name / ep.name / "igr" / "metrics.csv"
            if (ep / "episode.json").is_file() and m.is_file():
                rows += touch_rows(ep, pd.read_csv(m))
    return pd.DataFrame(rows)


def summary(table: pd.DataFrame, harm_mm: float) -> str:
    """Markdown: the features' medians for harmful touches and the rest, and their Spearman correlation."""
    harmful = table["delta_mm"] > harm_mm
    lines = [f"{len(table)} touches with contact on {table['run'].nunique()} runs; {int(harmful.sum())} harmful "
             f"(IGR Chamfer up by more than {harm_mm} mm) on {table.loc[harmful, 'run'].nunique()} runs", "",
             "| feature | median, harmful | median, the rest | Spearman with delta |", "|---|---|---|---|"]
    for f in FEATURES:
        x = table[f].astype(float)
        rho = x.rank().corr(table["delta_mm"].rank())
        lines.append(f"| {f} | {x[harmful].median():.2f} | {x[~harmful].median():.2f} | {rho:+.2f} |")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("results", type=Path, help="a run's results/ folder")
    ap.add_argument("--policies", default="actvh")
    ap.add_argument("--rep", type=int, default=None, help="one repetition (default all)")
    ap.add_argument("--harm", type=float, default=0.5, help="a touch is harmful above this many mm")
    ap.add_argument("--out", type=Path, help="write the per-touch table as CSV")
    ap.add_argument("--keep", default="", help="comma-separated thresholds (mm) of the offline keep rule")
    a = ap.parse_args()
    table = collect(a.results, a.policies.split(","), a.rep)
    if table.empty:
        sys.exit(f"{a.results}: no episode with IGR metrics for policies {a.policies}")
    for policy, part in table.groupby("policy"):
        print(f"## {policy}\n\n{summary(part, a.harm)}\n")
    if a.out:
        table.to_csv(a.out, index=False)
    if a.keep:
        keeps = keep_table(a.results, a.policies.split(","), a.rep, [float(x) for x in a.keep.split(",")])
        print(keep_summary(keeps))
        if a.out:
            keeps.to_csv(a.out.with_name(a.out.stem + "_keep.csv"), index=False)


if __name__ == "__main__":
    main()
