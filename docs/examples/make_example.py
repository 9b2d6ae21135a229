"""docs/robot.md's worked example of ``python -m actvh next-touch``, with the simulator standing in for a robot.

    python docs/examples/make_example.py cloud
        renders 003_cracker_box with the simulated depth camera and writes the camera cloud
        docs/examples/cracker_box_cloud.ply (metres, world frame, table top at z = 0) and
        docs/examples/cracker_box_camera.json (camera_position_m, view_direction): what your own
        camera gives (the shipped files were made this way);
    python docs/examples/make_example.py touch --next OUT/next_touch.json --touches TOUCHES.csv
        makes the proposed touch in the simulator (the next one of the ranked alternatives when a touch
        cannot be made or meets nothing, as a robot would) and appends its row to the touches CSV:
        k, attempt, the perceived contact, the approach and the finger tip's free path -- the row your
        robot writes after a touch.

The object mesh comes from the dataset stage (``--mesh``, default ``results/dataset/003_cracker_box/
mesh.ply``: ``snakemake --cores 1 results/dataset/003_cracker_box/mesh.ply`` makes it); the convex
decomposition is cached in ``results/sim/003_cracker_box``.
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent
OBJECT = "003_cracker_box"
COLUMNS = ["k", "attempt", "contact_x_m", "contact_y_m", "contact_z_m", "approach_x", "approach_y", "approach_z",
           "path_start_x_m", "path_start_y_m", "path_start_z_m", "path_end_x_m", "path_end_y_m", "path_end_z_m",
           "outcome"]


def _scene(mesh_path: Path):
    import trimesh

    from actvh import sim

    mesh = trimesh.load(mesh_path, force="mesh", process=False)
    return sim.build_scene(mesh, OBJECT, None, cache_dir=REPO / "results" / "sim" / OBJECT)


def make_cloud(args) -> None:
    import open3d as o3d

    scene = _scene(Path(args.mesh))
    cam = scene.capture(seed=0)
    pts = np.asarray(cam.points_m, dtype=float)
    # points only, float64 (next-touch estimates the normals towards the camera, as the episodes do)
    if not o3d.io.write_point_cloud(str(HERE / "cracker_box_cloud.ply"),
                                    o3d.geometry.PointCloud(o3d.utility.Vector3dVector(pts))):
        raise OSError("could not write the cloud")
    (HERE / "cracker_box_camera.json").write_text(json.dumps(
        {"camera_position_m": np.asarray(cam.camera_position_m).tolist(),
         "view_direction": np.asarray(cam.view_direction).tolist()}, indent=2) + "\n")
    print(f"wrote {HERE / 'cracker_box_cloud.ply'} ({len(pts)} points) and {HERE / 'cracker_box_camera.json'}")


def make_touch(args) -> None:
    scene = _scene(Path(args.mesh))
    rec = json.loads(Path(args.next).read_text())
    ranked = ([rec["next_touch"]] if rec["next_touch"] else []) + rec["alternatives"]
    path = Path(args.touches)
    new = not path.is_file()
    with open(path, "a", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS)
        if new:
            w.writeheader()
        for attempt, t in enumerate(ranked[: args.max_attempts]):
            res = scene.touch(t["target_m"], t["approach"], seed=attempt)
            print(f"attempt {attempt}: {res.outcome} ({res.reason})")
            if res.outcome not in ("contact", "no_contact"):
                continue  # the finger did not move: nothing to write
            row = {"k": rec["k"], "attempt": attempt, "outcome": res.outcome}
            for i, a in enumerate("xyz"):
                row[f"contact_{a}_m"] = "" if res.perceived_m is None else float(res.perceived_m[i])
                row[f"approach_{a}"] = float(t["approach"][i])
                row[f"path_start_{a}_m"] = float(res.start_m[i])
                row[f"path_end_{a}_m"] = float(res.path_end_m[i])
            w.writerow(row)
            if res.outcome == "contact":
                print(f"contact at {np.round(res.perceived_m, 4).tolist()} m (true {np.round(res.true_m, 4).tolist()}, "
                      f"{res.error_mm:.1f} mm off); appended to {path}")
                return
    print(f"no contact in {min(len(ranked), args.max_attempts)} attempts; their free paths are in {path}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="what", required=True)
    for name in ("cloud", "touch"):
        p = sub.add_parser(name)
        p.add_argument("--mesh", default=str(REPO / "results" / "dataset" / OBJECT / "mesh.ply"))
        if name == "touch":
            p.add_argument("--next", required=True, help="next_touch.json of a next-touch call")
            p.add_argument("--touches", required=True, help="the touches CSV to append to")
            p.add_argument("--max-attempts", type=int, default=5)
    args = ap.parse_args(argv)
    (make_cloud if args.what == "cloud" else make_touch)(args)
    return 0


if __name__ == "__main__":
    sys.path.insert(0, str(REPO))
    raise SystemExit(main())
