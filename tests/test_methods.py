"""Tests of actvh.methods: the registry, the six methods, the episode evaluation and the workflow rule."""

import json
import shutil
import textwrap
from pathlib import Path

import numpy as np
import open3d as o3d
import pandas as pd
import pytest

from workflow_utils import run_snakemake
import trimesh

from actvh import methods as R
from actvh.methods import MethodError, available_methods, check_mesh, evaluate_episode, get_method

REPO = Path(__file__).resolve().parents[1]
BOX_EXTENTS = (0.08, 0.05, 0.12)
BOX_CENTRE = np.array([0.45, 0.0, 0.06])


def true_box() -> trimesh.Trimesh:
    b = trimesh.creation.box(extents=BOX_EXTENTS)
    b.apply_translation(BOX_CENTRE)
    return b


def partial_cloud(n=3000, seed=0):
    """The camera side of the box (x < centre + 1 cm) with outward normals and 0.5 mm noise."""
    box = true_box()
    pts, fi = trimesh.sample.sample_surface(box, 3 * n, seed=seed)
    nrm = box.face_normals[fi]
    keep = (pts[:, 0] < BOX_CENTRE[0] + 0.01) & (pts[:, 2] > 0.002)
    pts, nrm = pts[keep][:n], nrm[keep][:n]
    pts = pts + np.random.default_rng(seed).normal(0, 5e-4, pts.shape)
    return pts, nrm


def touch_disc(centre, normal, n=60, radius=0.006):
    """Points of a touch on a face: a disc around ``centre`` in the plane normal to ``normal``."""
    normal = np.asarray(normal, float)
    u = np.cross(normal, [0, 0, 1.0] if abs(normal[2]) < 0.9 else [1.0, 0, 0])
    u /= np.linalg.norm(u)
    v = np.cross(normal, u)
    r = radius * np.sqrt(np.linspace(0, 1, n))
    t = np.linspace(0, 20 * np.pi, n)
    pts = np.asarray(centre) + r[:, None] * (np.cos(t)[:, None] * u + np.sin(t)[:, None] * v)
    return pts, np.tile(normal, (n, 1))


def write_cloud(path, pts, nrm):
    pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(pts))
    pcd.normals = o3d.utility.Vector3dVector(nrm)
    o3d.io.write_point_cloud(str(path), pcd)


def make_episode(folder: Path, touches: int = 2, igr_fail_k=(1,), seed=0) -> Path:
    """A synthetic episode folder in the layout of docs/architecture.md ("episodes"): every file an
    episode writes (actvh.data.episode_files), so that the workflow's rules find all their inputs."""
    from actvh.episode.run import CSV_COLUMNS, TIMING_COLUMNS
    from actvh.shape.free_space import FreePaths

    folder.mkdir(parents=True, exist_ok=True)
    box = true_box()
    box.export(folder / "object_world.ply")
    pts, nrm = partial_cloud(seed=seed)
    mask = np.zeros(len(pts), bool)
    far = [(BOX_CENTRE + [BOX_EXTENTS[0] / 2, dy, dz], [1.0, 0, 0])
           for dy, dz in [(0.0, 0.0), (0.015, 0.03), (-0.015, -0.03), (0.0, 0.04), (0.01, -0.04)]]
    touch_rows, timing_rows = [], []
    for k in range(touches + 1):
        if k > 0:
            centre, normal = far[(k - 1) % len(far)]
            p, n = touch_disc(centre, normal)
            pts, nrm = np.vstack([pts, p]), np.vstack([nrm, n])
            mask = np.concatenate([mask, np.ones(len(p), bool)])
            touch_rows.append({"k": k - 1, "attempt": 0, "target_x_m": centre[0], "target_y_m": centre[1],
                               "target_z_m": centre[2], "outcome": "contact", "added": True})
            timing_rows.append({"k": k - 1, "attempt": 0})
        write_cloud(folder / f"cloud_k{k}.ply", pts, nrm)
        np.save(folder / f"touch_points_k{k}.npy", mask)
        if k in igr_fail_k:
            (folder / f"igr_k{k}.failed.json").write_text(json.dumps({"reason": "no zero crossing"}))
        else:
            igr = trimesh.creation.box(extents=np.array(BOX_EXTENTS) * (1.1 - 0.03 * k))
            igr.apply_translation(BOX_CENTRE)
            igr.export(folder / f"igr_k{k}.ply")
        res = 8
        np.savez_compressed(folder / f"uncertainty_k{k}.npz", variance=np.zeros((res,) * 3, np.float32),
                            occupied=np.zeros((res,) * 3, bool), centre_m=BOX_CENTRE, scale=2 / max(BOX_EXTENTS),
                            bounds=1.2, n_samples=0)
    pd.DataFrame(touch_rows, columns=CSV_COLUMNS).to_csv(folder / "touches.csv", index=False)
    pd.DataFrame(timing_rows, columns=TIMING_COLUMNS).fillna(0.0).to_csv(folder / "timings.csv", index=False)
    FreePaths(0.01).save(folder / "free_space.npz")  # no free paths recorded
    (folder / "episode.json").write_text(json.dumps({"policy": "actvh", "touches": touches, "status": "ok"}))
    return folder


