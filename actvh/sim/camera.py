"""The depth camera: an Intel RealSense D4xx model, depth images to world-frame clouds.

Conventions: pixel (u, v) has u to the right and v down, centred at (u + 0.5, v + 0.5); the
optical frame is OpenCV's (x right, y down, z forward). A MuJoCo camera looks along its -z
with +y up, so its frame is the optical frame with y and z negated.

Intrinsics: square pixels, principal point at the image centre, focal length 385 px at
640 x 480 (a typical D435/D430 depth-stream calibration; horizontal field of view about
79.5 degrees), scaled with the width for other resolutions.

Two renderers give the same depth image:

* ``raycast`` (default, GL-free): one ``mujoco.mj_multiRay`` ray per pixel. Only pixels inside
  the projection of the object's bounding box are cast, since the cloud keeps only object
  points.
* ``egl``: MuJoCo's OpenGL renderer through EGL (``MUJOCO_GL=egl`` must be set before
  ``mujoco`` is imported), depth plus a segmentation image.

Depth noise (off by default) follows the D4xx stereo error model: axial noise with standard
deviation ``sigma_z = z^2 * subpixel / (f * baseline)`` (Intel's RMS-error formula; 0.08 px
subpixel, 50 mm baseline: about 2 mm at 0.7 m), quantisation to the 1 mm depth unit, and
dropped pixels at grazing incidence and at random.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import mujoco
import numpy as np
from scipy.spatial import cKDTree

#: Focal length (px) of the D4xx depth stream at 640 px width.
D4XX_FOCAL_PX_AT_640 = 385.0


@dataclass
class Intrinsics:
    """Pinhole intrinsics. fx, fy, cx, cy in pixels; width, height in pixels."""

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float

    @property
    def fovy_deg(self) -> float:
        """Vertical field of view, degrees (what a MuJoCo camera takes)."""
        return float(np.degrees(2.0 * np.arctan(self.height / 2.0 / self.fy)))


def realsense_intrinsics(width: int = 640, height: int = 480, focal_px: float | None = None) -> Intrinsics:
    """D4xx depth intrinsics at a resolution (focal length scaled with the width)."""
    if width < 8 or height < 8:
        raise ValueError(f"sim.camera: resolution {width}x{height} is too small")
    f = D4XX_FOCAL_PX_AT_640 * width / 640.0 if focal_px is None else float(focal_px)
    if not f > 0:
        raise ValueError(f"sim.camera.focal_px must be positive, got {focal_px}")
    return Intrinsics(width, height, f, f, width / 2.0, height / 2.0)


def look_at_rotation(position_m, target_m, up=(0.0, 0.0, 1.0)) -> np.ndarray:
    """(3, 3) rotation whose columns are the MuJoCo camera axes (x right, y up, z backwards)
    for a camera at ``position_m`` looking at ``target_m``."""
    position_m, target_m = np.asarray(position_m, float), np.asarray(target_m, float)
    forward = target_m - position_m
    if np.linalg.norm(forward) < 1e-6:
        raise ValueError("sim.camera: position and look-at point coincide")
    forward /= np.linalg.norm(forward)
    right = np.cross(forward, up)
    if np.linalg.norm(right) < 1e-6:
        raise ValueError("sim.camera: the camera looks straight up or down; give another position")
    right /= np.linalg.norm(right)
    cam_up = np.cross(right, forward)
    return np.column_stack([right, cam_up, -forward])


def pixel_rays(intr: Intrinsics, rotation: np.ndarray, u: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World-frame unit ray directions (n, 3) of pixels (u, v) and their cosines (n,) with the
    optical axis (depth = distance * cosine)."""
    x = (u + 0.5 - intr.cx) / intr.fx
    y = (v + 0.5 - intr.cy) / intr.fy
    cam = np.stack([x, -y, -np.ones_like(x)], axis=1)  # MuJoCo camera frame
    norm = np.linalg.norm(cam, axis=1)
    dirs = (cam / norm[:, None]) @ rotation.T
    return dirs, 1.0 / norm


def project(intr: Intrinsics, position_m, rotation, points_m) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pixel coordinates (u, v) and depth z (m) of world points (n, 3)."""
    local = (np.asarray(points_m, float) - position_m) @ rotation  # MuJoCo camera frame
    z = -local[:, 2]
    u = intr.fx * local[:, 0] / z + intr.cx
    v = -intr.fy * local[:, 1] / z + intr.cy
    return u, v, z


@dataclass
class DepthWindow:
    """One ray per pixel of a window of the image, whatever each ray hit first.

    u0, v0: the window's first pixel. depth_m: (h, w) z-depth, metres, inf where no ray hit within the
    maximum depth. geom: (h, w) int, the geom each ray hit (-1: none). cos_incidence: (h, w) |cos| of the
    angle between the ray and the surface normal (0 where nothing was hit).
    """

    u0: int
    v0: int
    depth_m: np.ndarray
    geom: np.ndarray
    cos_incidence: np.ndarray

    def pixels(self, mask: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(u, v, depth_m, cos_incidence) of the window's pixels in ``mask`` (h, w), row by row."""
        vv, uu = np.nonzero(mask)
        return uu + self.u0, vv + self.v0, self.depth_m[vv, uu], self.cos_incidence[vv, uu]


