"""The depth camera: clouds of a known box lie on its visible faces only."""

import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest
import trimesh

from actvh.sim import build_scene
from actvh.sim import camera as cam

BOX_EXTENTS = (0.08, 0.16, 0.20)


@pytest.fixture(scope="module")
def box_scene(sim_box_scene):
    """The 0.08 x 0.16 x 0.20 m box of conftest's ``sim_box_scene`` (:data:`BOX_EXTENTS`)."""
    assert tuple(sim_box_scene.object_mesh_world.extents.round(6)) == BOX_EXTENTS
    return sim_box_scene


def _face_normals_of_points(mesh, points):
    _, _, tri = trimesh.proximity.closest_point(mesh, points)
    return mesh.face_normals[tri]


def test_box_cloud_lies_on_visible_faces_only(box_scene):
    cloud = box_scene.capture(seed=0)
    mesh = box_scene.object_mesh_world
    pts = cloud.points_m
    assert len(pts) > 1000
    _, dist, _ = trimesh.proximity.closest_point(mesh, pts)
    assert dist.max() < 0.002  # noise off: every point within 2 mm of the mesh
    normals = _face_normals_of_points(mesh, pts)
    # the hidden faces (facing the robot -x, the bottom -z) get no point
    to_cam = cloud.camera_position_m - pts
    assert np.all(np.einsum("ij,ij->i", normals, to_cam) > 0)
    lo, hi = mesh.bounds
    assert not np.any(np.isclose(pts[:, 0], lo[0], atol=1e-4))  # back face (towards the robot)
    assert not np.any(np.isclose(pts[:, 2], lo[2], atol=1e-4))  # bottom
    # both visible faces are covered: the front (+x, towards the camera) and the top
    front = np.isclose(pts[:, 0], hi[0], atol=1e-4)
    top = np.isclose(pts[:, 2], hi[2], atol=1e-4)
    assert front.sum() > 300 and top.sum() > 50
    # the front face is covered edge to edge (3 mm voxels)
    fy, fz = pts[front, 1], pts[front, 2]
    assert fy.min() < lo[1] + 0.006 and fy.max() > hi[1] - 0.006
    assert fz.min() < lo[2] + 0.006 and fz.max() > hi[2] - 0.006
    # view direction: unit vector from the camera towards the object
    assert np.isclose(np.linalg.norm(cloud.view_direction), 1.0)
    assert np.dot(cloud.view_direction, mesh.bounds.mean(axis=0) - cloud.camera_position_m) > 0


def test_noise_is_seeded_and_realistic(tmp_path):
    box = trimesh.creation.box(extents=BOX_EXTENTS)
    scene = build_scene(box, "test_box", {"noise": {"enabled": True}}, cache_dir=tmp_path)
    a, b, c = scene.capture(seed=1), scene.capture(seed=1), scene.capture(seed=2)
    np.testing.assert_array_equal(a.points_m, b.points_m)
    assert a.points_m.shape != c.points_m.shape or not np.array_equal(a.points_m, c.points_m)
    _, dist, _ = trimesh.proximity.closest_point(scene.object_mesh_world, a.points_m)
    # D4xx at ~0.7 m: sigma about 2 mm; points off the surface, but within a few sigma
    assert 0.0005 < np.median(dist) < 0.004
    assert np.percentile(dist, 99) < 0.012


def test_intrinsics_and_projection_roundtrip():
    intr = cam.realsense_intrinsics(640, 480)
    assert intr.fx == pytest.approx(385.0) and intr.cx == 320 and intr.cy == 240
    assert intr.fovy_deg == pytest.approx(np.degrees(2 * np.arctan(240 / 385)))
    assert cam.realsense_intrinsics(1280, 720).fx == pytest.approx(770.0)
    R = cam.look_at_rotation([1.0, 0.2, 0.5], [0.0, 0.0, 0.1])
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
    u = np.array([0.0, 100.0, 639.0])
    v = np.array([0.0, 300.0, 479.0])
    z = np.array([0.5, 0.8, 1.2])
    pts = cam.backproject(intr, [1.0, 0.2, 0.5], R, u, v, z)
    uu, vv, zz = cam.project(intr, np.array([1.0, 0.2, 0.5]), R, pts)
    np.testing.assert_allclose(uu, u + 0.5, atol=1e-9)
    np.testing.assert_allclose(vv, v + 0.5, atol=1e-9)
    np.testing.assert_allclose(zz, z, atol=1e-12)
    with pytest.raises(ValueError, match="sim.camera"):
        cam.realsense_intrinsics(4, 4)


