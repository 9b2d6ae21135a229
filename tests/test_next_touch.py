"""`python -m actvh next-touch`: one step of Algorithm 1 from files; a simulated episode replayed through it."""

import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh
import yaml

from actvh import igr
from actvh.cli import main
from actvh.pipeline.config_check import ConfigError, load_config
from actvh.episode.run import run_episode
from actvh.episode.next_touch import InputError, read_touches_csv, workspace_reachable
from actvh.shape.touch_cloud import read_cloud
from conftest import TINY_BOX, TINY_BOX_IGR, TINY_SIM

TINY = {**TINY_BOX_IGR,
        # the default config's gradient and free space, so that one end-to-end path runs them
        "completion": {"steps": 40, "steps_after_touch": 20, "sample_every": 10, "points_per_step": 128,
                       "gradient": "manual", "free_space": True}}
BOX = TINY_BOX
SIM = TINY_SIM
TOUCHES = 2
REPO = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.usefixtures("one_torch_thread")


@pytest.fixture(scope="module")
def tiny_model_path(tiny_box_model_path):
    return tiny_box_model_path


@pytest.fixture(scope="module")
def box_scene(tiny_box_scene):
    return tiny_box_scene


def _touch_rows_before(rows, k):
    """The episode's attempts of steps before k that moved the finger, as a next-touch touches CSV."""
    out = []
    for r in rows:
        if int(r["k"]) >= k or r["outcome"] not in ("contact", "no_contact"):
            continue
        row = {"k": r["k"], "attempt": r["attempt"]}
        for a in "xyz":
            row[f"contact_{a}_m"] = r[f"perceived_{a}_m"] if r["outcome"] == "contact" else ""
            row[f"approach_{a}"] = r[f"approach_{a}"]
            row[f"path_start_{a}_m"] = r[f"path_start_{a}_m"]
            row[f"path_end_{a}_m"] = r[f"path_end_{a}_m"]
        out.append(row)
    return out


def _write_csv(path, rows):
    cols = ["k", "attempt"] + [f"{p}_{a}{s}" for p, s in (("contact", "_m"), ("approach", ""), ("path_start", "_m"),
                                                           ("path_end", "_m")) for a in "xyz"]
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols)
        w.writeheader()
        w.writerows(rows)


@pytest.mark.parametrize("free", [False, True], ids=["defaults", "free_space"])
def test_a_replayed_episode_gives_the_same_touches_and_meshes(free, tiny_model_path, box_scene, tmp_path):
    """Run a short Act-VH episode in the simulator, then feed its camera cloud and its contacts (and free
    paths) step by step to next-touch with the robot's planner (``--robot kinova_gen3``): every step's
    ranked touches, cloud and reconstruction are the episode's, bit for bit. No reachability is overridden:
    both plan against the robot's own picture (the cloud and the reconstruction), never the true box."""
    igr_cfg = {**TINY, "completion": {**TINY["completion"], "free_space": free}}
    episodes = {"resolution": 24, "actvh": {"exclude_free_space": free}}
    model = igr.load_model(tiny_model_path, igr_cfg)
    ep = tmp_path / "episode"
    info = run_episode(box_scene, model, "actvh", ep, run="tiny_box", rep=0, touches=TOUCHES,
                       completion_settings=igr.CompletionSettings.from_config(igr_cfg),
                       settings={"resolution": 24}, policy_params=episodes["actvh"])
    assert info["contacts"] >= 1, info["steps"]  # the replay adds touch discs
    with open(ep / "touches.csv") as f:
        rows = list(csv.DictReader(f))
    if free:
        assert info["free_space"]["paths"] >= 1 and info["steps"][1]["completion"]["free_paths"] >= 1
    (tmp_path / "config.yaml").write_text(yaml.safe_dump({"igr": igr_cfg, "episodes": episodes, "sim": SIM}))
    on_disk = json.loads((ep / "episode.json").read_text())  # what a user of the episode's files has
    (tmp_path / "camera.json").write_text(json.dumps({"camera_position_m": on_disk["camera_position_m"],
                                                      "view_direction": on_disk["view_direction"]}))
    state = None
    for k in range(TOUCHES + 1):
        out = tmp_path / f"k{k}"
        args = ["next-touch", "--cloud", str(ep / "cloud_k0.ply"), "--camera", str(tmp_path / "camera.json"),
                "--checkpoint", str(tiny_model_path), "--config", str(tmp_path / "config.yaml"), "--run", "tiny_box",
                "--robot", "kinova_gen3", "--out", str(out)]
        if k > 0:
            _write_csv(tmp_path / f"touches_{k}.csv", _touch_rows_before(rows, k))
            args += ["--touches", str(tmp_path / f"touches_{k}.csv"), "--state", str(state)]
        if k == 0 and not free:  # the command itself, once
            env = {**os.environ, "PYTHONPATH": str(REPO)}
            done = subprocess.run([sys.executable, "-m", "actvh", *args], capture_output=True, text=True, env=env)
            assert done.returncode == 0, done.stderr
            assert "next touch: target" in done.stdout and "state.npz" in done.stdout
        else:
            assert main(args) == 0
        rec = json.loads((out / "next_touch.json").read_text())
        assert rec["k"] == k and rec["seed"] == info["seed"]
        p_ep, n_ep = read_cloud(ep / f"cloud_k{k}.ply")
        p_nt, n_nt = read_cloud(out / "cloud.ply")
        assert np.array_equal(p_ep, p_nt) and np.array_equal(n_ep, n_nt)
        a = trimesh.load(ep / f"igr_k{k}.ply", process=False)
        b = trimesh.load(out / "reconstruction.ply", process=False)
        assert np.array_equal(a.vertices, b.vertices) and np.array_equal(a.faces, b.faces)
        u = np.load(ep / f"uncertainty_k{k}.npz")
        assert np.allclose(rec["frame"]["centre_m"], u["centre_m"], rtol=0, atol=0)
        if k < TOUCHES:
            tried = [r for r in rows if int(r["k"]) == k and int(r["attempt"]) >= 0]
            ranked = [rec["next_touch"]] + rec["alternatives"]
            assert tried and len(ranked) >= len(tried)
            for r, t in zip(tried, ranked):
                assert t["target_m"] == [float(r[f"target_{a}_m"]) for a in "xyz"]
                assert t["approach"] == [float(r[f"approach_{a}"]) for a in "xyz"]
                assert t["score"] == float(r["score"])
                assert np.allclose(t["start_m"], np.array(t["target_m"]) - 0.05 * np.array(t["approach"]))
        state = out / "state.npz"


