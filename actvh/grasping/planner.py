"""Antipodal parallel-jaw grasp planning for the Robotiq 2F-85 on a (reconstructed) mesh.

A grasp is a pose of the *grasp frame*: origin midway between the two finger pads (the pad
centres), ``z`` the approach direction (the direction the hand moves in to reach the grasp),
``y`` the closing axis (the line between the pads), ``x = y cross z``.  For the Robotiq 2F-85 of
the robosuite assets this frame is the gripper's adapter frame shifted ``PAD_CENTRE_DEPTH_M``
along its z axis (see :mod:`actvh.grasping.execute`).

Planning (all in the world frame, metres, table top at z = 0):

1. sample surface points with their outward normals on the mesh; from each, cast a ray into the
   object inside the friction cone of the inward normal; the exit point is the second contact
   when its normal also lies inside the friction cone (an antipodal pair) and the pair is
   narrower than the stroke;
2. around each pair's axis, try the top-down approach and ``n_approach`` others (those that move
   up from below the table are dropped) and a few depths along the approach;
3. reject poses whose pre-shaped hand (opened to the pair's width plus a margin; a box per
   collision geom of the 2F-85, swept back along the approach by the pre-grasp distance)
   contains points of the mesh, or that reach below the table;
4. close the jaws on the mesh: rays from a grid over each pad, along the closing axis, give the
   contact patch of each pad (the hits within ``patch_tolerance_m`` of the first one) with the
   mesh's normals there;
5. rank by the epsilon quality of those contacts (:mod:`actvh.grasping.quality`).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np
import trimesh

from actvh.grasping.gripper import PAD_CENTRE_DEPTH_M, finger_geometry
from actvh.grasping.quality import characteristic_radius, epsilon_quality

log = logging.getLogger(__name__)

__all__ = ["Grasp", "PlannerSettings", "gripper_boxes", "plan_grasps", "PAD_CENTRE_DEPTH_M"]

#: half the open distance between the inner pad faces (m); the stroke is 2x this (85 mm)
PAD_OPEN_HALF_M = 0.0427
#: pad half-extents (m) along x (width) and z (length, along the approach) in the grasp frame
PAD_HALF_X_M = 0.010
PAD_Z_RANGE_M = (-0.0179, 0.0156)
#: the arm's wrist behind the hand, as a box in the grasp frame (x_half, y_half, z_min, z_max)
_WRIST_BOX = (0.045, 0.045, -0.26, -0.1342)


def pad_forward_m(width_m: float) -> float:
    """Forward shift (m, along the approach) of the pad centres when the jaws close to ``width_m``.

    The parallel four-bar of the 2F-85 carries the pads forward as they close (measured on the
    MuJoCo model, :func:`actvh.grasping.gripper.finger_geometry`).
    """
    geo = finger_geometry()
    return float(np.interp(width_m, geo["gap_m"][::-1], geo["forward_m"][::-1]))


def gripper_boxes(margin_m: float = 0.0, sweep_m: float = 0.0, opening_m: float | None = None) -> np.ndarray:
    """The hand, opened to ``opening_m``, as boxes in the grasp frame.

    One axis-aligned box per collision geom of the 2F-85 (measured on the MuJoCo model at the
    tabulated knuckle angle whose gap is the smallest at least ``opening_m``; fully open when
    None), plus the arm's wrist behind it.

    Parameters
    ----------
    margin_m : float
        Grown on every side (metres).
    sweep_m : float
        Each box is extended this far back along -z (the volume swept on the approach from the
        pre-grasp pose).
    opening_m : float or None
        Pre-shaped gap between the pads (metres).

    Returns
    -------
    (b, 2, 3) float, metres
        ``[lower corner, upper corner]`` per box; the fingertip boxes are the last two.
    """
    geo = finger_geometry()
    if opening_m is None:
        i = 0
    else:
        wide = np.flatnonzero(geo["gap_m"] >= opening_m - 1e-9)
        i = int(wide[-1]) if len(wide) else 0
    order = [n for n in geo["names"] if "fingertip" not in n] + [n for n in geo["names"] if "fingertip" in n]
    boxes = np.array([geo["boxes"][i][geo["names"].index(n)] for n in order])
    xh, yh, z0, z1 = _WRIST_BOX
    boxes = np.concatenate([[[[-xh, -yh, z0], [xh, yh, z1]]], boxes])
    boxes[:, 0] -= margin_m
    boxes[:, 1] += margin_m
    boxes[:, 0, 2] -= sweep_m
    return boxes


@dataclass
class PlannerSettings:
    """Settings of :func:`plan_grasps` (the ``grasping.planner`` config block)."""

    n_points: int = 300  #: surface points tried as first contacts
    mu: float = 0.5  #: friction coefficient for the antipodal test and the quality
    n_edges: int = 8  #: friction-cone edges
    n_approach: int = 8  #: approach directions around each pair's axis
    depths_m: tuple = (0.0, -0.01, -0.02, -0.03)  #: shifts of the grasp centre along the approach
    max_width_m: float = 0.080  #: widest pair accepted (the stroke is 85 mm)
    min_width_m: float = 0.003  #: narrowest pair accepted
    collision_margin_m: float = 0.003  #: clearance kept between the open gripper and the mesh
    pregrasp_m: float = 0.10  #: pre-grasp distance back along the approach (swept volume)
    table_z_m: float = 0.0  #: table top height
    table_clearance_m: float = 0.005  #: lowest allowed gripper box corner above the table
    max_approach_up: float = 0.2  #: largest upward (+z) component of the approach direction
    patch_grid: int = 3  #: rays per side of each pad's grid
    patch_tolerance_m: float = 0.001  #: hits this close to the first one belong to the patch
    patch_max_points: int = 3  #: contacts kept per pad (spread over the patch)
    max_evaluated: int = 80  #: collision-free candidates whose quality is computed
    max_grasps: int = 50  #: grasps returned (best first)
    cloud_points: int = 3000  #: mesh surface points used for collision checks
    preshape_margin_m: float = 0.0  #: > 0: the hand approaches opened to the width + 2 x this; 0: fully open

    @classmethod
    def from_config(cls, block: dict | None) -> "PlannerSettings":
        block = dict(block or {})
        known = set(cls.__dataclass_fields__)
        unknown = set(block) - known
        if unknown:
            raise ValueError(f"grasping.planner: unknown keys {sorted(unknown)}; known: {sorted(known)}")
        if "depths_m" in block:
            block["depths_m"] = tuple(block["depths_m"])
        return cls(**block)


@dataclass
class Grasp:
    """A planned grasp (world frame, metres).

    ``rotation`` (3, 3) has the grasp frame's axes as columns: x, y (closing axis), z (approach).
    ``contacts`` (m, 3) and ``contact_normals`` (m, 3, inward) are where the jaws meet the mesh.
    """

    centre_m: np.ndarray
    rotation: np.ndarray
    width_m: float
    quality: float
    contacts: np.ndarray = field(repr=False)
    contact_normals: np.ndarray = field(repr=False)
    opening_m: float = 2 * PAD_OPEN_HALF_M  #: gap the hand is pre-shaped to for the approach

    @property
    def approach(self) -> np.ndarray:
        """(3,) unit direction of motion onto the grasp."""
        return self.rotation[:, 2]

    @property
    def axis(self) -> np.ndarray:
        """(3,) unit closing axis."""
        return self.rotation[:, 1]

    def pose(self) -> np.ndarray:
        """(4, 4) grasp-frame-to-world transform."""
        T = np.eye(4)
        T[:3, :3] = self.rotation
        T[:3, 3] = self.centre_m
        return T


def _perpendicular_basis(axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    helper = np.array([0.0, 0.0, 1.0]) if abs(axis[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    u = np.cross(axis, helper)
    u /= np.linalg.norm(u)
    return u, np.cross(axis, u)


def _antipodal_pairs(mesh, settings, rng):
    """(p, 3) first contacts, (p, 3) second contacts, (p, 3) unit axes from first to second."""
    points, faces = trimesh.sample.sample_surface(mesh, settings.n_points, seed=int(rng.integers(2**31)))
    normals = mesh.face_normals[faces]
    cos_cone = np.cos(np.arctan(settings.mu))
    # direction into the object: -n perturbed within half the friction cone
    half = np.arctan(settings.mu) * 0.5
    tilt = rng.uniform(0.0, half, len(points))
    spin = rng.uniform(0.0, 2 * np.pi, len(points))
    dirs = np.empty_like(points)
    for i, n in enumerate(normals):
        u, v = _perpendicular_basis(-n)
        dirs[i] = np.cos(tilt[i]) * -n + np.sin(tilt[i]) * (np.cos(spin[i]) * u + np.sin(spin[i]) * v)
    origins = points + 1e-5 * dirs
    locs, ray_idx, tri_idx = mesh.ray.intersects_location(origins, dirs, multiple_hits=True)
    first, second, axes = [], [], []
    if len(locs) == 0:
        return np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((0, 3))
    dist = np.einsum("ij,ij->i", locs - origins[ray_idx], dirs[ray_idx])
    order = np.lexsort((dist, ray_idx))
    seen = set()
    for j in order:
        r = ray_idx[j]
        if r in seen or dist[j] < settings.min_width_m:
            continue
        # the first hit beyond min width where the ray leaves the object
        n2 = mesh.face_normals[tri_idx[j]]
        if np.dot(n2, dirs[r]) <= 0:  # entering again (should not happen before an exit)
            continue
        seen.add(r)
        if dist[j] > settings.max_width_m:
            continue
        if np.dot(n2, dirs[r]) < cos_cone or np.dot(-normals[r], dirs[r]) < cos_cone:
            continue
        first.append(points[r])
        second.append(locs[j])
        axes.append(dirs[r])
    return np.asarray(first).reshape(-1, 3), np.asarray(second).reshape(-1, 3), np.asarray(axes).reshape(-1, 3)


def _in_boxes(local_pts: np.ndarray, boxes: np.ndarray) -> bool:
    """True when any of ``local_pts`` (n, 3) lies inside any of ``boxes`` (b, 2, 3)."""
    near = np.all((local_pts > boxes[:, 0].min(axis=0)) & (local_pts < boxes[:, 1].max(axis=0)), axis=1)
    local_pts = local_pts[near]
    if len(local_pts) == 0:
        return False
    lo, hi = boxes[:, 0][:, None, :], boxes[:, 1][:, None, :]
    inside = np.all((local_pts[None] > lo) & (local_pts[None] < hi), axis=2)
    return bool(inside.any())


def _spread(points: np.ndarray, k: int) -> np.ndarray:
    """Indices of at most ``k`` of ``points`` (n, 3) chosen by farthest-point sampling."""
    if len(points) <= k:
        return np.arange(len(points))
    chosen = [int(np.argmax(np.linalg.norm(points - points.mean(axis=0), axis=1)))]
    dist = np.linalg.norm(points - points[chosen[0]], axis=1)
    while len(chosen) < k:
        nxt = int(np.argmax(dist))
        chosen.append(nxt)
        dist = np.minimum(dist, np.linalg.norm(points - points[nxt], axis=1))
    return np.asarray(chosen)


def _close_jaws(mesh, centre, R, settings, forward_m: float = 0.0, half_open_m: float = PAD_OPEN_HALF_M):
    """Contact patches of the two pads closing on the mesh.

    Returns (contacts (m, 3), inward normals (m, 3), width, lateral offset) or None when a pad
    meets nothing.  The lateral offset (metres, along the grasp x axis) is the mean position of
    the pads' first contacts: a grasp whose contacts sit at the edge of the pads is re-centred by
    it.
    """
    g = settings.patch_grid
    xs = np.linspace(-PAD_HALF_X_M * 0.8, PAD_HALF_X_M * 0.8, g)
    zs = np.linspace(PAD_Z_RANGE_M[0] * 0.85, PAD_Z_RANGE_M[1] * 0.85, g) + forward_m
    grid = np.array([[x, z] for x in xs for z in zs])
    contacts, normals, faces_y, firsts = [], [], [], []
    for side in (-1.0, 1.0):
        local = np.column_stack([grid[:, 0], np.full(len(grid), side * half_open_m), grid[:, 1]])
        origins = centre + local @ R.T
        d = -side * R[:, 1]
        dirs = np.tile(d, (len(grid), 1))
        locs, ray_idx, tri_idx = mesh.ray.intersects_location(origins, dirs, multiple_hits=False)
        if len(locs) == 0:
            return None
        depth = (locs - origins[ray_idx]) @ d
        ok = depth < half_open_m * 2
        if not ok.any():
            return None
        locs, depth, tri_idx, ray_idx = locs[ok], depth[ok], tri_idx[ok], ray_idx[ok]
        keep = np.flatnonzero(depth <= depth.min() + settings.patch_tolerance_m)
        first = depth <= depth.min() + 0.25 * settings.patch_tolerance_m
        firsts.append(grid[ray_idx[first], 0].mean())
        keep = keep[_spread(locs[keep], settings.patch_max_points)]
        contacts.append(locs[keep])
        normals.append(-mesh.face_normals[tri_idx[keep]])
        faces_y.append(side * (half_open_m - depth.min()))
    width = faces_y[1] - faces_y[0]
    if width <= 0:
        return None
    return np.vstack(contacts), np.vstack(normals), float(width), float(np.mean(firsts))


#: The eight corners of a box (lo, hi) as indices into its (2, 3) bounds.
_CORNERS = np.array([[i, j, k] for i in (0, 1) for j in (0, 1) for k in (0, 1)])


def _box_corners(boxes: np.ndarray) -> np.ndarray:
    """(8 b, 3) corners of boxes (b, 2, 3), hand frame."""
    return boxes[:, _CORNERS, [0, 1, 2]].reshape(-1, 3)


def _collision_cloud(mesh, settings: PlannerSettings, rng: np.random.Generator) -> np.ndarray:
    """``settings.cloud_points`` evenly spread surface points (m, 3) the hand boxes must not contain."""
    cloud = trimesh.sample.sample_surface_even(mesh, settings.cloud_points, seed=int(rng.integers(2**31)))[0]
    if len(cloud) < settings.cloud_points // 2:  # sample_surface_even rejects too many on odd meshes
        cloud = trimesh.sample.sample_surface(mesh, settings.cloud_points, seed=int(rng.integers(2**31)))[0]
    return cloud


def _approach_directions(axis: np.ndarray, settings: PlannerSettings, rng: np.random.Generator) -> list:
    """Unit approaches (3,) normal to the closing ``axis``: top-down first (unless the axis is near
    vertical), then ``n_approach`` around it from a random phase; those moving up faster than
    ``max_approach_up`` dropped."""
    u, v = _perpendicular_basis(axis)
    approaches = [np.cos(th) * u + np.sin(th) * v
                  for th in 2 * np.pi * (np.arange(settings.n_approach) + rng.uniform()) / settings.n_approach]
    down = np.array([0.0, 0.0, -1.0]) - axis * -axis[2]  # straight down, in the plane normal to the axis
    if np.linalg.norm(down) > 0.3:  # the axis is not near vertical: try the top-down approach first
        approaches.insert(0, down / np.linalg.norm(down))
    return [z for z in approaches if not z[2] > settings.max_approach_up]


def _hand_opening(pair_width: float, settings: PlannerSettings) -> float:
    """The pad gap the hand approaches with, m: fully open, or the pair's width plus the pre-shape margin."""
    opening = 2 * PAD_OPEN_HALF_M
    if settings.preshape_margin_m > 0:
        opening = min(opening, pair_width + 2 * settings.preshape_margin_m)
    return opening


