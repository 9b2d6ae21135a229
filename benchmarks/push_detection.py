"""Can the robot tell from its own joint torques that a touch pushed the object?

    python benchmarks/push_detection.py RUN/results --config config/config.yaml config/validation.yaml \
        config/studies/free_objects_validation.yaml [--policies actvh,random_free] [--runs R1,R2] [--jobs 2] \
        [--csv touches.csv]
    python benchmarks/push_detection.py --table touches.csv    # the report of a table written before

Replays the attempts recorded in a run's ``touches.csv`` files (the policies' own targets and approaches,
in the frame of the first look) on the same objects, each from the pose where the object first came to
rest (``Scene.reset_object``), twice: free (``sim.object.free``, as the config says) and welded (the
same scene with ``sim.object.free: false``). For every touch that raised the torque alarm it records the
robot's own force-profile reading, ``alarm_rise_s`` (how long the alarmed joint's CUSUM sum had been
rising: :meth:`actvh.sim.touch.Cusum.rise_samples`) and ``max_deviation_nm``, beside the simulator's truth
(``object_shift_mm``, ``detection_delay_s``), which is for scoring only. Printed: the reading's
quantiles for pushed (more than ``--moved-mm``), unmoved free and welded touches, and for thresholds
on it the share of pushes it catches and of unmoved touches it flags. The replay plans each touch
against the table and the arm alone (no picture of the object), so its paths can differ from the run's.
"""

from __future__ import annotations

import argparse
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import pandas as pd

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from actvh.pipeline.config_check import load_config  # noqa: E402


def attempts(results: Path, policies: list[str]) -> pd.DataFrame:
    """Every attempt of the run's episodes with a target (policy, run, rep, k, attempt, target, approach)."""
    rows = []
    for path in sorted((results / "episodes").glob("*/*/*/touches.csv")):
        policy, run, rep = path.parts[-4], path.parts[-3], path.parts[-2]
        if policies and policy not in policies:
            continue
        t = pd.read_csv(path)
        t = t[t["attempt"] >= 0].dropna(subset=["target_x_m"])
        for r in t.itertuples():
            rows.append({"policy": policy, "run": run, "rep": int(rep), "k": int(r.k), "attempt": int(r.attempt),
                         "target": (r.target_x_m, r.target_y_m, r.target_z_m),
                         "approach": (r.approach_x, r.approach_y, r.approach_z)})
    return pd.DataFrame(rows)


def replay_run(args) -> list[dict]:
    """The attempts of one run replayed on its free and its welded scene."""
    from actvh import sim
    from actvh.core.files import read_mesh

    run, rows, sim_config, results, icp = args
    obj = run.split("@")[0]
    mesh = read_mesh(results / "dataset" / obj / "mesh.ply")  # a missing or damaged mesh is named
    out = []
    for free in (True, False):
        cfg = {**sim_config, "object": {**sim_config.get("object", {}), "free": free}}
        scene = sim.build_scene(mesh, run, cfg, cache_dir=results / "sim" / obj)
        reference = scene.capture(seed=0).points_m if free and icp else None
        for i, r in enumerate(rows):
            scene.reset_object()
            res = scene.touch(np.array(r["target"]), np.array(r["approach"]), seed=i)
            row = {**{k: v for k, v in r.items() if k not in ("target", "approach")}, "free": free,
                   "outcome": res.outcome, "touched": res.touched or "",
                   "alarm_rise_s": res.extras.get("alarm_rise_s", np.nan),
                   "max_deviation_nm": res.extras.get("max_deviation_nm", np.nan),
                   "detection_delay_s": res.detection_delay_s,
                   "object_shift_mm": res.extras.get("object_shift_mm", 0.0)}
            if reference is not None:
                row.update(look_errors(reference, scene.capture(seed=1 + i).points_m, scene.object_pose(), icp))
            out.append(row)
    print(f"# {run}: {len(rows)} attempts replayed free and welded", flush=True)
    return out


def look_errors(reference_m: np.ndarray, look_m: np.ndarray, truth: np.ndarray, icp: dict) -> dict:
    """The second look registered from the identity by each ICP method (``episodes.object_motion``'s
    distance and iterations): per method the estimate's error against the simulator's pose (the mean
    displacement of the first look's points, mm; for scoring), its ``rmse_mm``, ``fitness`` and
    iterations; and ``true_offset_mm``, the error of not registering at all."""
    from actvh.episode.object_motion import ICP_METHODS, displacement_mm, register

    out = {"true_offset_mm": displacement_mm(np.eye(4), truth, reference_m), "look_points": len(look_m)}
    for method in ICP_METHODS:
        if len(look_m) < 3:
            out.update({f"{method}_error_mm": np.nan, f"{method}_rmse_mm": np.nan, f"{method}_fitness": 0.0})
            continue
        reg = register(reference_m, look_m, None, max_distance_m=float(icp["icp_max_distance_m"]),
                       iterations=int(icp["icp_iterations"]), method=method)
        out.update({f"{method}_error_mm": displacement_mm(reg.transform, truth, reference_m),
                    f"{method}_rmse_mm": reg.rmse_m * 1000.0, f"{method}_fitness": reg.fitness,
                    f"{method}_iterations": reg.iterations})
    return out


def groups(t: pd.DataFrame, moved_mm: float) -> dict[str, pd.DataFrame]:
    """The touches whose alarm came from the object: free and pushed (more than ``moved_mm``), free and not
    pushed, welded."""
    obj = t[(t.outcome == "contact") & (t.touched == "object")]
    return {"free, pushed": obj[obj.free & (obj.object_shift_mm > moved_mm)],
            "free, not pushed": obj[obj.free & (obj.object_shift_mm <= moved_mm)],
            "welded": obj[~obj.free]}


