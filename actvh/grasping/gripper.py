"""The Robotiq 2F-85 of the robosuite wheel's assets: its MjSpec and its geometry for planning.

The model is ``models/assets/grippers/robotiq_gripper_85.xml`` of robosuite's asset files,
extracted by :mod:`actvh.data.assets` (robosuite is neither installed nor imported). Frames: the gripper's adapter frame
has +z out of the wrist and closes along y. The *grasp frame* of :mod:`actvh.grasping.planner`
is the adapter frame shifted :data:`PAD_CENTRE_DEPTH_M` along z (the pad centres when open).

:func:`finger_geometry` measures, on the MuJoCo model with the linkage made rigid, for knuckle
angles 0..0.8 rad: the gap between the pads (m), how far forward the pads have moved (m), and
an axis-aligned box (grasp frame) around every collision geom of the hand.
"""

from __future__ import annotations

import functools
from pathlib import Path

import mujoco
import numpy as np

from actvh.data.assets import robosuite_root

__all__ = ["robotiq85_xml", "gripper_spec", "finger_geometry", "PAD_CENTRE_DEPTH_M", "CLOSED_CTRL"]

#: distance (m) from the adapter (wrist flange) to the pad centres of the open gripper, along z
PAD_CENTRE_DEPTH_M = 0.1315
#: robosuite's closed knuckle command (rad)
CLOSED_CTRL = 0.8


def robotiq85_xml() -> Path:
    """Path of robosuite's Robotiq 2F-85 model (its asset files, :func:`actvh.data.assets.robosuite_root`)."""
    return robosuite_root() / "models" / "assets" / "grippers" / "robotiq_gripper_85.xml"


def gripper_spec(rigid_linkage: bool = True) -> mujoco.MjSpec:
    """The 2F-85 as an MjSpec.

    Fixes of robosuite's file, which is written to be merged into a robot model: one mesh name is
    defined twice, mesh paths are relative, and there is no ``<compiler angle="radian"/>`` (read
    alone, the joint ranges would be taken as degrees).

    robosuite couples the passive finger joints with soft tendons, which lets the pads tilt
    under load. With ``rigid_linkage`` the tendons are replaced by stiff joint equalities that
    make the linkage the parallel four-bar of the real gripper: the inner knuckle follows the
    driven knuckle and the inner finger turns back by the same angle, so the pads stay parallel.
    """
    path = robotiq85_xml()
    text = path.read_text()
    text = text.replace('<mesh name="robotiq_arg2f_base_link" '
                        'file="meshes/robotiq_85_gripper/robotiq_arg2f_base_link_vis.stl" />', "")
    text = text.replace('file="meshes/', f'file="{path.parent / "meshes"}/')
    text = text.replace('<mujoco model="robotiq_gripper_85_model">',
                        '<mujoco model="robotiq_gripper_85_model">\n    <compiler angle="radian"/>')
    spec = mujoco.MjSpec.from_string(text)
    if rigid_linkage:
        for tendon in list(spec.tendons):
            spec.delete(tendon)
        for driven, side in (("finger_joint", "left"), ("right_outer_knuckle_joint", "right")):
            for passive, coef in ((f"{side}_inner_knuckle_joint", 1.0), (f"{side}_inner_finger_joint", -1.0)):
                eq = spec.add_equality(name=f"{passive}_eq", type=mujoco.mjtEq.mjEQ_JOINT,
                                       objtype=mujoco.mjtObj.mjOBJ_JOINT, name1=passive, name2=driven)
                eq.data[:5] = [0.0, coef, 0.0, 0.0, 0.0]
                eq.solref = [0.004, 1.0]  # stiff: the default lets the pads tilt under the grip force
                eq.solimp = [0.99, 0.999, 0.001, 0.5, 2.0]
    return spec


@functools.lru_cache(maxsize=1)
def finger_geometry(steps: int = 17) -> dict:
    """The hand's geometry against the knuckle angle, measured on the MuJoCo model.

    Returns
    -------
    dict with
        ``angle`` (s,) rad, 0 (open) .. :data:`CLOSED_CTRL`;
        ``gap_m`` (s,) distance between the inner pad faces, decreasing;
        ``forward_m`` (s,) forward shift of the pad centres from the open pose (along +z);
        ``boxes`` (s, g, 2, 3) lower/upper corners of each collision geom's box, grasp frame, m;
        ``names`` (g,) the geom names.
    """
    spec = gripper_spec(True)
    model = spec.compile()
    data = mujoco.MjData(model)
    geoms = [g for g in range(model.ngeom) if model.geom_contype[g] or model.geom_conaffinity[g]]
    jn = {model.joint(j).name: model.jnt_qposadr[j] for j in range(model.njnt)}
    pad_l, pad_r = model.geom("left_fingerpad_collision").id, model.geom("right_fingerpad_collision").id
    angles = np.linspace(0.0, CLOSED_CTRL, steps)
    gaps, forward, boxes = [], [], []
    base_z = None
    for th in angles:
        data.qpos[:] = 0
        for side, driven in (("left", "finger_joint"), ("right", "right_outer_knuckle_joint")):
            data.qpos[jn[driven]] = th
            data.qpos[jn[f"{side}_inner_knuckle_joint"]] = th
            data.qpos[jn[f"{side}_inner_finger_joint"]] = -th
        mujoco.mj_kinematics(model, data)
        mujoco.mj_forward(model, data)
        half_thick = model.geom_size[pad_l][1]
        gaps.append(data.geom_xpos[pad_r][1] - data.geom_xpos[pad_l][1] - 2 * half_thick)
        z = data.geom_xpos[pad_l][2] - PAD_CENTRE_DEPTH_M
        base_z = z if base_z is None else base_z
        forward.append(z - base_z)
        rows = []
        for g in geoms:
            R = data.geom_xmat[g].reshape(3, 3)
            if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH:
                mid = model.geom_dataid[g]
                a, n = model.mesh_vertadr[mid], model.mesh_vertnum[mid]
                local = model.mesh_vert[a:a + n]
            else:
                local = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1)
                                  for sz in (-1, 1)]) * model.geom_size[g]
            world = local @ R.T + data.geom_xpos[g]
            world[:, 2] -= PAD_CENTRE_DEPTH_M
            rows.append([world.min(axis=0), world.max(axis=0)])
        boxes.append(rows)
    return {"angle": angles, "gap_m": np.asarray(gaps), "forward_m": np.asarray(forward),
            "boxes": np.asarray(boxes), "names": [model.geom(g).name for g in geoms]}


def angle_for_gap(gap_m: float) -> float:
    """Knuckle angle (rad) that opens the pads ``gap_m`` apart (clipped to the stroke)."""
    geo = finger_geometry()
    return float(np.interp(gap_m, geo["gap_m"][::-1], geo["angle"][::-1]))
