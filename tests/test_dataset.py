import json

import numpy as np
import pytest
import trimesh

from actvh.data import dataset as ds
from actvh.pipeline.config_check import ConfigError, check_config
from actvh.core.frame import NormFrame
from actvh.core.sample import sample_points, sample_surface


def _unmerged(mesh):
    """The same surface with every face carrying its own three vertices (as STL files do)."""
    v = mesh.vertices[mesh.faces].reshape(-1, 3)
    return trimesh.Trimesh(v, np.arange(len(v)).reshape(-1, 3), process=False)


def test_cleaning_merges_vertices_and_drops_stray_components(box_mesh):
    stray = trimesh.Trimesh([[1, 1, 1], [1.001, 1, 1], [1, 1.001, 1]], [[0, 1, 2]], process=False)
    raw = trimesh.util.concatenate([_unmerged(box_mesh), stray])
    assert not raw.is_watertight
    mesh, rep = ds.clean_mesh(raw, "box", min_component_faces=5)  # the 12-face box is the largest: kept
    assert rep.status == "ok" and rep.watertight and mesh.is_watertight
    assert rep.dropped_components == 1 and rep.dropped_faces == 1
    assert rep.bodies == 1 and rep.faces == 12
    assert mesh.volume == pytest.approx(0.10 * 0.06 * 0.04, rel=1e-9)


def test_cleaning_fixes_inverted_winding(box_mesh):
    inverted = box_mesh.copy()
    inverted.invert()
    mesh, rep = ds.clean_mesh(inverted, "box")
    assert rep.status == "ok" and mesh.volume > 0


def _sheet(n=8):
    """An open, wavy square sheet of 2 n^2 faces: a hole that hole filling cannot close."""
    u, v = np.meshgrid(np.linspace(0, 0.1, n + 1), np.linspace(0, 0.1, n + 1))
    verts = np.c_[u.ravel(), v.ravel(), 0.01 * np.sin(40 * u.ravel())]
    idx = np.arange((n + 1) ** 2).reshape(n + 1, n + 1)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel()
    return trimesh.Trimesh(verts, np.r_[np.c_[a, b, d], np.c_[a, d, c]])


def test_open_surface_is_excluded_with_reason():
    sheet = _sheet()
    _, rep = ds.clean_mesh(sheet, "leaky", min_component_faces=1)
    assert rep.status == "excluded"
    assert "not watertight" in rep.reason


def test_normalisation_round_trip(box_mesh):
    frame = NormFrame.from_mesh(box_mesh)
    norm = frame.to_norm(box_mesh.vertices)
    assert norm.min() == pytest.approx(-1.0) and norm.max() == pytest.approx(1.0)
    np.testing.assert_allclose(np.ptp(norm, axis=0).max(), 2.0)
    np.testing.assert_allclose(frame.to_metres(norm), box_mesh.vertices, atol=1e-6)
    # the same frame as a cloud of the mesh's vertices gets, and the same map as its matrix
    other = NormFrame.from_points(box_mesh.vertices)
    assert np.array_equal(other.centre_m, frame.centre_m) and other.scale == frame.scale
    T = frame.matrix()
    homog = np.c_[box_mesh.vertices, np.ones(len(box_mesh.vertices))] @ T.T
    np.testing.assert_allclose(homog[:, :3], norm, atol=1e-12)


def test_surface_samples_lie_on_mesh_with_outward_normals(sphere_mesh):
    pts, nrm = sample_surface(sphere_mesh, 2000, seed=1)
    assert pts.dtype == nrm.dtype == np.float64 and pts.shape == nrm.shape == (2000, 3)
    _, dist, _ = trimesh.proximity.closest_point(sphere_mesh, pts)
    assert dist.max() < 1e-6
    np.testing.assert_allclose(np.linalg.norm(nrm, axis=1), 1.0, atol=1e-5)
    outward = np.einsum("ij,ij->i", nrm, pts - sphere_mesh.center_mass)
    assert (outward > 0).all()
    again, _ = sample_surface(sphere_mesh, 2000, seed=1)
    np.testing.assert_array_equal(pts, again)
    # an int seed draws as trimesh's own seed does (the metrics' samples), a Generator as itself
    np.testing.assert_array_equal(pts, trimesh.sample.sample_surface(sphere_mesh, 2000, seed=1)[0])
    np.testing.assert_array_equal(pts, sample_surface(sphere_mesh, 2000, np.random.default_rng(1))[0])
    # the points alone (the Chamfer samples) are the same draws
    np.testing.assert_array_equal(pts, sample_points(sphere_mesh, 2000, seed=1))