def test_voxel_downsample_keeps_measured_points_and_outliers_go(rng):
    pts = rng.uniform(0, 0.1, size=(5000, 3))
    down = cam.voxel_downsample(pts, 0.01)
    assert len(down) <= 1000 and len(down) > 900
    # every kept point is one of the input points
    assert np.all(np.isin(down.view([("", float)] * 3), pts.view([("", float)] * 3)))
    plane = np.c_[rng.uniform(0, 0.1, (2000, 2)), np.zeros(2000)]
    with_outliers = np.vstack([plane, [[0.05, 0.05, 0.2], [0.5, 0.5, 0.5]]])
    kept = cam.remove_statistical_outliers(with_outliers, 20, 2.0)
    assert len(kept) >= 1900 and np.all(kept[:, 2] < 0.01)


def test_egl_renderer_agrees_with_raycast(tmp_path):
    """render: egl gives the same cloud as the ray caster (run in a child with MUJOCO_GL=egl)."""
    code = textwrap.dedent(f"""
        import numpy as np, trimesh
        from actvh.sim import build_scene
        box = trimesh.creation.box(extents={BOX_EXTENTS})
        s = build_scene(box, "b", {{"camera": {{"render": "egl"}}}}, cache_dir={str(tmp_path)!r})
        c = s.capture()
        _, d, _ = trimesh.proximity.closest_point(s.object_mesh_world, c.points_m)
        print(len(c.points_m), d.max())
    """)
    env = {**os.environ, "MUJOCO_GL": "egl"}
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120)
    if proc.returncode != 0 and ("EGL" in proc.stderr or "gl" in proc.stderr.lower()):
        pytest.skip(f"EGL is not available here: {proc.stderr.strip().splitlines()[-1]}")
    assert proc.returncode == 0, proc.stderr
    n, dmax = proc.stdout.split()
    box = trimesh.creation.box(extents=BOX_EXTENTS)
    ray_n = len(build_scene(box, "b", {}, cache_dir=tmp_path).capture().points_m)
    assert abs(int(n) - ray_n) < 0.1 * ray_n
    assert float(dmax) < 0.004  # float32 depth buffer: a little coarser than the rays


def test_the_depth_noise_has_the_d4xx_formula_s_spread():
    """add_depth_noise: sigma_z = z^2 * subpixel / (focal * baseline) at each depth, unbiased; quantised to the
    depth unit; dropout and grazing incidence drop the stated shares."""
    intr = cam.realsense_intrinsics(640, 480)
    params = {"subpixel_px": 0.08, "baseline_m": 0.05, "depth_unit_m": 0.0, "grazing_cos": 0.0, "dropout": 0.0}
    rng = np.random.default_rng(0)
    for z in (0.5, 1.0):
        depth = np.full(200_000, z)
        noisy, keep = cam.add_depth_noise(depth, np.ones_like(depth), intr, params, rng)
        sigma = z ** 2 * 0.08 / (intr.fx * 0.05)
        assert keep.all()
        assert abs(np.std(noisy - z) / sigma - 1) < 0.01
        assert abs(np.mean(noisy - z)) < 4 * sigma / np.sqrt(len(depth))
    depth = np.full(100_000, 0.7)
    cos = np.where(np.arange(len(depth)) % 4 == 0, 0.05, 0.9)  # a quarter at grazing incidence
    noisy, keep = cam.add_depth_noise(depth, cos, intr, {**params, "depth_unit_m": 0.001, "grazing_cos": 0.1,
                                                         "dropout": 0.1}, rng)
    assert np.allclose(noisy / 0.001, np.round(noisy / 0.001))
    assert not keep[cos < 0.1].any()
    assert abs(keep[cos >= 0.1].mean() - 0.9) < 0.005


def test_flying_pixels_mix_the_depths_at_an_edge_only():
    depth = np.full((20, 30), 0.5)
    depth[:, 15:] = 1.0  # a step at column 15
    depth[0, :] = np.inf  # no return: no neighbour, and stays without one
    rng = np.random.default_rng(0)
    out = cam.flying_pixels(depth, 1.0, 0.02, rng)
    changed = out != depth
    assert changed[1:, 14].all() and changed[1:, 15].all() and changed.sum() == 2 * 19
    assert np.all((out[1:, 14] >= 0.5) & (out[1:, 14] <= 1.0)) and np.all((out[1:, 15] >= 0.5) & (out[1:, 15] <= 1.0))
    assert np.isinf(out[0]).all()
    assert np.array_equal(cam.flying_pixels(depth, 0.0, 0.02, rng), depth)
    assert np.array_equal(cam.flying_pixels(depth, 1.0, 0.6, rng), depth)  # no jump that large
    half = cam.flying_pixels(depth, 0.5, 0.02, np.random.default_rng(1))
    assert 0 < (half != depth).sum() < 2 * 19


