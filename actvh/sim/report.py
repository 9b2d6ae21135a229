"""A scene check for one test run: build times, a capture, three probe touches, pictures.

Used by the workflow (rule ``sim_scene``) so that every configured run is shown to build, and
to measure the simulator (docs/simulator.md).
"""

from __future__ import annotations

import json
import logging
import time
from pathlib import Path

import numpy as np
import trimesh

from .scene import build_scene

log = logging.getLogger("actvh.sim")


def probe_touches(scene) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """Three touches: the middle of the side facing the robot (+x), from above onto the top
    centre (-z), and a pass 5 cm beside the object (+x)."""
    lo, hi = scene.object_mesh_world.bounds
    c = (lo + hi) / 2
    return [
        ("robot_side", np.array([lo[0], c[1], c[2]]), np.array([1.0, 0.0, 0.0])),
        ("top", np.array([c[0], c[1], hi[2]]), np.array([0.0, 0.0, -1.0])),
        ("beside", np.array([lo[0], hi[1] + 0.05, c[2]]), np.array([1.0, 0.0, 0.0])),
    ]


def scene_check(mesh_m: trimesh.Trimesh, run: str, sim_config: dict | None, cache_dir, out_json,
                camera_png=None, touch_png=None, seed: int = 0) -> dict:
    """Build the scene of ``run``, capture, touch, and write ``out_json`` (and the pictures when
    paths are given; they need ``MUJOCO_GL=egl``). Returns the JSON content."""
    t0 = time.perf_counter()
    scene = build_scene(mesh_m, run, sim_config, cache_dir=cache_dir)
    build_s = time.perf_counter() - t0
    cloud = scene.capture(seed=seed)
    out = {
        "run": run, "object": scene.name, "rotation": scene.rotation,
        "build_seconds": round(build_s, 3), "collision_cached": bool(scene.collision_info["cached"]),
        "collision_parts": scene.collision_info["parts"],
        "collision_seconds": scene.collision_info["seconds"],
        "capture_seconds": round(cloud.seconds, 3), "cloud_points": int(len(cloud.points_m)),
        "cloud_raw_points": int(cloud.raw_points),
        "extent_m": [round(float(e), 4) for e in scene.object_mesh_world.extents],
        "touches": [],
    }
    shown = None
    for label, target, approach in probe_touches(scene):
        res = scene.touch(target, approach, seed=seed)
        d_true = float("nan")
        if res.true_m is not None:
            d_true = float(trimesh.proximity.closest_point(scene.object_mesh_world, res.true_m[None])[1][0] * 1000)
        out["touches"].append({
            "probe": label, "target_m": target.round(4).tolist(), "approach": approach.tolist(),
            "outcome": res.outcome, "reason": res.reason, "touched": res.touched,
            "error_mm": None if np.isnan(res.error_mm) else round(res.error_mm, 3),
            "true_to_mesh_mm": None if np.isnan(d_true) else round(d_true, 3),
            "seconds": round(res.seconds, 3),
        })
        log.info("%s %s: %s (%s) %.2f s", run, label, res.outcome, res.reason, res.seconds)
        if shown is None and res.outcome == "contact":
            shown = res
    if camera_png is not None and touch_png is not None:
        from .pictures import render_pictures  # the renderer only when pictures are asked for

        render_pictures(scene, camera_png, touch_png, touch_result=shown, seed=seed)
    out["total_seconds"] = round(time.perf_counter() - t0, 3)
    Path(out_json).parent.mkdir(parents=True, exist_ok=True)
    Path(out_json).write_text(json.dumps(out, indent=2) + "\n")
    return out