def test_rotated_samples_stay_normalised_and_rotate(box_mesh):
    norm = box_mesh.copy()
    norm.apply_transform(NormFrame.from_mesh(box_mesh).matrix())
    labels = ["r0", "y90", "x90z90"]
    pts, nrm = ds.rotated_samples(norm, labels, 3000, seed=0)
    assert pts.shape == nrm.shape == (3, 3000, 3) and pts.dtype == nrm.dtype == np.float32
    for i, label in enumerate(labels):
        assert np.abs(pts[i]).max() <= 1.0 + 1e-5
        rotated = norm.copy()
        R = np.eye(4)
        R[:3, :3] = ds.rotation_matrix(label)
        rotated.apply_transform(R)
        _, dist, tri = trimesh.proximity.closest_point(rotated, pts[i])
        assert dist.max() < 1e-5
        # Normals agree with the rotated mesh's faces (away from edges, where the closest face is ambiguous).
        agree = np.einsum("ij,ij->i", rotated.face_normals[tri], nrm[i])
        assert np.median(agree) > 0.999
    # y90 of a box 0.10 x 0.06 x 0.04: its x extent (2) becomes the z extent.
    assert np.ptp(pts[1][:, 2]) == pytest.approx(2.0, abs=1e-3)


def test_families_and_runs():
    assert ds.family("065-h_cups") == ds.family("065-a_cups") == "065"
    assert ds.family("036_wood_block") == "036"
    assert ds.family("my_mug") == "my_mug"
    # the same object at another size or variant, numbered apart by YCB (actvh/data/families.py)
    assert ds.family("050_medium_clamp") == ds.family("051_large_clamp") == ds.family("052_extra_large_clamp")
    assert ds.family("043_phillips_screwdriver") == ds.family("044_flat_screwdriver")
    assert ds.family("040_large_marker") == ds.family("041_small_marker")
    # the same shape class is not a family: six different balls, two different boxes
    balls = ["053_mini_soccer_ball", "054_softball", "055_baseball", "056_tennis_ball", "057_racquetball",
             "058_golf_ball"]
    assert len({ds.family(b) for b in balls}) == 6
    assert ds.family("003_cracker_box") != ds.family("004_sugar_box")
    assert ds.split_run("021_bleach_cleanser@y90") == ("021_bleach_cleanser", "y90")
    assert ds.split_run("014_lemon") == ("014_lemon", "r0")
    with pytest.raises(ValueError):
        ds.split_run("014_lemon@y45")


def test_split_rules_catch_family_leakage_and_unknown_names():
    known = {"065-a_cups", "065-h_cups", "014_lemon", "013_apple"}
    assert ds.check_split(["013_apple"], ["065-h_cups", "014_lemon@y90"], known) == []
    problems = ds.check_split(["065-a_cups", "014_lemon", "999_nothing"], ["065-h_cups", "014_lemon"], known)
    text = "\n".join(problems)
    assert "train_objects: '065-a_cups' is of the family '065'" in text
    assert "train_objects: '014_lemon' is also a test object" in text
    assert "train_objects: unknown object '999_nothing'" in text


