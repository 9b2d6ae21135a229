"""Damaged files and bad numbers never pass silently (issue 34): one test per kind of file or value.

Each kind: a whole file reads, a damaged one (truncated, wrong columns, non-finite) raises one line
naming the file and how to rebuild it, and ``python -m actvh.core.files verify`` lists it.
"""

import json
import types
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import torch
import trimesh
import yaml

from actvh.core import files
from actvh.core.files import DamagedFile

REPO = Path(__file__).resolve().parents[1]


def _cut(path: Path, keep: int | float) -> Path:
    """``path`` cut to ``keep`` bytes (or that fraction of them), as a killed writer leaves it."""
    data = path.read_bytes()
    path.write_bytes(data[:int(keep * len(data)) if isinstance(keep, float) else keep])
    return path


def _cloud(path: Path, n: int = 400) -> tuple[np.ndarray, np.ndarray]:
    from actvh.shape.touch_cloud import write_cloud

    g = np.random.default_rng(0)
    pts, nrm = g.normal(size=(n, 3)) * 0.03 + [0.6, 0, 0.05], g.normal(size=(n, 3))
    write_cloud(path, pts, nrm)
    return pts, nrm


# --------------------------------------------------------------------------- every kind of file
def _whole_files(folder: Path) -> dict[str, Path]:
    """One whole file of every kind the workflow writes."""
    from actvh.methods import COLUMNS

    out = {"cloud": folder / "cloud_k1.ply", "mesh": folder / "k1.ply", "stl": folder / "mesh.stl",
           "table": folder / "metrics.csv", "npz": folder / "uncertainty_k0.npz", "npy": folder / "touch_points_k0.npy",
           "checkpoint": folder / "model.pt", "json": folder / "episode.json"}
    _cloud(out["cloud"])
    trimesh.creation.icosphere(subdivisions=3, radius=0.05).export(out["mesh"])
    trimesh.creation.box(extents=(0.1, 0.1, 0.1)).export(out["stl"])
    row = dict.fromkeys(COLUMNS, "x") | {"touches": 0, "chamfer_mm": 4.2, "jaccard": 0.8, "status": "ok",
                                         "seconds": 0.1, "n_points": 100, "n_faces": 20}
    pd.DataFrame([row, row | {"touches": 1}]).to_csv(out["table"], index=False)
    np.savez(out["npz"], variance=np.zeros((8, 8, 8)), occupied=np.ones((8, 8, 8), bool))
    np.save(out["npy"], np.zeros(400, bool))
    torch.save({"network": {"w": torch.zeros(100)}, "latents": torch.zeros(3, 8)}, out["checkpoint"])
    out["json"].write_text(json.dumps({"status": "ok", "touches": [1, 2, 3]}, indent=1))
    return out


def test_every_kind_reads_whole_and_a_truncated_one_is_named(tmp_path, capsys):
    whole = _whole_files(tmp_path)
    assert files.verify(tmp_path) == []
    pts, nrm = files.read_cloud(whole["cloud"])
    assert pts.shape == nrm.shape == (400, 3)
    import open3d as o3d  # the reader gives Open3D's values, bit for bit

    pcd = o3d.io.read_point_cloud(str(whole["cloud"]))
    assert np.array_equal(pts, np.asarray(pcd.points)) and np.array_equal(nrm, np.asarray(pcd.normals))
    assert files.read_table(whole["table"], integer=["touches"])["touches"].dtype == np.int64
    for kind, path in whole.items():
        _cut(path, 0.6)
        why = files.problem(path)
        assert why, kind
        assert any(p == str(path) for p, _ in files.verify(tmp_path)), kind
    with pytest.raises(DamagedFile, match=r"cloud_k1.ply: is truncated: .* start the same command again with "
                                          r"`-R .*cloud_k1.ply` added"):
        files.read_cloud(whole["cloud"])
    with pytest.raises(DamagedFile, match="last line is incomplete"):
        files.read_table(whole["table"])
    # the command lists every damaged file and the -R option that rebuilds them (exit 1); a whole tree: exit 0
    results = tmp_path / "work" / "results"
    (results / "episodes").mkdir(parents=True)
    whole["cloud"].rename(results / "episodes" / "cloud_k1.ply")
    capsys.readouterr()
    assert files.main(["verify", str(results)]) == 1
    assert "with -R results/episodes/cloud_k1.ply (Snakemake reruns" in capsys.readouterr().out
    assert files.main(["verify", str(tmp_path / "none")]) == 0