def _above_table(centre: np.ndarray, R: np.ndarray, corners: np.ndarray, settings: PlannerSettings) -> bool:
    """Whether hand-frame ``corners`` (n, 3) of the hand at ``centre``, ``R`` clear the table."""
    return not (centre + corners @ R.T)[:, 2].min() < settings.table_z_m + settings.table_clearance_m


def _closure(mesh, cloud, centre, R, opening: float, settings: PlannerSettings):
    """Close the jaws of a hand at ``centre``, ``R`` approaching with ``opening``, if it is collision free.

    Returns (centre (3,), contacts (m, 3), inward normals (m, 3), width m) with the centre slid to
    centre the contacts on the pads, or None when the pads meet nothing, the hand or its approach
    hits the table or the ``cloud``, or the closed width is out of range.
    """
    # where the pads would meet the mesh if the hand were here
    closed = _close_jaws(mesh, centre, R, settings, half_open_m=opening / 2)
    if closed is None:
        return None
    if abs(closed[3]) > 0.001:  # contacts off the pad centre: slide the grasp over
        centre = centre + closed[3] * R[:, 0]
    width0 = closed[2]
    # table: every corner of the hand, on its way from the pre-grasp pose, above the table
    if not _above_table(centre, R, _box_corners(gripper_boxes(0.0, settings.pregrasp_m, opening)), settings):
        return None
    if _in_boxes((cloud - centre) @ R, gripper_boxes(settings.collision_margin_m, settings.pregrasp_m, opening)):
        return None
    # where the pads really meet the object: the linkage carries them forward
    closed = _close_jaws(mesh, centre, R, settings, pad_forward_m(width0), opening / 2)
    if closed is None:
        return None
    contacts, normals, width, _ = closed
    # the fingertips, carried forward by the linkage, must stay above the table
    if not _above_table(centre, R, _box_corners(gripper_boxes(0.0, 0.0, width)[-2:]), settings):
        return None
    if width > 2 * PAD_OPEN_HALF_M or width < settings.min_width_m:
        return None
    return centre, contacts, normals, width