def test_split_rules_keep_validation_apart():
    known = {"013_apple", "014_lemon", "050_medium_clamp", "051_large_clamp", "052_extra_large_clamp",
             "065-a_cups", "065-h_cups", "024_bowl"}
    # the clamps: one family across three YCB numbers
    problems = ds.check_split(["051_large_clamp"], ["050_medium_clamp"], known)
    assert problems == ["train_objects: '051_large_clamp' is of the family '050-052_clamp' of test object "
                        "'050_medium_clamp'"]
    assert ds.check_split(["013_apple"], ["014_lemon"], known, ["024_bowl", "024_bowl@y180"]) == []
    text = "\n".join(ds.check_split(["024_bowl", "065-a_cups", "052_extra_large_clamp"], ["014_lemon"], known,
                                     ["024_bowl@y180", "065-h_cups", "051_large_clamp", "999_nothing"]))
    assert "train_objects: '024_bowl' is also a validation object" in text
    assert "train_objects: '065-a_cups' is of the family '065' of validation object '065-h_cups'" in text
    assert "train_objects: '052_extra_large_clamp' is of the family '050-052_clamp' of validation object" in text
    assert "validation_objects: unknown object '999_nothing'" in text
    text = "\n".join(ds.check_split(["013_apple"], ["065-h_cups", "014_lemon"], known,
                                     ["065-a_cups", "014_lemon@y90", "065-a_cups"]))
    assert "validation_objects: '065-a_cups' is of the family '065' of test object '065-h_cups'" in text
    assert "validation_objects: '014_lemon' is also a test object" in text
    assert "validation_objects: a run is listed twice" in text
    roles = {o: ds.split_of(o, ["013_apple"], ["050_medium_clamp"], ["065-h_cups"])
             for o in ("013_apple", "050_medium_clamp", "051_large_clamp", "065-h_cups", "065-a_cups", "014_lemon")}
    assert roles == {"013_apple": "train", "050_medium_clamp": "test", "051_large_clamp": "excluded-family",
                     "065-h_cups": "validation", "065-a_cups": "excluded-family", "014_lemon": "unused"}


def test_default_config_split_has_no_leakage(repo):
    import yaml

    cfg = yaml.safe_load((repo / "config" / "config.yaml").read_text())
    check_config(cfg)  # raises on any problem
    test_objs = {ds.split_run(r)[0] for r in cfg["test_objects"]}
    val_objs = {ds.split_run(r)[0] for r in cfg["validation_objects"]}
    held_out = {ds.family(o) for o in test_objs | val_objs}
    assert not any(ds.family(o) in held_out for o in cfg["train_objects"])
    assert not {ds.family(o) for o in val_objs} & {ds.family(o) for o in test_objs}
    assert len(cfg["train_objects"]) == 46 and len(cfg["test_objects"]) == 17
    assert len(val_objs) == 9 and len(cfg["validation_objects"]) == 11
    # every YCB object has a role: trained, tested, validated, or left out for its family's sake
    roles = {o: ds.split_of(o, cfg["train_objects"], cfg["test_objects"], cfg["validation_objects"])
             for o in ds.ycb_objects()}
    left_out = sorted(o for o, r in roles.items() if r == "excluded-family")
    assert "unused" not in roles.values()
    assert left_out == ["051_large_clamp", "052_extra_large_clamp"] + [f"065-{c}_cups" for c in "abcdefgij"]


def test_custom_object_errors_name_object_and_file(tmp_path, box_mesh):
    missing = tmp_path / "nothing.stl"
    with pytest.raises(ConfigError, match=r"custom_objects.mine: mesh file .*nothing.stl.* does not exist"):
        check_config({"custom_objects": {"mine": str(missing)}, "train_objects": ["mine"]})
    garbage = tmp_path / "garbage.stl"
    garbage.write_bytes(b"solid x\n this is not a mesh\n")
    with pytest.raises(ds.ObjectError, match=r"object 'junk'.*garbage.stl"):
        ds.load_object_mesh("junk", {"junk": str(garbage)})
    with pytest.raises(ConfigError, match="already a YCB object name"):
        check_config({"custom_objects": {"014_lemon": str(garbage)}})