def test_touches_csv_defaults_and_errors_name_the_file_and_row(tmp_path):
    p = tmp_path / "touches.csv"
    p.write_text("contact_x_m,contact_y_m,contact_z_m,approach_x,approach_y,approach_z\n"
                 "0.5,0,0.05,1,0,0\n0.6,0.1,0.05,0,-2,0\n")
    rows = read_touches_csv(p)
    assert [r.k for r in rows] == [0, 1] and rows[0].path_start_m is None
    p.write_text("contact_x_m,contact_y_m,contact_z_m,approach_x,approach_y,approach_z,path_start_x_m,"
                 "path_start_y_m,path_start_z_m\n0.5,0,0.05,1,0,0,0.45,0,0.05\n")
    assert np.array_equal(read_touches_csv(p)[0].path_end_m, [0.5, 0, 0.05])  # the free path ends at the contact
    bad = {
        "missing column": ("contact_x_m,contact_y_m,approach_x,approach_y,approach_z\n1,2,1,0,0\n", "contact_z_m"),
        "zero approach": ("contact_x_m,contact_y_m,contact_z_m,approach_x,approach_y,approach_z\n0.5,0,0.05,0,0,0\n",
                          "row 2"),
        "partial contact": ("contact_x_m,contact_y_m,contact_z_m,approach_x,approach_y,approach_z\n0.5,,0.05,1,0,0\n",
                            "row 2: contact"),
        "nothing": ("contact_x_m,contact_y_m,contact_z_m,approach_x,approach_y,approach_z\n,,,1,0,0\n", "says nothing"),
        "order": ("k,contact_x_m,contact_y_m,contact_z_m,approach_x,approach_y,approach_z\n1,0.5,0,0.05,1,0,0\n"
                  "0,0.5,0,0.05,1,0,0\n", "row 3: k = 0 after k = 1"),
    }
    for name, (text, match) in bad.items():
        p.write_text(text)
        with pytest.raises(InputError, match=match):
            read_touches_csv(p)
        assert str(p) in str(pytest.raises(InputError, read_touches_csv, p).value), name
    with pytest.raises(InputError, match="does not exist"):
        read_touches_csv(tmp_path / "none.csv")


def test_workspace_box_checks_the_target_and_the_start_pose():
    ok = workspace_reachable([0.3, -0.3, 0.0], [0.9, 0.3, 0.5], start_offset_m=0.05)
    assert ok([0.6, 0.0, 0.1], [1, 0, 0])
    assert not ok([0.32, 0.0, 0.1], [1, 0, 0])  # the start pose 5 cm before it is outside
    assert not ok([1.0, 0.0, 0.1], [-1, 0, 0])
    with pytest.raises(InputError, match="low corner"):
        workspace_reachable([1, 0, 0], [0, 1, 1], 0.05)


def test_config_is_validated_and_errors_name_the_key(tmp_path):
    cfg = load_config(None, workflow=False)
    with pytest.raises(ConfigError, match="test_objects"):
        load_config(None)  # the workflow needs test objects; one step does not
    assert cfg["igr"]["completion"]["free_space"] is True and cfg["sim"]["robot"]["finger_radius_m"] == 0.006
    (tmp_path / "c.yaml").write_text("igr:\n  completion:\n    free_space: maybe\n")
    with pytest.raises(ConfigError, match=r"igr\.completion\.free_space: 'maybe' is not of type 'boolean'"):
        load_config(tmp_path / "c.yaml")
    (tmp_path / "c.yaml").write_text("episodes:\n  actvh:\n    exclude_free: true\n")
    with pytest.raises(ConfigError, match=r"episodes\.actvh.*exclude_free"):
        load_config(tmp_path / "c.yaml")
    with pytest.raises(ConfigError, match="does not exist"):
        load_config(tmp_path / "missing.yaml")