def raycast_window(model, data, intr: Intrinsics, position_m, rotation, bbox_world: np.ndarray,
                   geomgroup=(1, 1, 1, 0, 0, 0), margin_px: int = 2, max_depth_m: float = 10.0) -> DepthWindow:
    """Cast one ray per pixel inside the projection of ``bbox_world`` ((2, 3) min/max corners), widened by
    ``margin_px`` pixels (the whole image when the box straddles the image plane): a :class:`DepthWindow`."""
    corners = np.array([[bbox_world[i, 0], bbox_world[j, 1], bbox_world[k, 2]]
                        for i in (0, 1) for j in (0, 1) for k in (0, 1)])
    u, v, z = project(intr, position_m, rotation, corners)
    if np.any(z <= 0):  # the object straddles the image plane: cast the whole image
        u0, u1, v0, v1 = 0, intr.width, 0, intr.height
    else:
        u0 = max(int(np.floor(u.min())) - margin_px, 0)
        u1 = min(int(np.ceil(u.max())) + margin_px, intr.width)
        v0 = max(int(np.floor(v.min())) - margin_px, 0)
        v1 = min(int(np.ceil(v.max())) + margin_px, intr.height)
    h, w = max(v1 - v0, 0), max(u1 - u0, 0)
    if h == 0 or w == 0:
        return DepthWindow(u0, v0, np.zeros((h, w)), np.zeros((h, w), dtype=np.int32), np.zeros((h, w)))
    uu, vv = np.meshgrid(np.arange(u0, u1), np.arange(v0, v1))
    uu, vv = uu.ravel(), vv.ravel()
    dirs, cos = pixel_rays(intr, rotation, uu, vv)
    n = len(uu)
    geomid = np.zeros(n, dtype=np.int32)
    dist = np.zeros(n, dtype=np.float64)
    normal = np.zeros(3 * n, dtype=np.float64)
    mujoco.mj_multiRay(model, data, np.asarray(position_m, float), dirs.ravel(),
                       np.asarray(geomgroup, dtype=np.uint8), 1, -1, geomid, dist, normal, n, max_depth_m)
    hit = dist > 0
    geomid = np.where(hit, geomid, -1)
    depth = np.where(hit, dist * cos, np.inf)
    cos_inc = np.where(hit, np.abs(np.einsum("ij,ij->i", normal.reshape(n, 3), dirs)), 0.0)
    return DepthWindow(u0, v0, depth.reshape(h, w), geomid.reshape(h, w), cos_inc.reshape(h, w))