def test_prepare_and_sample_custom_object(tmp_path, box_mesh):
    path = tmp_path / "box.stl"
    box_mesh.export(path)
    out = tmp_path / "box"
    rep = ds.prepare_object("box", out, {"box": str(path)})
    assert rep.status == "ok" and rep.source == "custom"
    info = ds.read_info(out)
    assert info["extent_x_m"] == pytest.approx(0.10)
    tr = json.loads((out / "transform.json").read_text())
    mesh_m = ds.load_clean_mesh(out)
    mesh_n = ds.load_clean_mesh(out, normalised=True)
    np.testing.assert_allclose(NormFrame(tr["centre_m"], tr["scale"]).to_metres(mesh_n.vertices),
                               mesh_m.vertices, atol=1e-6)
    ds.write_samples(out, ["r0", "z90"], 500, 0, out / "samples.npz")
    data = np.load(out / "samples.npz")
    assert data["points"].shape == (2, 500, 3) and data["points"].dtype == np.float32
    assert list(data["rotations"]) == ["r0", "z90"]


def test_excluded_object_cannot_be_sampled(tmp_path):
    path = tmp_path / "sheet.ply"
    _sheet().export(path)
    out = tmp_path / "sheet"
    rep = ds.prepare_object("sheet", out, {"sheet": str(path)}, min_component_faces=1)
    assert rep.status == "excluded"
    with pytest.raises(ds.ObjectError, match=r"object 'sheet' \(file .*sheet.ply.*\) was excluded"):
        ds.write_samples(out, ["r0"], 100, 0, out / "samples.npz")
    assert not (out / "samples.npz").exists()


def test_a_millimetre_mesh_is_excluded_with_a_scale_hint(tmp_path):
    """A 200 x 100 x 50 box in millimetres is watertight but not a real-size object: excluded, and
    the reason says to scale by 0.001; the same box in metres is ok."""
    trimesh.creation.box(extents=(200, 100, 50)).export(tmp_path / "box_mm.stl")
    trimesh.creation.box(extents=(0.2, 0.1, 0.05)).export(tmp_path / "box_m.stl")
    custom = {"box_mm": str(tmp_path / "box_mm.stl"), "box_m": str(tmp_path / "box_m.stl")}
    mm = ds.prepare_object("box_mm", tmp_path / "box_mm", custom)
    assert mm.status == "excluded" and mm.watertight
    assert "200 m" in mm.reason and "millimetres: scale the mesh by 0.001" in mm.reason
    assert ds.prepare_object("box_m", tmp_path / "box_m", custom).status == "ok"
    with pytest.raises(ds.ObjectError, match="millimetres"):
        ds.require_usable(tmp_path / "box_mm", use="test_objects")


def test_size_limits_allow_float32_rounding(tmp_path):
    """A 15 mm cube (the smallest size) stored in float32 reads back a little smaller: still ok;
    10 mm and 1.5 m are not."""
    trimesh.creation.box(extents=(0.015, 0.015, 0.015)).export(tmp_path / "cube.ply")
    cube = trimesh.load(tmp_path / "cube.ply", process=False)
    assert cube.extents.max() < 0.015  # the rounding this is about
    assert ds.size_problem(cube.extents) is None
    rep = ds.prepare_object("cube", tmp_path / "cube", {"cube": str(tmp_path / "cube.ply")}, min_component_faces=1)
    assert rep.status == "ok", rep.reason
    assert "less than the 15 mm" in ds.size_problem((0.01, 0.01, 0.01))
    big = ds.size_problem((3000, 200, 200))
    assert "more than the 0.8 m" in big and "scale" not in big  # neither mm (3 m) nor cm (30 m) would explain it


def test_manifest_names_each_objects_role(tmp_path):
    files = []
    for name in ("013_apple", "014_lemon", "016_pear", "065-a_cups", "065-h_cups"):
        f = tmp_path / f"{name}.json"
        f.write_text(json.dumps({"object": name, "status": "ok", "centre_m": [0, 0, 0]}))
        files.append(f)
    df = ds.write_manifest(files, ["013_apple"], ["014_lemon@y90"], tmp_path / "manifest.csv", ["065-h_cups"])
    assert dict(zip(df["object"], df["split"])) == {
        "013_apple": "train", "014_lemon": "test", "016_pear": "unused", "065-a_cups": "excluded-family",
        "065-h_cups": "validation"}
    assert "centre_m" not in df.columns and (tmp_path / "manifest.csv").is_file()
