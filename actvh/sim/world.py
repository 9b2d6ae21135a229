"""The touch robot's world without the object: the MuJoCo spec with its options, light, floor and
table, and the arm with its finger.

The true scene (:func:`actvh.sim.scene.build_scene`, which adds the object and the camera) and the
robot's own planner (:class:`actvh.sim.planning.TouchPlanner`, which never sees the object) both start
here, so they hold the same table and the same arm; the grasping scene builds its table with
:func:`add_table` too.
"""

from __future__ import annotations

import mujoco

from .robot import CONAFFINITY_ENV, ArmInfo, load_arm

TABLE = "table"
#: The table's sliding, torsional and rolling friction: MuJoCo's default geom friction, which the
#: touch scene has always used (implicitly) and the grasping scene wrote out.
TABLE_FRICTION: tuple[float, float, float] = (1.0, 0.005, 0.0001)
#: The table's colour in the touch scene's pictures and camera.
TABLE_RGBA: tuple[float, float, float, float] = (0.72, 0.6, 0.45, 1.0)


def add_table(spec: mujoco.MjSpec, table: dict, *, contype: int, rgba=None):
    """Add the table to ``spec``'s world body: a box whose top is at z = 0.

    Both the touch scene (:func:`actvh.sim.scene.build_scene`) and the grasping scene
    (:class:`actvh.grasping.execute.GraspScene`) build their table here, from the same
    ``sim.table`` block, so they stand on the same table.

    Args:
        spec: the scene being built.
        table: the ``sim.table`` block: ``centre_xy_m`` (2,), ``size_xy_m`` (2,) and ``thickness_m``,
            metres.
        contype: the table's collision type. The touch scene uses 0: its object is welded to the
            world, so only the arm and the finger (whose contype the table's affinity matches) must
            touch the table. The grasping scene uses 1: its object is a free body that rests on it.
        rgba: (4,) colour, or None for MuJoCo's default grey (the grasping scene is never drawn).

    Returns:
        The added geom (named :data:`TABLE`), with friction :data:`TABLE_FRICTION` (the same in both
        scenes, as it always was), conaffinity
        :data:`actvh.sim.robot.CONAFFINITY_ENV` and geom group 0.
    """
    geom = spec.worldbody.add_geom(
        name=TABLE, type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[table["size_xy_m"][0] / 2, table["size_xy_m"][1] / 2, table["thickness_m"] / 2],
        pos=[table["centre_xy_m"][0], table["centre_xy_m"][1], -table["thickness_m"] / 2],
        friction=list(TABLE_FRICTION), contype=contype, conaffinity=CONAFFINITY_ENV, group=0)
    if rgba is not None:
        geom.rgba = list(rgba)
    return geom


def new_spec(obj_name: str, cfg: dict) -> mujoco.MjSpec:
    """The scene's spec with its options, the light, the floor and the table."""
    spec = mujoco.MjSpec()
    spec.modelname = f"actvh_{obj_name}"
    spec.option.timestep = float(cfg["touch"]["timestep_s"])
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.visual.global_.offwidth = max(1280, int(cfg["camera"]["width"]))
    spec.visual.global_.offheight = max(960, int(cfg["camera"]["height"]))
    spec.visual.headlight.ambient = [0.35, 0.35, 0.35]
    wb = spec.worldbody
    wb.add_light(name="sun", pos=[0.5, -0.5, 2.5], dir=[-0.1, 0.2, -1], diffuse=[0.7, 0.7, 0.7], castshadow=True)
    wb.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[3, 3, 0.1], pos=[0, 0, -0.75],
                rgba=[0.55, 0.57, 0.6, 1], contype=0, conaffinity=0)
    add_table(spec, cfg["table"], contype=0, rgba=TABLE_RGBA)
    return spec


def add_arm(spec: mujoco.MjSpec, cfg: dict) -> ArmInfo:
    """Attach the arm with the finger to ``spec`` as the ``sim.robot`` block of the resolved ``sim``
    config ``cfg`` says (base on the table top at ``base_xy_m``, finger length and radius, metres).

    The one place the touch robot is built: :func:`build_scene` (the true scene) and
    :class:`actvh.sim.planning.TouchPlanner` (the robot's own model: the arm and the table of
    :func:`new_spec`, nothing else) both call it.
    """
    rb = cfg["robot"]
    return load_arm(spec, tool="finger", base_pos_m=(rb["base_xy_m"][0], rb["base_xy_m"][1], 0.0),
                    finger_length_m=rb["finger_length_m"], finger_radius_m=rb["finger_radius_m"])