def test_wrong_shape_columns_and_values_are_named(tmp_path):
    _cloud(tmp_path / "c.ply")
    with pytest.raises(DamagedFile, match="no normals"):  # a cloud without normals, where they are needed
        import open3d as o3d

        pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.random.default_rng(0).random((50, 3))))
        o3d.io.write_point_cloud(str(tmp_path / "n.ply"), pcd)
        files.read_cloud(tmp_path / "n.ply")
    from actvh.shape.touch_cloud import write_cloud

    pts = np.random.default_rng(0).random((50, 3))
    pts[3] = np.nan
    write_cloud(tmp_path / "nan.ply", pts, pts)
    with pytest.raises(DamagedFile, match="1 of its 50 points have NaN"):
        files.read_cloud(tmp_path / "nan.ply")
    (tmp_path / "t.csv").write_text("a,b\n1,2\n3\n")
    with pytest.raises(DamagedFile, match="line 3 has 1 fields, the header 2"):
        files.read_table(tmp_path / "t.csv")
    (tmp_path / "t.csv").write_text("a,b\n1,2.5\n")
    with pytest.raises(DamagedFile, match="lacks the column"):
        files.read_table(tmp_path / "t.csv", columns=["a", "c"])
    with pytest.raises(DamagedFile, match="b = 2.5 is not a whole number"):
        files.read_table(tmp_path / "t.csv", integer=["b"])
    np.savez(tmp_path / "z.npz", a=np.array([1.0, np.inf]))
    with pytest.raises(DamagedFile, match="lacks the array"):
        files.read_npz(tmp_path / "z.npz", keys=["b"])
    with pytest.raises(DamagedFile, match="'a' holds NaN/inf"):
        files.read_npz(tmp_path / "z.npz", finite=["a"])


# --------------------------------------------------------------------------- the stages' readers
def test_an_episode_cloud_and_a_metrics_table_are_checked_where_read(tmp_path):
    from actvh.methods import COLUMNS, collect_metrics, read_cloud

    _cloud(tmp_path / "cloud_k1.ply")
    _cut(tmp_path / "cloud_k1.ply", 0.5)
    with pytest.raises(DamagedFile, match="cloud_k1.ply: is truncated"):
        read_cloud(tmp_path / "cloud_k1.ply")
    rows = [dict.fromkeys(COLUMNS, "x") | {"policy": "actvh", "rep": "0", "touches": k, "chamfer_mm": 4.0 + k,
                                           "jaccard": 0.8, "status": "ok", "seconds": 0.1, "n_points": 100 + k,
                                           "n_faces": 20, "reason": ""} for k in range(3)]
    for name in ("a", "b"):
        (tmp_path / name).mkdir()
        pd.DataFrame(rows).assign(run=name).to_csv(tmp_path / name / "metrics.csv", index=False)
    paths = [tmp_path / "a" / "metrics.csv", tmp_path / "b" / "metrics.csv"]
    table = collect_metrics(paths)
    assert len(table) == 6 and table["touches"].dtype == np.int64 and table["n_points"].dtype == np.int64
    _cut(paths[1], 0.6)  # the case: the header, rows and a piece of a row
    with pytest.raises(DamagedFile, match=r"b/metrics.csv: is truncated: its last line is incomplete"):
        collect_metrics(paths)
    paths[1].write_text(paths[1].read_text() + "\n")  # a piece of a row that ends a line
    with pytest.raises(DamagedFile, match=r"b/metrics.csv: line \d has \d+ fields, the header 15"):
        collect_metrics(paths)
    text = (tmp_path / "a" / "metrics.csv").read_text().splitlines(keepends=True)
    paths[1].write_text("".join(text[:3]))  # cut at a line's end: a row fewer than the other episode
    with pytest.raises(DamagedFile, match="rows for 2 touch counts, the other episodes of policy 'actvh' 3"):
        collect_metrics(paths)
    pd.DataFrame(rows).assign(chamfer_mm=[4.0, np.nan, 5.0]).to_csv(paths[1], index=False)
    with pytest.raises(DamagedFile, match="non-finite chamfer_mm"):
        collect_metrics(paths)