def test_make_episode_writes_every_file_an_episode_declares(tmp_path):
    """The fabricated episodes of these tests (and of test_figures) hold every file the workflow
    declares for an episode, so the rules that read episodes find all their inputs."""
    from actvh.data.episode_files import PATTERNS, declared_files

    folder = make_episode(tmp_path / "ep", touches=2)
    names = declared_files(2)
    expected = {n for v in names.values() for n in (v if isinstance(v, list) else [v])}
    assert expected <= {p.name for p in folder.iterdir()}
    assert all(any(p.match(g) for g in PATTERNS) for p in folder.iterdir())


@pytest.fixture(scope="module")
def cloud():
    return partial_cloud()


def test_registry_lists_the_six_methods():
    assert set(available_methods()) >= {"igr", "bpa", "poisson", "hull", "alpha", "gpis"}
    assert not any(n.startswith("_") for n in available_methods())


def test_get_method_merges_defaults_and_checks_names():
    m = get_method("bpa", {"max_points": 500})
    assert m.params == {"radius_factor": 3.0, "radii": [1.0, 2.0], "max_points": 500}
    assert get_method("alpha").params["alpha"] == 1.0
    with pytest.raises(MethodError, match="unknown method 'nope'.*available"):
        get_method("nope")
    with pytest.raises(MethodError, match=r"method_params.bpa"):
        get_method("bpa", {"radius": 2})
    alias = get_method("alpha_3cm", {"module": "alpha", "alpha": 0.03})
    assert alias.name == "alpha_3cm" and alias.module.__name__ == "actvh.methods.alpha"
    assert alias.params == {"alpha": 0.03}


@pytest.mark.parametrize("name,params", [
    ("bpa", {}), ("poisson", {}), ("hull", {}), ("alpha", {}), ("alpha", {"alpha": 0.03}),
    ("gpis", {"max_points": 150, "resolution": 40}),
])
def test_builtin_methods_reconstruct_the_box(cloud, name, params):
    pts, nrm = cloud
    mesh = get_method(name, params)(pts, nrm, {"seed": 0, "k": 0})
    assert check_mesh(mesh) is None
    lo, hi = pts.min(0), pts.max(0)
    # the visible side is reproduced: every cloud point is near the mesh
    _, d, _ = trimesh.proximity.closest_point(mesh, pts[::10])
    assert np.median(d) < 0.004, f"{name}: median distance {np.median(d):.4f} m"
    if name in ("bpa", "poisson"):  # surface-only methods stay on the cloud's bounding box
        assert np.all(mesh.vertices >= lo - 0.01) and np.all(mesh.vertices <= hi + 0.01)


