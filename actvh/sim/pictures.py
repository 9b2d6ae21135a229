"""Pictures of the scene for the docs: the depth camera's view and the arm at a touch.

Rendering uses MuJoCo's OpenGL renderer offscreen, so ``MUJOCO_GL=egl`` (or ``osmesa``) must be
set before ``mujoco`` is first imported.
"""

from __future__ import annotations

import os
from pathlib import Path

import mujoco
import numpy as np

from .scene import CAMERA, Scene


def _check_gl() -> None:
    if os.environ.get("MUJOCO_GL", "").lower() not in ("egl", "osmesa"):
        raise RuntimeError("scene pictures need MUJOCO_GL=egl (or osmesa) set before mujoco is imported")


def default_touch(scene: Scene) -> tuple[np.ndarray, np.ndarray]:
    """A touch for the picture: the middle of the object's side facing the robot, along +x."""
    lo, hi = scene.object_mesh_world.bounds
    y, z = (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2
    origin = np.array([lo[0] - 0.05, y, z])
    locs, _, _ = scene.object_mesh_world.ray.intersects_location([origin], [[1.0, 0.0, 0.0]])
    target = locs[np.argmin(locs[:, 0])] if len(locs) else np.array([lo[0], y, z])
    return target, np.array([1.0, 0.0, 0.0])


def render_pictures(scene: Scene, camera_png: str | Path, touch_png: str | Path, touch_result=None,
                    width: int = 800, height: int = 600, seed: int = 0):
    """Write the camera view (arm at home) and a side view with the arm at a touch.

    Args:
        touch_result: a :class:`actvh.sim.touch.TouchResult` with ``q_contact``; None runs
            :func:`default_touch`.
    Returns:
        the TouchResult shown.
    """
    _check_gl()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if touch_result is None or touch_result.q_contact is None:
        target, approach = default_touch(scene)
        touch_result = scene.touch(target, approach, seed=seed)
    m, d = scene.model, scene.data
    intr = scene.intrinsics
    renderer = mujoco.Renderer(m, intr.height, intr.width)
    scene.set_arm(scene.arm.home_qpos)
    renderer.update_scene(d, camera=CAMERA)
    cam_img = renderer.render().copy()
    renderer.close()

    q = touch_result.q_contact if touch_result.q_contact is not None else scene.arm.home_qpos
    scene.set_arm(q)
    free = mujoco.MjvCamera()
    free.type = mujoco.mjtCamera.mjCAMERA_FREE
    centre = scene.object_mesh_world.bounds.mean(axis=0)
    free.lookat[:] = (centre + np.array([0.0, 0.0, 0.1])) * [0.6, 1, 1]
    free.distance = 1.6
    free.azimuth = -60.0
    free.elevation = -22.0
    renderer = mujoco.Renderer(m, height, width)
    renderer.update_scene(d, camera=free)
    touch_img = renderer.render().copy()
    renderer.close()
    scene.set_arm(scene.arm.home_qpos)

    for path, img, title in (
        (camera_png, cam_img, f"{scene.name}@{scene.rotation}: depth camera view ({intr.width}x{intr.height})"),
        (touch_png, touch_img, f"{scene.name}@{scene.rotation}: touch, outcome {touch_result.outcome}"
         + ("" if np.isnan(touch_result.error_mm) else f", error {touch_result.error_mm:.2f} mm")),
    ):
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        fig = plt.figure(figsize=(img.shape[1] / 100, img.shape[0] / 100 + 0.3), dpi=100)
        ax = fig.add_axes([0, 0, 1, img.shape[0] / (img.shape[0] + 30)])
        ax.imshow(img)
        ax.set_axis_off()
        fig.suptitle(title, fontsize=9, y=0.995)
        fig.savefig(path)
        plt.close(fig)
    return touch_result
