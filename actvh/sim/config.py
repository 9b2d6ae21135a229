"""Defaults and checking of the ``sim:`` config block (mirrors workflow/schemas/config.schema.yaml)."""

from __future__ import annotations

import copy

from .collision import DEFAULT_COLLISION

#: Every key of the ``sim:`` block with its default. Lengths in metres, angles in degrees,
#: torques in N m. Documented in docs/simulator.md and the JSON schema.
DEFAULT_SIM_CONFIG: dict = {
    "table": {"centre_xy_m": [0.45, 0.0], "size_xy_m": [1.4, 1.2], "thickness_m": 0.05},
    "robot": {"base_xy_m": [0.0, 0.0], "finger_length_m": 0.18, "finger_radius_m": 0.006},
    "object": {"xy_m": [0.62, 0.0], "yaw_deg": 0.0, "free": False, "density_kg_m3": 500.0, "friction": 0.8,
               "settle_s": 1.0},
    "camera": {
        "position_m": [1.25, 0.0, 0.45],
        "look_at_m": None,
        "width": 640,
        "height": 480,
        "focal_px": None,
        "min_depth_m": 0.2,
        "max_depth_m": 3.0,
        "render": "raycast",
    },
    "noise": {
        "enabled": False,
        "subpixel_px": 0.08,
        "baseline_m": 0.05,
        "depth_unit_m": 0.001,
        "grazing_cos": 0.1,
        "dropout": 0.01,
        "flying_pixels": 0.0,
        "edge_jump_m": 0.02,
    },
    "segmentation": {"leak_px": 0, "leak_probability": 0.5, "thin_px": 0},
    "cloud": {"voxel_m": 0.003, "outlier_neighbours": 20, "outlier_std": 2.0, "table_crop_m": 0.0},
    "touch": {
        "start_offset_m": 0.05,
        "beyond_m": 0.10,
        "speed_m_s": 0.05,
        "return_speed_m_s": 0.10,
        "waypoint_m": 0.005,
        "timestep_s": 0.002,
        "gain_rad_s": 40.0,
        "torque_noise_nm": 0.02,
        "ik_restarts": 4,
        "timeout_s": 10.0,
        "transfer_speed_rad_s": 1.0,
        "finger_margin_m": 0.002,
        "link_clearance_m": 0.005,
    },
    "contact": {"threshold": 1.25, "drift": 0.25, "torque_unit_nm": 1.0, "rate_hz": 100.0},
    "collision": dict(DEFAULT_COLLISION),
}


def resolve_sim_config(sim_config: dict | None) -> dict:
    """Deep-merge ``sim_config`` over :data:`DEFAULT_SIM_CONFIG`; unknown keys are errors."""
    out = copy.deepcopy(DEFAULT_SIM_CONFIG)

    def merge(dst: dict, src: dict, path: str) -> None:
        for key, value in src.items():
            if key not in dst:
                raise ValueError(f"unknown config key {path}.{key}; known: {sorted(dst)}")
            if isinstance(dst[key], dict):
                if not isinstance(value, dict):
                    raise ValueError(f"config key {path}.{key} must be a mapping, got {value!r}")
                merge(dst[key], value, f"{path}.{key}")
            else:
                dst[key] = copy.deepcopy(value)

    merge(out, sim_config or {}, "sim")
    if out["camera"]["render"] not in ("raycast", "egl"):
        raise ValueError(f"sim.camera.render must be 'raycast' or 'egl', got {out['camera']['render']!r}")
    for key in ("speed_m_s", "return_speed_m_s", "waypoint_m", "timestep_s", "gain_rad_s", "transfer_speed_rad_s"):
        if not out["touch"][key] > 0:
            raise ValueError(f"sim.touch.{key} must be positive, got {out['touch'][key]}")
    for key in ("start_offset_m", "beyond_m", "finger_margin_m", "link_clearance_m"):
        if not out["touch"][key] >= 0:
            raise ValueError(f"sim.touch.{key} must be >= 0, got {out['touch'][key]}")
    if not (out["contact"]["threshold"] > 0 and out["contact"]["drift"] >= 0 and out["contact"]["torque_unit_nm"] > 0):
        raise ValueError(f"sim.contact: threshold and torque_unit_nm must be > 0, drift >= 0; got {out['contact']}")
    return out
