"""The ``actvh`` command (``python -m actvh`` or the ``actvh`` console script).

    actvh next-touch --cloud cloud.ply --camera camera.json --checkpoint model.pt --run my_object \
        --out step0                                                     # the first touch (k = 0)
    actvh next-touch --cloud cloud.ply --camera camera.json --checkpoint model.pt --run my_object \
        --touches touches.csv --state step0/state.npz --out step1       # after the first touch

See :mod:`actvh.episode.next_touch` for the files and docs/robot.md for a worked example.
"""

from __future__ import annotations

import argparse
import sys


def _add_next_touch(sub) -> None:
    p = sub.add_parser(
        "next-touch", help="the next touch from a point cloud and the touches so far (one step of Algorithm 1)",
        description="One step of Act-VH (the simulated episodes' code path): complete the cloud, voxelise the "
                    "shape samples, rank the next touches. Writes next_touch.json, reconstruction.ply, state.npz "
                    "and cloud.ply into --out. Metres in the cloud's world frame, table top at z = 0.")
    p.add_argument("--cloud", required=True, help="camera point cloud, PLY, metres (normals are re-estimated)")
    cam = p.add_mutually_exclusive_group(required=True)
    cam.add_argument("--camera", help="JSON with camera_position_m and optionally view_direction or look_at_m")
    cam.add_argument("--camera-position", nargs=3, type=float, metavar=("X", "Y", "Z"), help="camera position, m")
    look = p.add_mutually_exclusive_group()
    look.add_argument("--view-direction", nargs=3, type=float, metavar=("X", "Y", "Z"),
                      help="camera's viewing direction (default: towards the cloud's centroid)")
    look.add_argument("--look-at", nargs=3, type=float, metavar=("X", "Y", "Z"),
                      help="the point the camera looks at, m")
    p.add_argument("--touches", help="CSV of the touch attempts so far (contact_x_m.., approach_x.., optional k, "
                                     "path_start_x_m.., path_end_x_m..); leave out before the first touch")
    p.add_argument("--checkpoint", required=True, help="IGR checkpoint (model.pt), e.g. models/igr_default/model.pt")
    p.add_argument("--config", help="config YAML, validated against workflow/schemas/config.schema.yaml "
                                    "(default: the schema's defaults)")
    p.add_argument("--policy", default="actvh",
                   help="touch policy: actvh (default), random, gpis, or a module of the config's policy_packages")
    seed = p.add_mutually_exclusive_group(required=True)
    seed.add_argument("--run", help="a name for the object: the seed is episode_seed(episodes.seed, run, rep)")
    seed.add_argument("--seed", type=int, help="the episode seed itself")
    p.add_argument("--rep", type=int, default=0, help="repetition, with --run (default 0)")
    p.add_argument("--state", help="state.npz of the previous call (leave out on the first call: k = 0)")
    p.add_argument("--workspace", nargs=6, type=float, metavar=("XMIN", "YMIN", "ZMIN", "XMAX", "YMAX", "ZMAX"),
                   help="reachable box, m: targets and start poses outside it are skipped (default: all reachable)")
    p.add_argument("--robot", choices=["none", "kinova_gen3"], default="none",
                   help="kinova_gen3: keep only touches the simulator's Kinova Gen3 with its finger (the config's "
                        "sim.robot and sim.table) can plan against the cloud and the reconstruction, as the "
                        "simulated episodes do (default none: every target reachable, or --workspace)")
    p.add_argument("--filter-cloud", action="store_true",
                   help="give the cloud the simulated camera's cloud stage first (the config's sim.cloud: voxel "
                        "downsampling, statistical outlier removal), for a raw camera cloud")
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--threads", type=int, default=1, help="torch threads (default 1)")


def _next_touch(args) -> int:
    import torch  # the command's imports wait until it runs, so --help answers at once

    from actvh.pipeline.config_check import ConfigError
    from actvh.episode.next_touch import InputError, next_touch_from_files
    from actvh.policies import PolicyError

    torch.set_num_threads(max(1, args.threads))
    ws = None if args.workspace is None else (args.workspace[:3], args.workspace[3:])
    try:
        rec = next_touch_from_files(
            args.cloud, args.checkpoint, args.out, config_path=args.config, camera_path=args.camera,
            camera_position_m=args.camera_position, view_direction=args.view_direction, look_at_m=args.look_at,
            touches_path=args.touches, state_path=args.state, policy=args.policy, run=args.run, rep=args.rep,
            seed=args.seed, workspace_m=ws, robot=args.robot, filter_cloud=args.filter_cloud)
    except (InputError, ConfigError, PolicyError, FileNotFoundError) as exc:
        print(f"actvh next-touch: error: {exc}", file=sys.stderr)
        return 2
    t = rec["next_touch"]
    print(f"step k = {rec['k']} ({rec['policy']}, seed {rec['seed']}): {rec['cloud_points']} points "
          f"({rec['camera_points']} camera, {rec['contacts']} contacts, {rec['free_space']['paths']} free paths), "
          f"{rec['seconds']['total']:.1f} s")
    if t is None:
        print(f"no touch proposed: {rec['reason']}")
    else:
        fmt = lambda v: "[" + ", ".join(f"{x:.4f}" for x in v) + "]"  # noqa: E731
        print(f"next touch: target {fmt(t['target_m'])} m, approach {fmt(t['approach'])}, "
              f"start {fmt(t['start_m'])} m, score {t['score']:.3g}; {len(rec['alternatives'])} alternatives")
    print(f"wrote {args.out}/next_touch.json, "
          + (f"{args.out}/reconstruction.ply" if rec["reconstruction"] else "reconstruction.failed.json")
          + f", {args.out}/state.npz, {args.out}/cloud.ply")
    return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="actvh", description="Act-VH: active visuo-haptic shape completion")
    sub = ap.add_subparsers(dest="command", required=True)
    _add_next_touch(sub)
    args = ap.parse_args(argv)
    if args.command == "next-touch":
        return _next_touch(args)
    ap.error(f"unknown command {args.command!r}")
    return 2


if __name__ == "__main__":
    raise SystemExit(main())