def test_a_damaged_model_stops_the_workflow_before_any_episode_and_a_checkpoint_starts_over(tmp_path, caplog):
    from actvh.pipeline.config_check import ConfigError, check_trained_model
    from actvh.igr import load_model
    from actvh.igr.train import _resume

    model = tmp_path / "results" / "igr" / "model.pt"
    model.parent.mkdir(parents=True)
    check_trained_model(model)  # none yet: the training rule makes it
    torch.save({"network": {}, "latents": torch.zeros(2, 4), "epoch": 3, "history": []}, model)
    check_trained_model(model)
    _cut(model, 0.5)
    with pytest.raises(ConfigError, match=r"model.pt is not a complete torch checkpoint .* Delete it and start the "
                                          r"same command again with `-R .*model.pt` added: training rebuilds it"):
        check_trained_model(model)
    with pytest.raises(DamagedFile, match=r"model.pt: is not a complete torch checkpoint"):
        load_model(model, {})
    # a damaged checkpoint.pt: training starts over (and says so), it does not fail
    state = types.SimpleNamespace(start_epoch=0)
    with caplog.at_level("WARNING"):
        _resume(state, _cut(model, 100), torch.device("cpu"))
    assert state.start_epoch == 0 and "training starts over" in caplog.text


# --------------------------------------------------------------------------- meshes at the dataset stage
def test_a_nan_vertex_and_sizes_outside_the_range_are_excluded_at_the_dataset_stage():
    from actvh.data import dataset as ds

    box = trimesh.creation.box(extents=(0.1, 0.08, 0.06))
    v = box.vertices.copy()
    v[0] = np.nan
    _, rep = ds.clean_mesh(trimesh.Trimesh(v, box.faces, process=False), "nan_box")
    assert rep.status == "excluded" and "non-finite vertex coordinates (1 of 8" in rep.reason
    _, rep = ds.clean_mesh(box, "box")  # 12 faces, fewer than min_component_faces: nothing is dropped
    assert rep.status == "ok" and rep.dropped_faces == 0 and rep.dropped_components == 0
    for extents, words in (((0.9, 0.9, 0.9), "more than the 0.8 m"), ((0.01, 0.01, 0.01), "less than the 15 mm")):
        _, rep = ds.clean_mesh(trimesh.creation.box(extents=extents), "cube")
        assert rep.status == "excluded" and words in rep.reason


def test_a_truncated_mesh_file_is_named(tmp_path):
    from actvh.data import dataset as ds

    trimesh.creation.icosphere(radius=0.05).export(tmp_path / "ball.stl")
    _cut(tmp_path / "ball.stl", 0.7)
    with pytest.raises(ds.ObjectError, match="cannot read mesh file .*ball.stl.*not a complete binary STL"):
        ds.read_mesh(tmp_path / "ball.stl", "ball")


# --------------------------------------------------------------------------- runs and config values
def test_runs_are_compared_as_runs():
    from actvh.data.dataset import check_split

    known = {"004_sugar_box", "014_lemon"}
    problems = check_split([], ["004_sugar_box", "014_lemon@y90", "004_sugar_box@r0"], known)
    assert problems == ["test_objects: '004_sugar_box@r0' is the run '004_sugar_box' again (the same object in "
                        "the same pose): it would count twice; list it once"]
    assert check_split([], ["014_lemon@x180", "014_lemon@y180z180"], known)  # one rotation, two spellings
    assert check_split([], ["014_lemon", "014_lemon@y90"], known) == []