def flag_rates(t: pd.DataFrame, moved_mm: float, thresholds) -> pd.DataFrame:
    """Per threshold on ``alarm_rise_s``: the share of each group (:func:`groups`) it flags as pushed."""
    g = groups(t, moved_mm)
    return pd.DataFrame([{"rise_s": thr, **{name: float((part.alarm_rise_s >= thr).mean()) if len(part) else np.nan
                                           for name, part in g.items()}} for thr in thresholds])


def report_looks(t: pd.DataFrame, moved_mm: float) -> None:
    """Per ICP method: the estimate's error after the touches that pushed the object and after the others."""
    from actvh.episode.object_motion import ICP_METHODS, PLANE_RMSE_FACTOR

    free = t[t.free & t.outcome.isin(["contact", "no_contact"])].copy()
    pushed = free.object_shift_mm > moved_mm
    # icp: point_to_plane keeps the plane result only where it fits as well (register_checked's rule)
    keep = (free.point_to_plane_fitness >= free.point_to_point_fitness) & \
        (free.point_to_plane_rmse_mm <= PLANE_RMSE_FACTOR * free.point_to_point_rmse_mm)
    free["checked_error_mm"] = free.point_to_plane_error_mm.where(keep, free.point_to_point_error_mm)
    free["checked_rmse_mm"] = free.point_to_plane_rmse_mm.where(keep, free.point_to_point_rmse_mm)
    print("\n| second look, registered by | pushed: error p50 / p90 / max (mm) | not pushed: error p50 / p90 | "
          "pushed: within 2 mm | rmse p50 (mm) |")
    print("|---|---|---|---|---|")
    for name, col in [("nothing (the error of not registering)", "true_offset_mm")] + \
            [(m, f"{m}_error_mm") for m in ICP_METHODS] + \
            [(f"point_to_plane, checked (icp: point_to_plane; {keep.mean():.0%} kept)", "checked_error_mm")]:
        p, q = free[pushed][col], free[~pushed][col]
        rm = free[col.replace("_error_mm", "_rmse_mm")].median() if col != "true_offset_mm" else np.nan
        print(f"| {name} | {p.median():.2f} / {p.quantile(0.9):.2f} / {p.max():.1f} | {q.median():.2f} / "
              f"{q.quantile(0.9):.2f} | {(p <= 2.0).mean():.0%} | {rm:.2f} |")


def report(t: pd.DataFrame, moved_mm: float) -> None:
    g = groups(t, moved_mm)
    alarms = int((t.outcome == "contact").sum())
    print(f"# {len(t)} touches replayed; {alarms} with a contact alarm, {sum(map(len, g.values()))} on the object; "
          f"pushed: object_shift_mm > {moved_mm}")
    print("| touches on the object | n | alarm_rise_s p10 / p50 / p90 | max_deviation_nm p10 / p50 / p90 | "
          "detection_delay_s p50 (truth) |")
    print("|---|---|---|---|---|")
    for name, part in g.items():
        q = part.alarm_rise_s.quantile([0.1, 0.5, 0.9]).round(3).tolist() if len(part) else []
        d = part.max_deviation_nm.quantile([0.1, 0.5, 0.9]).round(2).tolist() if len(part) else []
        print(f"| {name} | {len(part)} | {' / '.join(map(str, q))} | {' / '.join(map(str, d))} | "
              f"{part.detection_delay_s.median():.3f} |")
    obj = pd.concat(list(g.values()))
    thresholds = sorted(set(np.round(obj.alarm_rise_s.quantile(np.linspace(0.1, 0.9, 9)), 3)))
    print("\n| flag a push when alarm_rise_s >= | pushes caught | free, not pushed, flagged | welded flagged |")
    print("|---|---|---|---|")
    for r in flag_rates(t, moved_mm, thresholds).itertuples(index=False):
        print(f"| {r[0]} | {r[1]:.0%} | {r[2]:.0%} | {r[3]:.0%} |")
    if "true_offset_mm" in t:
        report_looks(t, moved_mm)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("results", type=Path, nargs="?", help="a run's results/ (episodes, dataset, sim)")
    ap.add_argument("--config", nargs="+", help="the run's config files, merged in order")
    ap.add_argument("--table", type=Path, help="report a table written by --csv instead of replaying")
    ap.add_argument("--policies", default="actvh,random_free")
    ap.add_argument("--runs", default="", help="only these runs (comma-separated; default all)")
    ap.add_argument("--moved-mm", type=float, default=2.0)
    ap.add_argument("--looks", action="store_true",
                    help="also look again after each free touch and register the first look to it by each ICP method")
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--csv", type=Path)
    args = ap.parse_args(argv)
    if args.table:
        report(pd.read_csv(args.table), args.moved_mm)
        return 0
    if args.results is None or not args.config:
        ap.error("give a run's results/ and its --config (or --table)")
    cfg = load_config(args.config)
    todo = attempts(args.results, [p for p in args.policies.split(",") if p])
    if args.runs:
        todo = todo[todo.run.isin(args.runs.split(","))]
    if todo.empty:
        raise SystemExit(f"no attempts with a target under {args.results / 'episodes'}")
    icp = cfg["episodes"]["object_motion"] if args.looks else None
    work = [(run, g.to_dict("records"), cfg["sim"], args.results, icp) for run, g in todo.groupby("run")]
    with ProcessPoolExecutor(args.jobs) as pool:
        rows = [r for part in pool.map(replay_run, work) for r in part]
    table = pd.DataFrame(rows)
    if args.csv:
        table.to_csv(args.csv, index=False)
    report(table, args.moved_mm)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