def raycast_depth(model, data, intr: Intrinsics, position_m, rotation, target_geom: int,
                  bbox_world: np.ndarray, geomgroup=(1, 1, 1, 0, 0, 0), margin_px: int = 2,
                  max_depth_m: float = 10.0) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Cast one ray per pixel inside the projection of ``bbox_world`` ((2, 3) min/max corners).

    Returns:
        (u, v, depth_m, cos_incidence) of the pixels whose ray hits ``target_geom`` first:
        integer pixel coordinates (n,), z-depth (n,) metres, and |cos| of the angle between
        the ray and the surface normal (n,).
    """
    win = raycast_window(model, data, intr, position_m, rotation, bbox_world, geomgroup, margin_px, max_depth_m)
    return win.pixels(win.geom == target_geom)


def _disc(radius_px: int) -> np.ndarray:
    r = int(radius_px)
    y, x = np.mgrid[-r:r + 1, -r:r + 1]
    return x * x + y * y <= r * r


def flying_pixels(depth_m: np.ndarray, probability: float, jump_m: float, rng: np.random.Generator) -> np.ndarray:
    """Depth (h, w) with flying pixels at depth edges: a pixel whose 4-neighbour lies more than ``jump_m``
    farther or nearer (a depth discontinuity) takes, with ``probability``, a depth drawn uniformly between
    its own and that neighbour's (the one with the largest jump): the mixed depths a stereo camera's
    matching window gives where it straddles foreground and background. Pixels without a return (inf) stay so
    and are no neighbour."""
    z = np.asarray(depth_m, dtype=float)
    if probability <= 0 or z.size == 0:
        return z.copy()
    best = np.zeros_like(z)  # signed jump to the neighbour with the largest |jump|
    for axis in (0, 1):
        for step in (1, -1):
            other = np.roll(z, step, axis=axis)
            edge = [slice(None), slice(None)]
            edge[axis] = 0 if step == 1 else -1
            other[tuple(edge)] = np.inf  # np.roll wraps around: the window's border has no neighbour there
            both = np.isfinite(z) & np.isfinite(other)
            jump = np.zeros_like(z)
            jump[both] = other[both] - z[both]
            best = np.where(np.abs(jump) > np.abs(best), jump, best)
    fly = (np.abs(best) > float(jump_m)) & (rng.random(z.shape) < float(probability))
    out = z.copy()
    out[fly] = z[fly] + rng.random(int(fly.sum())) * best[fly]
    return out


def segmentation_mask(object_mask: np.ndarray, valid: np.ndarray, leak_px: int, leak_probability: float,
                      thin_px: int, rng: np.random.Generator) -> np.ndarray:
    """The object mask (h, w) an imperfect segmentation gives from the true one, ``object_mask``.

    ``thin_px`` > 0: parts of the object narrower than about 2 * thin_px + 1 pixels are lost (a binary
    opening with a disc of that radius, as a segmentation that misses thin handles and rims). ``leak_px``
    > 0: pixels within that many pixels of the true object with a return (``valid``) -- the table, the
    background -- join the mask, each with ``leak_probability``."""
    from scipy import ndimage

    mask = np.asarray(object_mask, dtype=bool)
    out = ndimage.binary_opening(mask, structure=_disc(thin_px)) if thin_px > 0 else mask.copy()
    if leak_px > 0 and leak_probability > 0:
        ring = ndimage.binary_dilation(mask, structure=_disc(leak_px)) & ~mask & np.asarray(valid, bool)
        out |= ring & (rng.random(mask.shape) < float(leak_probability))
    return out


def imperfect_pixels(win: DepthWindow, target_geom: int, noise: dict, segmentation: dict,
                     rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(u, v, depth_m, cos_incidence) of the pixels a real camera and segmentation would keep as the
    object's, before the D4xx noise (:func:`add_depth_noise`): flying pixels at depth edges
    (``noise.flying_pixels``, ``noise.edge_jump_m``; with ``noise.enabled``), then the segmentation's
    errors (``segmentation.leak_px``, ``leak_probability``, ``thin_px``)."""
    depth = win.depth_m
    if noise["enabled"]:
        depth = flying_pixels(depth, float(noise["flying_pixels"]), float(noise["edge_jump_m"]), rng)
    mask = segmentation_mask(win.geom == target_geom, np.isfinite(win.depth_m), int(segmentation["leak_px"]),
                             float(segmentation["leak_probability"]), int(segmentation["thin_px"]), rng)
    return dataclasses.replace(win, depth_m=depth).pixels(mask)


def imperfections_on(noise: dict, segmentation: dict) -> bool:
    """Whether a capture needs the whole window (:func:`imperfect_pixels`): flying pixels or a
    segmentation error switched on."""
    return bool((noise["enabled"] and noise["flying_pixels"] > 0) or segmentation["thin_px"] > 0
                or (segmentation["leak_px"] > 0 and segmentation["leak_probability"] > 0))