def test_segmentation_errors_lose_thin_parts_and_leak_next_to_the_object():
    mask = np.zeros((40, 60), bool)
    mask[5:25, 5:25] = True  # a thick part
    mask[14:16, 25:55] = True  # a handle two pixels wide
    valid = np.ones_like(mask)
    valid[:, 0:3] = False  # no return there
    rng = np.random.default_rng(0)
    opened = cam.segmentation_mask(mask, valid, 0, 0.5, 2, rng)
    assert not opened[14:16, 30:55].any() and opened[10:20, 10:20].all() and not (opened & ~mask).any()
    leaked = cam.segmentation_mask(mask, valid, 3, 1.0, 0, rng)
    ring = leaked & ~mask
    assert ring.any() and (leaked & mask).sum() == mask.sum()
    assert not ring[:, 0:3].any() and not ring[30:].any()  # only where a ray returned, within 3 px
    half = cam.segmentation_mask(mask, valid, 3, 0.5, 0, np.random.default_rng(1))
    assert 0.4 < (half & ~mask).sum() / ring.sum() < 0.6
    assert np.array_equal(cam.segmentation_mask(mask, valid, 0, 1.0, 0, rng), mask)


def test_a_leaking_segmentation_and_flying_pixels_reach_the_cloud(box_scene, tmp_path):
    """The box scene with the segmentation leaking 3 px: table points (z about 0, outside the box) join the
    cloud; with flying pixels on every edge pixel, points float off the box; the same seed, the same cloud."""
    box = box_scene.object_mesh_world
    leak = build_scene(trimesh.creation.box(extents=BOX_EXTENTS), "test_box",
                       {"segmentation": {"leak_px": 3, "leak_probability": 1.0}}, cache_dir=tmp_path)
    a, b = leak.capture(seed=0), leak.capture(seed=0)
    np.testing.assert_array_equal(a.points_m, b.points_m)
    exact = box_scene.capture(seed=0)
    assert a.raw_points > exact.raw_points
    _, dist, _ = trimesh.proximity.closest_point(box, a.points_m)
    table = (np.abs(a.points_m[:, 2]) < 0.003) & (dist > 0.005)
    assert table.sum() > 10
    fly = build_scene(trimesh.creation.box(extents=BOX_EXTENTS), "test_box",
                      {"noise": {"enabled": True, "flying_pixels": 1.0, "dropout": 0.0},
                       "cloud": {"outlier_neighbours": 0}}, cache_dir=tmp_path)
    plain = build_scene(trimesh.creation.box(extents=BOX_EXTENTS), "test_box",
                        {"noise": {"enabled": True, "dropout": 0.0}, "cloud": {"outlier_neighbours": 0}},
                        cache_dir=tmp_path)
    far = [np.mean(trimesh.proximity.closest_point(box, s.capture(seed=0).points_m)[1] > 0.01) for s in (fly, plain)]
    assert far[0] > far[1] + 0.01


def test_the_table_crop_drops_the_leaked_table_points(tmp_path):
    """sim.cloud.table_crop_m: the leaking segmentation's table points (z about 0, off the box) are gone from
    the cloud, and the box's own points above the crop stay."""
    box = trimesh.creation.box(extents=BOX_EXTENTS)
    cfg = {"segmentation": {"leak_px": 3, "leak_probability": 1.0}}
    leak = build_scene(box, "test_box", cfg, cache_dir=tmp_path)
    cropped = build_scene(box, "test_box", {**cfg, "cloud": {"table_crop_m": 0.005}}, cache_dir=tmp_path)
    a, c = leak.capture(seed=0).points_m, cropped.capture(seed=0).points_m
    def table(p):
        return (p[:, 2] < 0.003) & (trimesh.proximity.closest_point(leak.object_mesh_world, p)[1] > 0.005)

    assert table(a).sum() > 10 and table(c).sum() == 0 and c[:, 2].min() >= 0.005
    assert (c[:, 2] > 0.02).sum() >= 0.95 * (a[:, 2] > 0.02).sum()