def test_hull_equals_qhull_volume(cloud):
    from scipy.spatial import ConvexHull

    pts, nrm = cloud
    mesh = get_method("hull")(pts, nrm)
    assert mesh.is_watertight
    assert mesh.volume == pytest.approx(ConvexHull(pts).volume, rel=1e-9)


def test_alpha_one_metre_is_the_hull(cloud):
    pts, nrm = cloud
    a = get_method("alpha")(pts, nrm)
    h = get_method("hull")(pts, nrm)
    assert abs(a.volume) == pytest.approx(h.volume, rel=0.02)


def test_methods_fail_cleanly_on_tiny_clouds():
    pts = np.zeros((2, 3))
    nrm = np.tile([0, 0, 1.0], (2, 1))
    for name in ["bpa", "poisson", "hull", "alpha"]:
        with pytest.raises(R.MethodFailed):
            get_method(name)(pts, nrm)
    with pytest.raises(R.MethodFailed, match="at least 4"):
        get_method("gpis")(pts, nrm, {"seed": 0})


def test_check_mesh_reasons():
    assert "empty" in check_mesh(trimesh.Trimesh())
    tiny = trimesh.creation.box(extents=(1e-5, 1e-5, 1e-5))
    assert "smaller" in check_mesh(tiny)
    assert "not a trimesh" in check_mesh(None)
    assert check_mesh(true_box()) is None


def test_evaluate_episode_igr_records_failures(tmp_path):
    ep = make_episode(tmp_path / "episodes/actvh/box/0", touches=2, igr_fail_k=(1,))
    out = tmp_path / "rec/igr"
    ids = {"policy": "actvh", "run": "box", "object": "box", "rotation": "r0", "rep": "0"}
    table = evaluate_episode(ep, get_method("igr"), out, {"chamfer_samples": 5000}, ids)
    assert list(table.touches) == [0, 1, 2]
    assert list(table.status) == ["ok", "failed", "ok"]
    assert "no zero crossing" in table.reason[1]
    assert np.isnan(table.chamfer_mm[1]) and np.isnan(table.jaccard[1])
    assert (out / "k1.failed.json").exists() and not (out / "k1.ply").exists()
    assert (out / "k0.ply").exists() and (out / "k2.ply").exists()
    # the IGR stand-in is the true box scaled by 1.1 and 1.04: k=2 must score better
    assert table.jaccard[2] > table.jaccard[0] and table.chamfer_mm[2] < table.chamfer_mm[0]
    assert table.jaccard[0] == pytest.approx(1 / 1.1 ** 3, abs=0.05)
    on_disk = pd.read_csv(out / "metrics.csv")
    assert list(on_disk.columns) == R.COLUMNS and len(on_disk) == 3
    assert set(on_disk.policy) == {"actvh"}


def test_one_job_evaluates_every_method_like_separate_jobs(tmp_path, monkeypatch):
    """evaluate_episode_methods (the workflow's one job per episode) gives each method the same
    table and files as evaluating it alone, a crashing method included, and one shared truth."""
    monkeypatch.syspath_prepend(str(tmp_path))
    pkg = _degenerate_module(tmp_path)
    ep = make_episode(tmp_path / "episodes/actvh/box/0", touches=2, igr_fail_k=(1,))
    ids = {"policy": "actvh", "run": "box", "object": "box", "rotation": "r0", "rep": "0"}
    methods = [get_method("hull"), get_method("igr"), get_method("crash", packages=[pkg])]
    params = {"chamfer_samples": 3000}
    loads = []
    real_load = R._episode.load_mesh
    monkeypatch.setattr(R._episode, "load_mesh", lambda path: loads.append(path) or real_load(path))
    batch = R.evaluate_episode_methods(ep, methods, tmp_path / "batch", params, ids)
    assert len(loads) == 1  # the true mesh is read once for all methods
    assert list(batch.method) == ["hull"] * 3 + ["igr"] * 3 + ["crash"] * 3
    for m in methods:
        alone = evaluate_episode(ep, m, tmp_path / "alone" / m.name, params, ids)
        on_disk = pd.read_csv(tmp_path / "batch" / m.name / "metrics.csv")
        assert list(on_disk.status) == list(alone.status)
        np.testing.assert_allclose(on_disk.chamfer_mm, alone.chamfer_mm, equal_nan=True)
        np.testing.assert_allclose(on_disk.jaccard, alone.jaccard, equal_nan=True)
    assert (tmp_path / "batch/igr/k1.failed.json").exists() and (tmp_path / "batch/hull/k2.ply").exists()
    assert batch[batch.method == "crash"].status.eq("failed").all()