def test_a_whole_float_of_an_integer_key_is_the_integer():
    from actvh.pipeline.config_check import load_config, normalise_integers
    from actvh.pipeline.provenance import episode_params

    cfg = {"touches": 2.0, "repetitions": 3, "episodes": {"table_margin_m": 1.0}, "figures": {"summary_touches": [2.0]}}
    normalise_integers(cfg)
    assert type(cfg["touches"]) is int and cfg["figures"]["summary_touches"] == [2]
    assert type(cfg["figures"]["summary_touches"][0]) is int
    assert type(cfg["episodes"]["table_margin_m"]) is float  # a number key stays as written
    a, b = load_config(None, workflow=False), load_config(None, workflow=False)
    b["touches"] = 2.0
    normalise_integers(b)
    a["touches"] = 2
    assert repr(a["touches"]) == repr(b["touches"])
    assert episode_params(a["episodes"], "actvh") == episode_params(b["episodes"], "actvh")


# --------------------------------------------------------------------------- policies
def _state():
    from actvh.igr import NormFrame
    from actvh.policies import PolicyState

    pts = np.random.default_rng(0).random((100, 3)) * 0.05 + [0.6, 0, 0.02]
    return PolicyState(k=0, points_m=pts, normals_m=np.tile([1.0, 0, 0], (100, 1)), touch_mask=np.zeros(100, bool),
                       camera_position_m=np.array([1.2, 0, 0.4]), view_direction=np.array([-1.0, 0, 0]),
                       frame=NormFrame([0.6, 0, 0.05], 20.0))


def test_candidates_are_finite_where_they_leave_the_policy():
    from actvh.policies import ModulePolicy, PolicyError, TouchCandidate
    from actvh.policies.base import PolicyBase

    with pytest.raises(ValueError, match="non-finite target"):
        TouchCandidate([np.nan, 0.0, 0.1], [1, 0, 0])
    with pytest.raises(ValueError, match="non-finite score"):
        TouchCandidate([0.6, 0.0, 0.1], [1, 0, 0], score=np.nan)

    def propose_nan(state, rng):
        c = TouchCandidate([0.6, 0.0, 0.1], [1, 0, 0])
        c.target_m[0] = np.nan  # changed after it was made
        return [c]

    def propose_raises(state, rng):
        raise KeyError("voxels")

    def propose_wrong(state, rng):
        return {"target": [0.6, 0, 0.1]}

    cases = {propose_nan: r"policy mine \(user_policy.propose\): candidate 0: touch candidate has a non-finite target",
             propose_raises: r"policy mine \(user_policy.propose\) raised KeyError: 'voxels'",
             propose_wrong: r"policy mine \(user_policy.propose\): propose returned a dict"}
    for propose, match in cases.items():
        module = types.ModuleType("user_policy")
        module.propose = propose
        with pytest.raises(PolicyError, match=match):
            ModulePolicy("mine", module).propose(_state(), np.random.default_rng(0))

    class Shifty(PolicyBase):  # a class policy: checked too
        name = "shifty"

        def propose(self, state, rng):
            c = TouchCandidate([0.6, 0.0, 0.1], [1, 0, 0])
            c.score = float("inf")
            return [c]

    with pytest.raises(PolicyError, match="policy shifty: candidate 0: .* non-finite score inf"):
        Shifty().propose(_state(), np.random.default_rng(0))