def egl_depth(model, data, intr: Intrinsics, camera_name: str, target_geom: int,
              renderer_cache: dict | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Depth through MuJoCo's OpenGL renderer (EGL). Same return as :func:`raycast_depth`;
    the incidence cosine is estimated from the depth image's gradient."""
    import os

    if os.environ.get("MUJOCO_GL", "").lower() != "egl":
        raise RuntimeError(
            "sim.camera.render='egl' needs MUJOCO_GL=egl in the environment before mujoco is "
            "imported (set it, or use render: raycast, which needs no OpenGL)"
        )
    cache = renderer_cache if renderer_cache is not None else {}
    if "renderer" not in cache:
        cache["renderer"] = mujoco.Renderer(model, intr.height, intr.width)
    r = cache["renderer"]
    opt = mujoco.MjvOption()
    opt.geomgroup[:] = [1, 1, 1, 0, 0, 0]
    r.update_scene(data, camera=camera_name, scene_option=opt)
    r.enable_depth_rendering()
    depth = r.render().copy()
    r.disable_depth_rendering()
    r.enable_segmentation_rendering()
    seg = r.render().copy()
    r.disable_segmentation_rendering()
    mask = (seg[:, :, 0] == target_geom) & (seg[:, :, 1] == int(mujoco.mjtObj.mjOBJ_GEOM))
    vv, uu = np.nonzero(mask)
    z = depth[vv, uu].astype(float)
    # incidence from the depth gradient (surface normal of the back-projected image)
    gy, gx = np.gradient(depth.astype(float))
    zx = gx[vv, uu] * intr.fx / np.maximum(z, 1e-6)
    zy = gy[vv, uu] * intr.fy / np.maximum(z, 1e-6)
    cos_inc = 1.0 / np.sqrt(1.0 + zx ** 2 + zy ** 2)
    return uu, vv, z, cos_inc


def add_depth_noise(depth_m: np.ndarray, cos_inc: np.ndarray, intr: Intrinsics, params: dict,
                    rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Apply the D4xx noise model to z-depths (n,) m. Returns (noisy depth (n,), keep mask (n,))."""
    sigma = depth_m ** 2 * float(params["subpixel_px"]) / (intr.fx * float(params["baseline_m"]))
    noisy = depth_m + rng.normal(0.0, 1.0, depth_m.shape) * sigma
    unit = float(params["depth_unit_m"])
    if unit > 0:
        noisy = np.round(noisy / unit) * unit
    keep = cos_inc >= float(params["grazing_cos"])
    if params["dropout"] > 0:
        keep &= rng.random(depth_m.shape) >= float(params["dropout"])
    return noisy, keep


def backproject(intr: Intrinsics, position_m, rotation, u, v, depth_m) -> np.ndarray:
    """World points (n, 3) m of pixels (u, v) at z-depths (n,) m."""
    dirs, cos = pixel_rays(intr, rotation, np.asarray(u, float), np.asarray(v, float))
    return np.asarray(position_m, float) + dirs * (depth_m / cos)[:, None]


def filter_cloud(points_m: np.ndarray, cloud: dict) -> np.ndarray:
    """The simulated camera's cloud stage on (n, 3) points, world metres (z up, the table top at z = 0):
    the points lower than ``cloud["table_crop_m"]`` dropped (when > 0), :func:`voxel_downsample` to
    ``voxel_m``, then :func:`remove_statistical_outliers` (``outlier_neighbours``, ``outlier_std``): the
    ``sim.cloud`` block. ``next-touch --filter-cloud`` gives a real camera's cloud the same treatment."""
    points = np.asarray(points_m, dtype=float).reshape(-1, 3)
    crop = float(cloud["table_crop_m"])
    if crop > 0:
        points = points[points[:, 2] >= crop]
    points = voxel_downsample(points, float(cloud["voxel_m"]))
    return remove_statistical_outliers(points, int(cloud["outlier_neighbours"]), float(cloud["outlier_std"]))


def voxel_downsample(points_m: np.ndarray, voxel_m: float) -> np.ndarray:
    """One point per occupied voxel of size ``voxel_m``: the input point nearest the voxel's
    mean (so every kept point is a measured point). (n, 3) -> (k, 3); ``voxel_m <= 0`` keeps all."""
    if voxel_m <= 0 or len(points_m) == 0:
        return points_m
    keys = np.floor(points_m / voxel_m).astype(np.int64)
    _, inverse, counts = np.unique(keys, axis=0, return_inverse=True, return_counts=True)
    inverse = inverse.ravel()
    sums = np.zeros((len(counts), 3))
    np.add.at(sums, inverse, points_m)
    means = sums / counts[:, None]
    d2 = np.sum((points_m - means[inverse]) ** 2, axis=1)
    order = np.lexsort((d2, inverse))
    first = order[np.r_[True, inverse[order][1:] != inverse[order][:-1]]]
    return points_m[np.sort(first)]


def remove_statistical_outliers(points_m: np.ndarray, neighbours: int = 20, std_ratio: float = 2.0) -> np.ndarray:
    """Drop points whose mean distance to their ``neighbours`` nearest points exceeds the
    cloud's mean by ``std_ratio`` standard deviations (Open3D's statistical outlier removal).
    (n, 3) -> (k, 3); ``neighbours <= 0`` keeps all."""
    if neighbours <= 0 or len(points_m) <= neighbours:
        return points_m
    d, _ = cKDTree(points_m).query(points_m, k=neighbours + 1)
    mean_d = d[:, 1:].mean(axis=1)
    keep = mean_d <= mean_d.mean() + std_ratio * mean_d.std()
    return points_m[keep]


@dataclass
class CameraCloud:
    """The object's cloud seen by the depth camera.

    Attributes:
        points_m: (n, 3) world frame, metres (object points only, downsampled, outliers removed).
        camera_position_m: (3,) optical centre, world metres.
        view_direction: (3,) unit vector from the camera towards the object (its look-at point).
        raw_points: number of object pixels before downsampling and outlier removal.
        seconds: wall time of the capture.
    """

    points_m: np.ndarray
    camera_position_m: np.ndarray
    view_direction: np.ndarray
    raw_points: int = 0
    seconds: float = 0.0
    extras: dict = field(default_factory=dict)