def _degenerate_module(tmp_path, name="flatpkg"):
    pkg = tmp_path / name
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "flat.py").write_text(textwrap.dedent("""
        import trimesh
        DEFAULTS = {}
        def reconstruct(points_m, normals_m, params):
            return trimesh.Trimesh()
    """))
    (pkg / "crash.py").write_text(textwrap.dedent("""
        def reconstruct(points_m, normals_m, params):
            raise ZeroDivisionError("boom")
    """))
    return name


def test_degenerate_and_crashing_methods_keep_their_rows(tmp_path, monkeypatch):
    monkeypatch.syspath_prepend(str(tmp_path))
    pkg = _degenerate_module(tmp_path)
    assert {"flat", "crash"} <= set(available_methods([pkg]))
    ep = make_episode(tmp_path / "ep", touches=1)
    flat = evaluate_episode(ep, get_method("flat", packages=[pkg]), tmp_path / "flat", {"chamfer_samples": 2000})
    assert list(flat.status) == ["degenerate", "degenerate"] and "empty" in flat.reason[0]
    assert (tmp_path / "flat/k0.failed.json").exists()
    crash = evaluate_episode(ep, get_method("crash", packages=[pkg]), tmp_path / "crash", {"chamfer_samples": 2000})
    assert list(crash.status) == ["failed", "failed"] and "ZeroDivisionError: boom" in crash.reason[0]
    both = R.collect_metrics([tmp_path / "flat/metrics.csv", tmp_path / "crash/metrics.csv"])
    assert len(both) == 4 and both.chamfer_mm.isna().all()


@pytest.mark.slow
def test_workflow_runs_a_user_method(tmp_path):
    """One new module and one config line: the rule scores it, the aggregate table has its rows."""
    work = tmp_path / "work"
    for policy in ["actvh", "random"]:
        make_episode(work / f"results/episodes/{policy}/box/0", touches=5, igr_fail_k=())  # config touches
    pkg = work / "mybaselines"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "sphere_fit.py").write_text(textwrap.dedent("""
        import numpy as np, trimesh
        DEFAULTS = {"scale": 1.0}
        def reconstruct(points_m, normals_m, params):
            c = points_m.mean(0)
            r = params["scale"] * np.linalg.norm(points_m - c, axis=1).mean()
            return trimesh.creation.icosphere(3, radius=r).apply_translation(c)
    """))
    config = {
        "test_objects": ["box"],
        "methods": ["igr", "hull", "sphere_fit"],  # igr is required (Fig. 7 and the grasps use it)
        "method_packages": ["mybaselines"],
        "method_params": {"sphere_fit": {"scale": 0.9}},
        "metrics": {"chamfer_samples": 2000},
        "policies": ["actvh", "random"],
        "repetitions": 1,
        "igr": {"pretrained": "models/igr_default/model.pt"},  # no training objects: the shipped model
    }
    trimesh.creation.box(extents=(0.1, 0.06, 0.04)).export(work / "box.stl")
    config["custom_objects"] = {"box": "box.stl"}
    # The real workflow; the episodes are given, so only the evaluation rules may run.
    res = run_snakemake(work, config, "--allowed-rules", "reconstruct_episode", "metrics_table",
                        "--", "results/metrics.csv", timeout=600)
    assert res.returncode == 0, res.stderr[-3000:]
    table = pd.read_csv(work / "results/metrics.csv")
    assert len(table) == 2 * 3 * 6  # policies x methods x k
    assert set(table.method) == {"igr", "hull", "sphere_fit"} and (table.status == "ok").all()
    assert (work / "results/reconstructions/random/box/0/sphere_fit/k1.ply").exists()
    # one job per episode runs both methods: one benchmark and one log per episode
    assert (work / "results/benchmarks/reconstructions/actvh/box/0.tsv").exists()
    assert not (work / "results/benchmarks/reconstructions/actvh/box/0/hull.tsv").exists()
    episode_log = (work / "results/logs/reconstructions/actvh/box/0.log").read_text()
    assert "sphere_fit k=5: ok" in episode_log and "hull k=5: ok" in episode_log