def test_command_errors_are_one_line_naming_the_file(tiny_model_path, tmp_path, capsys, sphere_cloud):
    base = ["next-touch", "--cloud", str(sphere_cloud), "--camera-position", "1.2", "0", "0.4",
            "--checkpoint", str(tiny_model_path), "--run", "x", "--out", str(tmp_path / "o")]
    (tmp_path / "c.yaml").write_text(yaml.safe_dump({"igr": TINY}))
    cfg = ["--config", str(tmp_path / "c.yaml")]
    assert main(base + cfg + ["--state", str(tmp_path / "nope.npz")]) == 2
    assert "nope.npz does not exist" in capsys.readouterr().err
    assert main(["next-touch", "--cloud", str(tmp_path / "no.ply"), *base[3:]] + cfg) == 2
    assert "no.ply does not exist" in capsys.readouterr().err
    # a first call, then a second with touches of the same step and with another seed
    assert main(base + cfg) == 0
    t = tmp_path / "t.csv"
    t.write_text("k,contact_x_m,contact_y_m,contact_z_m,approach_x,approach_y,approach_z\n1,0.55,0,0.05,1,0,0\n")
    args = base + cfg + ["--touches", str(t), "--state", str(tmp_path / "o" / "state.npz")]
    assert main(args) == 2
    assert "k = 1, but this is step k = 1" in capsys.readouterr().err
    t.write_text("k,contact_x_m,contact_y_m,contact_z_m,approach_x,approach_y,approach_z\n0,0.55,0,0.05,1,0,0\n")
    other = [a if a != "x" else "y" for a in args]
    assert main(other) == 2
    assert "state file was written for seed" in capsys.readouterr().err
    assert main(args) == 0
    rec = json.loads((tmp_path / "o" / "next_touch.json").read_text())
    assert rec["k"] == 1 and rec["contacts"] == 1 and rec["next_touch"] is not None


@pytest.fixture
def sphere_cloud(tmp_path):
    """The visible half of a 5 cm sphere on the table, as a PLY (metres), seen from +x."""
    from actvh.shape.touch_cloud import write_cloud

    g = np.random.default_rng(1)
    d = g.normal(size=(3000, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    d = d[d[:, 0] > 0][:600]
    pts = np.array([0.6, 0.0, 0.05]) + 0.05 * d
    write_cloud(tmp_path / "sphere.ply", pts, d)
    return tmp_path / "sphere.ply"


def test_filter_cloud_gives_a_raw_cloud_the_simulated_cloud_stage(tiny_model_path, tmp_path, sphere_cloud):
    """--filter-cloud: a raw cloud (the sphere's points twice over, plus a stray cluster 10 cm off it) goes
    through the simulated camera's sim.cloud stage (actvh.sim.camera.filter_cloud) before anything else:
    the duplicates merge in the voxels, the strays go, and the record says how many points came in."""
    from actvh.sim.camera import filter_cloud
    from actvh.sim.config import resolve_sim_config
    from actvh.shape.touch_cloud import write_cloud

    pts, nrm = read_cloud(sphere_cloud)
    stray = np.array([0.6, 0.0, 0.05]) + np.array([[0.0, 0.1, 0.05]]) + np.random.default_rng(2).normal(0, 1e-3, (5, 3))
    raw = np.vstack([pts, pts + 1e-4, stray])
    write_cloud(tmp_path / "raw.ply", raw, np.vstack([nrm, nrm, np.tile([0.0, 0.0, 1.0], (5, 1))]))
    (tmp_path / "c.yaml").write_text(yaml.safe_dump({"igr": TINY}))
    base = ["next-touch", "--cloud", str(tmp_path / "raw.ply"), "--camera-position", "1.2", "0", "0.4",
            "--checkpoint", str(tiny_model_path), "--run", "x", "--config", str(tmp_path / "c.yaml")]
    assert main(base + ["--out", str(tmp_path / "f"), "--filter-cloud"]) == 0
    rec = json.loads((tmp_path / "f" / "next_touch.json").read_text())
    expected = filter_cloud(raw, resolve_sim_config({})["cloud"])
    assert rec["inputs"]["filter_cloud"] and rec["inputs"]["raw_cloud_points"] == len(raw)
    assert rec["camera_points"] == len(expected) < len(pts) + 5
    kept, _ = read_cloud(tmp_path / "f" / "cloud.ply")
    assert np.linalg.norm(kept - stray.mean(axis=0), axis=1).min() > 0.05  # the stray cluster is gone
    assert main(base + ["--out", str(tmp_path / "u")]) == 0
    assert json.loads((tmp_path / "u" / "next_touch.json").read_text())["camera_points"] == len(raw)