# --------------------------------------------------------------------------- the robot entry point
def test_clouds_and_contacts_are_checked_in_metres():
    from actvh.episode.next_touch import InputError, TouchRow, check_touch_rows, cloud_problem
    from actvh.episode.step import Camera

    g = np.random.default_rng(0)
    d = g.normal(size=(600, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    d = d[d[:, 0] > 0]
    pts = np.array([0.6, 0.0, 0.05]) + 0.05 * d
    cam = Camera([1.2, 0, 0.4], [-1, 0, -0.5])
    assert cloud_problem(pts, cam) is None
    mm = cloud_problem(pts * 1000, Camera([1200, 0, 400], [-1, 0, -0.5]))
    assert "more than the 0.8 m of the largest object" in mm and "looks like millimetres: scale it by 0.001" in mm
    assert "farther than 3 m from the camera" in cloud_problem(pts + [100, 0, 0], cam)
    assert "lie behind the camera" in cloud_problem(pts, Camera([0.2, 0, 0.05], [-1, 0, 0]))
    assert "500 points are 1 distinct point" in cloud_problem(np.tile([0.6, 0, 0.05], (500, 1)), cam)
    assert "lie on one line" in cloud_problem(np.linspace([0.6, 0, 0], [0.6, 0, 0.1], 100), cam)
    check_touch_rows([TouchRow(0, 0, np.array([-1.0, 0, 0]), np.array([0.65, 0, 0.05]))], pts)
    with pytest.raises(InputError, match=r"touch row 1: contact \[650.0, 0.0, 50.0\] lies .* m from the cloud .* "
                                         r"looks like millimetres: divide by 1000"):
        check_touch_rows([TouchRow(0, 0, np.array([-1.0, 0, 0]), np.array([650.0, 0, 50.0]))], pts)


def test_next_touch_command_gives_one_line_and_exit_2(tmp_path, capsys, monkeypatch):
    """The command's bad inputs: a truncated cloud or state file, a degenerate cloud, a user policy that
    raises (no traceback, exit 2)."""
    from actvh import igr
    from actvh.cli import main
    from actvh.shape.touch_cloud import write_cloud

    tiny = {"latent_size": 4, "width": 16, "depth": 2, "skip_in": [], "epochs": 2, "shapes_per_batch": 1,
            "points_per_shape": 64, "points_pool": 256, "precision": "fp32", "checkpoint_every": 100, "seed": 0,
            "completion": {"steps": 4, "steps_after_touch": 2, "sample_every": 2, "points_per_step": 32}}
    box = trimesh.creation.box(extents=(1, 1, 1))
    pts, fi = trimesh.sample.sample_surface(box, 256, seed=0)
    model = tmp_path / "model.pt"
    igr.train([], tiny, model, data=(pts[None].astype(np.float32), box.face_normals[fi][None].astype(np.float32),
                                     ["a@r0"]))
    pkg = tmp_path / "pols" / "badpolicies"
    pkg.mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "raiser.py").write_text("def propose(state, rng):\n    raise RuntimeError('no candidates today')\n")
    monkeypatch.syspath_prepend(str(tmp_path / "pols"))
    (tmp_path / "c.yaml").write_text(yaml.safe_dump({"igr": tiny, "policy_packages": ["badpolicies"]}))
    g = np.random.default_rng(1)
    d = g.normal(size=(2000, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    d = d[d[:, 0] > 0][:600]
    write_cloud(tmp_path / "cloud.ply", np.array([0.6, 0.0, 0.05]) + 0.05 * d, d)
    write_cloud(tmp_path / "same.ply", np.tile([0.6, 0.0, 0.05], (500, 1)), np.tile([1.0, 0, 0], (500, 1)))
    base = ["next-touch", "--camera-position", "1.2", "0", "0.4", "--checkpoint", str(model), "--run", "x",
            "--config", str(tmp_path / "c.yaml"), "--out", str(tmp_path / "o")]
    (tmp_path / "cut.ply").write_bytes((tmp_path / "cloud.ply").read_bytes()[:5000])
    np.savez(tmp_path / "state.npz", format="x", k=0)
    _cut(tmp_path / "state.npz", 0.5)
    cases = [(["--cloud", str(tmp_path / "cut.ply")], "cut.ply is truncated"),
             (["--cloud", str(tmp_path / "same.ply")], "the cloud is degenerate: its 500 points are 1 distinct point"),
             (["--cloud", str(tmp_path / "cloud.ply"), "--state", str(tmp_path / "state.npz")],
              "state.npz is not a complete zip archive"),
             (["--cloud", str(tmp_path / "cloud.ply"), "--policy", "raiser"],
              "policy raiser (badpolicies.raiser.propose) raised RuntimeError: no candidates today")]
    for extra, words in cases:
        assert main(base + extra) == 2, words
        err = capsys.readouterr().err
        assert words in err and len(err.strip().splitlines()) == 1, err