def test_check_method_config_names_the_culprit():
    ms = R.check_method_config(["hull", "alpha_3cm"], {"alpha_3cm": {"module": "alpha", "alpha": 0.03}})
    assert [m.name for m in ms] == ["hull", "alpha_3cm"]
    with pytest.raises(MethodError, match="unknown method 'bogus'"):
        R.check_method_config(["hull", "bogus"])
    with pytest.raises(MethodError, match="twice"):
        R.check_method_config(["hull", "hull"])
    with pytest.raises(MethodError, match="method_params.gpis"):
        R.check_method_config(["gpis"], {"gpis": {"kernel": "rbf"}})


def test_a_repeated_cloud_reuses_the_result_of_a_cloud_only_method(tmp_path, monkeypatch):
    """A step without contact leaves cloud k equal to cloud k-1: a cloud-only method is not run
    again and its row and mesh equal what running it would give; other methods run as before."""
    ep = make_episode(tmp_path / "episodes/actvh/box/0", touches=2, igr_fail_k=())
    shutil.copyfile(ep / "cloud_k1.ply", ep / "cloud_k2.ply")  # touch 2 made no contact
    params = {"chamfer_samples": 3000}
    hull, igr = get_method("hull"), get_method("igr")
    assert hull.cloud_only and not igr.cloud_only
    assert get_method("gpis").cloud_only and not get_method("gpis", {"subsample": "random"}).cloud_only
    calls = []
    real = hull.module.reconstruct
    monkeypatch.setattr(hull.module, "reconstruct", lambda *a: calls.append(1) or real(*a))
    table = evaluate_episode(ep, hull, tmp_path / "hull", params)
    assert len(calls) == 2  # k = 0 and 1; k = 2 reused
    k1, k2 = table.iloc[1], table.iloc[2]
    assert k2.chamfer_mm == k1.chamfer_mm and k2.jaccard == k1.jaccard and k2.status == "ok"
    assert "repeated" in k2.reason and k2.seconds == 0.0
    assert (tmp_path / "hull/k2.ply").read_bytes() == (tmp_path / "hull/k1.ply").read_bytes()
    monkeypatch.setattr(hull.module, "CLOUD_ONLY", False)
    fresh = evaluate_episode(ep, hull, tmp_path / "fresh", params)
    assert len(calls) == 5
    assert fresh.iloc[2].chamfer_mm == pytest.approx(k2.chamfer_mm, abs=1e-9)
    assert fresh.iloc[2].jaccard == pytest.approx(k2.jaccard, abs=1e-12)
    igr_table = evaluate_episode(ep, igr, tmp_path / "igr", params)
    assert igr_table.iloc[2].reason == ""  # the igr mesh of k = 2 is its own