def _grasp_along(mesh, cloud, mid, pair_width: float, axis, z, settings: PlannerSettings, centre_obj, radius):
    """The grasp of the pair at ``mid`` along approach ``z``: the first collision-free depth of
    ``settings.depths_m``. Returns (scored, grasp): ``scored`` whether a candidate was scored, ``grasp``
    None when none was or its quality is not positive."""
    R = np.column_stack([np.cross(axis, z), axis, z])
    opening = _hand_opening(pair_width, settings)  # the hand is pre-shaped (or fully open)
    for depth in settings.depths_m:
        found = _closure(mesh, cloud, mid + depth * z, R, opening, settings)
        if found is None:
            continue
        centre, contacts, normals, width = found
        q = epsilon_quality(contacts, normals, centre_obj, radius, settings.mu, settings.n_edges)
        return True, (Grasp(centre, R, width, q, contacts, normals, opening) if q > 0 else None)
    return False, None


def plan_grasps(mesh: trimesh.Trimesh, settings: PlannerSettings | None = None, seed: int = 0,
                name: str = "mesh") -> list[Grasp]:
    """Plan parallel-jaw grasps on ``mesh`` (world frame, metres), best first.

    Parameters
    ----------
    mesh : trimesh.Trimesh
        The (reconstructed) object, world frame, metres, table top at ``settings.table_z_m``.
    settings : PlannerSettings
    seed : int
        Seed of the surface sampling and the ray perturbations.
    name : str
        Used in error messages and logs.

    Returns
    -------
    list of Grasp
        At most ``settings.max_grasps`` collision-free grasps with positive quality, sorted by
        quality (descending).  Empty when none is found.
    """
    settings = settings or PlannerSettings()
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise ValueError(f"plan_grasps({name}): need a non-empty triangle mesh")
    rng = np.random.default_rng(seed)
    cloud = _collision_cloud(mesh, settings, rng)
    centre_obj = mesh.center_mass if mesh.is_watertight and mesh.volume > 0 else cloud.mean(axis=0)
    radius = characteristic_radius(mesh.vertices, centre_obj)

    p1, p2, axes = _antipodal_pairs(mesh, settings, rng)
    log.info("%s: %d antipodal pairs from %d points", name, len(p1), settings.n_points)
    grasps: list[Grasp] = []
    evaluated = 0
    for i in rng.permutation(len(p1)):
        if evaluated >= settings.max_evaluated:
            break
        a, b, axis = p1[i], p2[i], axes[i]
        mid, pair_width = 0.5 * (a + b), float(np.linalg.norm(b - a))
        for z in _approach_directions(axis, settings, rng):
            scored, grasp = _grasp_along(mesh, cloud, mid, pair_width, axis, z, settings, centre_obj, radius)
            evaluated += int(scored)
            if grasp is not None:
                grasps.append(grasp)
    grasps.sort(key=lambda g: -g.quality)
    log.info("%s: %d force-closure grasps among %d collision-free candidates", name, len(grasps), evaluated)
    return grasps[: settings.max_grasps]