def test_an_added_or_changed_method_costs_only_its_own_work(tmp_path, monkeypatch):
    """A second evaluation of the same episode keeps each method whose episode files, parameters
    and code are unchanged (its metrics.csv restored byte for byte after Snakemake removed it) and
    runs only the added method and the one whose parameters changed."""
    ep = make_episode(tmp_path / "episodes/actvh/box/0", touches=2, igr_fail_k=())
    ids = {"policy": "actvh", "run": "box", "object": "box", "rotation": "r0", "rep": "0"}
    params = {"chamfer_samples": 2000}
    out = tmp_path / "rec"
    calls = []
    for name in ("hull", "alpha"):
        module = get_method(name).module
        real = module.reconstruct
        monkeypatch.setattr(module, "reconstruct", lambda *a, _r=real, _n=name: calls.append(_n) or _r(*a))
    R.evaluate_episode_methods(ep, [get_method("hull"), get_method("igr")], out, params, ids)
    assert calls == ["hull"] * 3
    first = (out / "hull/metrics.csv").read_bytes()
    (out / "hull/metrics.csv").unlink()  # what Snakemake does to a job's outputs before it runs
    (out / "igr/metrics.csv").unlink()
    calls.clear()
    loads = []
    real_load = R._episode.load_mesh
    monkeypatch.setattr(R._episode, "load_mesh", lambda path: loads.append(path) or real_load(path))
    R.evaluate_episode_methods(ep, [get_method("hull"), get_method("igr")], out, params, ids)
    assert calls == [] and loads == []  # nothing ran, the true mesh was not even read
    assert (out / "hull/metrics.csv").read_bytes() == first
    # a method added, and one whose parameters changed: only those run
    table = R.evaluate_episode_methods(ep, [get_method("hull"), get_method("igr"),
                                            get_method("alpha", {"alpha": 0.05})],
                                       out, params, ids)
    assert calls == ["alpha"] * 3 and list(table.method) == ["hull"] * 3 + ["igr"] * 3 + ["alpha"] * 3
    calls.clear()
    R.evaluate_episode_methods(ep, [get_method("hull"), get_method("igr"), get_method("alpha", {"alpha": 0.04})],
                               out, params, ids)
    assert calls == ["alpha"] * 3
    # a changed episode file, or a changed metric setting, runs the method again
    calls.clear()
    write_cloud(ep / "cloud_k2.ply", *partial_cloud(seed=3))
    R.evaluate_episode_methods(ep, [get_method("hull")], out, params, ids)
    assert calls == ["hull"] * 3
    calls.clear()
    R.evaluate_episode_methods(ep, [get_method("hull")], out, {"chamfer_samples": 2500}, ids)
    assert calls == ["hull"] * 3
    # a kept result whose mesh file went missing is not trusted
    calls.clear()
    (out / "hull/k1.ply").unlink()
    R.evaluate_episode_methods(ep, [get_method("hull")], out, {"chamfer_samples": 2500}, ids)
    assert calls == ["hull"] * 3 and (out / "hull/k1.ply").exists()


def test_a_shorter_episode_leaves_no_stale_meshes(tmp_path):
    ep = make_episode(tmp_path / "ep", touches=2, igr_fail_k=())
    out = tmp_path / "hull"
    evaluate_episode(ep, get_method("hull"), out, {"chamfer_samples": 2000})
    assert (out / "k2.ply").exists()
    (ep / "cloud_k2.ply").unlink()
    evaluate_episode(ep, get_method("hull"), out, {"chamfer_samples": 2000})
    assert not (out / "k2.ply").exists() and (out / "k1.ply").exists()


def test_the_reconstruction_folder_of_an_episode_folder():
    from pathlib import Path

    from actvh.data.episode_files import reconstruction_dir

    assert reconstruction_dir("results/episodes/actvh/021_bleach_cleanser@y90/2") == \
        Path("results/reconstructions/actvh/021_bleach_cleanser@y90/2")
    assert reconstruction_dir(Path("/x/results/episodes/random/box/0")) == \
        Path("/x/results/reconstructions/random/box/0")
    with pytest.raises(ValueError, match="not an episode folder"):
        reconstruction_dir("results/other/actvh/box/0")


def test_the_fingerprint_of_an_episode_ignores_its_times(tmp_path):
    """A rerun whose clouds are the same but whose timings differ keeps every method's results."""
    import json

    from actvh.methods._episode import episode_digest

    ep = make_episode(tmp_path / "ep", touches=1, igr_fail_k=())
    rec = json.loads((ep / "episode.json").read_text()) if (ep / "episode.json").exists() else {}
    rec.update({"run": "box", "seconds": 1.0, "bf16": {"fast": False, "why": "x", "matmul_fp32_s": 0.0013},
                "steps": [{"k": 0, "seconds_completion": 2.0, "cpu_seconds_policy": 0.1}]})
    (ep / "episode.json").write_text(json.dumps(rec))
    (ep / "timings.csv").write_text("k,seconds_completion\n0,2.0\n")
    before = episode_digest(ep)
    rec.update({"seconds": 9.0, "bf16": {"fast": False, "why": "x", "matmul_fp32_s": 0.0021},
                "steps": [{"k": 0, "seconds_completion": 7.0, "cpu_seconds_policy": 0.3}]})
    (ep / "episode.json").write_text(json.dumps(rec))
    (ep / "timings.csv").write_text("k,seconds_completion\n0,7.0\n")
    assert episode_digest(ep) == before and "timings.csv" not in before
    rec["run"] = "other"  # anything else in episode.json still counts
    (ep / "episode.json").write_text(json.dumps(rec))
    assert episode_digest(ep)["episode.json"] != before["episode.json"]


def test_the_camera_clouds_result_is_read_from_the_memo_by_the_other_episodes(tmp_path, monkeypatch):
    """Two episodes of one run share the camera cloud (k = 0): the second's cloud-only methods read the
    first's result from results/memo (the same mesh file and row, but the seconds) and run only on their own
    clouds; a method that is not cloud-only (IGR) runs everywhere; a damaged entry is computed again."""
    from actvh.pipeline.memo import Memo

    a = make_episode(tmp_path / "episodes/actvh/box/0", touches=1, igr_fail_k=())
    b = make_episode(tmp_path / "episodes/random/box/0", touches=1, igr_fail_k=())
    shutil.copyfile(a / "cloud_k0.ply", b / "cloud_k0.ply")
    write_cloud(b / "cloud_k1.ply", *partial_cloud(seed=5))  # its touch differs
    params, ids = {"chamfer_samples": 3000}, {"policy": "p", "run": "box", "object": "box", "rotation": "", "rep": "0"}
    hull, igr = get_method("hull"), get_method("igr")
    calls = []
    real = hull.module.reconstruct
    monkeypatch.setattr(hull.module, "reconstruct", lambda *args: calls.append(1) or real(*args))
    memo = Memo(tmp_path / "memo")
    R.evaluate_episode_methods(a, [hull, igr], tmp_path / "rec_a", params, ids, memo=memo)
    assert len(calls) == 2 and memo.hits == 0 and len(list((tmp_path / "memo").rglob("*.npz"))) == 1
    with_memo = R.evaluate_episode_methods(b, [hull, igr], tmp_path / "rec_b", params, ids, memo=memo)
    assert len(calls) == 3 and memo.hits == 1  # only cloud k = 1 of episode b
    plain = R.evaluate_episode_methods(b, [hull, igr], tmp_path / "plain", params, ids)
    times = ["seconds"]
    pd.testing.assert_frame_equal(with_memo.drop(columns=times), plain.drop(columns=times))
    for name in ("hull/k0.ply", "hull/k1.ply", "igr/k0.ply"):
        assert (tmp_path / "rec_b" / name).read_bytes() == (tmp_path / "plain" / name).read_bytes(), name
    entry = next((tmp_path / "memo").rglob("*.npz"))
    entry.write_bytes(b"not a zip")
    again = R.evaluate_episode_methods(b, [hull], tmp_path / "again", params, ids, memo=Memo(tmp_path / "memo"))
    assert len(calls) == 7  # plain ran both clouds, and so does this one: the damaged entry is a miss
    pd.testing.assert_frame_equal(again.drop(columns=times), plain[plain.method == "hull"].drop(columns=times))
    assert Memo(tmp_path / "memo").load("camera_cloud_result", entry.stem) is not None  # written anew
