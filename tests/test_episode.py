"""End-to-end touch episodes: a tiny IGR model trained here, a small box in the simulator."""

import csv
import json
import os
import subprocess
import sys

import numpy as np
import pytest
import torch
import trimesh

from actvh import igr
from actvh.episode.run import (completion_normals, CSV_COLUMNS, TIMING_COLUMNS, ObjectNotSeenError, episode_seed,
                           episode_settings, run_episode, run_episode_from_files, sub_seed)
from actvh.sim import build_scene
from actvh.shape.touch_cloud import read_cloud
from conftest import TINY_BOX, TINY_BOX_IGR, TINY_SIM

TINY = {**TINY_BOX_IGR,
        "completion": {"steps": 40, "steps_after_touch": 20, "sample_every": 10, "points_per_step": 128}}
BOX = TINY_BOX
SIM = TINY_SIM
SETTINGS = igr.CompletionSettings.from_config(TINY)
COARSE = {"resolution": 24}  # grids of the secondary episodes (the main one uses the default 40^3)
pytestmark = pytest.mark.usefixtures("one_torch_thread")


@pytest.fixture(scope="module")
def tiny_model_path(tiny_box_model_path):
    return tiny_box_model_path


@pytest.fixture(scope="module")
def tiny_model(tiny_model_path):
    return igr.load_model(tiny_model_path, TINY)


@pytest.fixture(scope="module")
def box_scene(tiny_box_scene):
    return tiny_box_scene


@pytest.fixture(scope="module")
def episode(tiny_model, box_scene, tmp_path_factory):
    out = tmp_path_factory.mktemp("episode") / "actvh" / "tiny_box" / "0"
    # the default Act-VH (evidence candidates), listed so that its episode makes the shape samples too
    info = run_episode(box_scene, tiny_model, "actvh", out, run="tiny_box", rep=0, touches=2,
                       completion_settings=SETTINGS,
                       settings={"uncertainty_policies": ["actvh"]})
    return out, info


def test_episode_writes_every_output(episode):
    out, info = episode
    n = 2
    for k in range(n + 1):
        assert (out / f"cloud_k{k}.ply").is_file()
        assert (out / f"touch_points_k{k}.npy").is_file()
        assert (out / f"uncertainty_k{k}.npz").is_file()
        assert (out / f"igr_k{k}.ply").is_file() != (out / f"igr_k{k}.failed.json").is_file()
    assert (out / "touches.csv").is_file() and (out / "object_world.ply").is_file()
    assert (out / "timings.csv").is_file()
    on_disk = json.loads((out / "episode.json").read_text())
    assert on_disk["policy"] == "actvh" and on_disk["run"] == "tiny_box" and on_disk["rep"] == 0
    assert on_disk["seed"] == episode_seed(0, "tiny_box", 0) == info["seed"]
    assert on_disk["touches"] == n and len(on_disk["steps"]) == n + 1
    assert on_disk["status"] in ("ok", "partial", "no_contact")
    # the completion's settings as the episode used them (the model's igr.completion with defaults)
    completion = on_disk["completion"]
    assert completion["steps"] == 40 and completion["steps_after_touch"] == 20
    assert completion["gradient"] in ("autograd", "manual")
    assert completion["precision_used"] in ("fp32", "bf16")

    # the clouds grow by one disc per contact, and the masks mark exactly those points
    sizes = []
    for k in range(n + 1):
        pts, nrm = read_cloud(out / f"cloud_k{k}.ply")
        mask = np.load(out / f"touch_points_k{k}.npy")
        assert mask.shape == (len(pts),) and mask.dtype == bool
        assert np.allclose(np.linalg.norm(nrm, axis=1), 1.0, atol=1e-6)
        sizes.append((len(pts), int(mask.sum())))
    assert sizes[0][1] == 0 and sizes[0][0] == on_disk["camera_points"]
    with open(out / "touches.csv") as f:
        rows = list(csv.DictReader(f))
    assert list(rows[0]) == CSV_COLUMNS and not any(c.startswith("seconds") for c in CSV_COLUMNS)
    with open(out / "timings.csv") as f:
        timings = list(csv.DictReader(f))
    assert list(timings[0]) == TIMING_COLUMNS
    assert [(t["k"], t["attempt"]) for t in timings] == [(r["k"], r["attempt"]) for r in rows]
    added = [r for r in rows if r["added"] == "True"]
    assert len(added) == on_disk["contacts"]
    assert sizes[-1][1] == on_disk["contacts"] * on_disk["points_per_touch"]
    # every touch of the box found it: the perceived contacts lie within 1 cm of the box surface
    obj = trimesh.load(out / "object_world.ply")
    assert np.allclose(obj.extents, BOX)
    for r in added:
        p = np.array([float(r[f"perceived_{a}_m"]) for a in "xyz"])
        _, dist, _ = trimesh.proximity.closest_point(obj, p[None])
        assert dist[0] < 0.01
        assert r["outcome"] == "contact"
    assert all(float(t["seconds_touch"]) > 0 for t, r in zip(timings, rows) if r["outcome"] == "contact")
    assert all(float(t["seconds_completion"]) > 0 for t in timings if t["attempt"] == "0")

    u = np.load(out / "uncertainty_k0.npz")
    assert u["variance"].shape == (40, 40, 40) and u["occupied"].dtype == bool
    assert u["variance"].min() >= 0 and u["variance"].max() <= 0.25
    # every step's grids carry that step's frame (refit_frame: estimated anew from its cloud)
    assert np.allclose(u["centre_m"], on_disk["steps"][0]["frame"]["centre_m"]) and float(u["bounds"]) == 1.2
    last = np.load(out / f"uncertainty_k{on_disk['touches']}.npz")
    assert np.allclose(last["centre_m"], on_disk["frame"]["centre_m"])


def test_a_frame_is_refit_only_when_a_touch_lies_outside_it():
    """refit_frame 'outside': the previous frame (centre 0, the cube [-1, 1]^3 spanning 20 cm) is kept while
    every touch point lies in it, and re-estimated once one lies beyond it; true and false as they say."""
    from actvh.igr import NormFrame
    from actvh.episode.step import Cloud, refits_frame

    frame = NormFrame(np.zeros(3), 10.0)
    camera = np.random.default_rng(0).uniform(-0.09, 0.09, (50, 3))
    inside = np.vstack([camera, [[0.0, 0.0, -0.095]]])
    outside = np.vstack([camera, [[0.0, 0.0, 0.095]], [[0.0, 0.0, -0.12]]])
    mask = np.r_[np.zeros(50, bool), [True] * (len(outside) - 50)]
    cloud_in = Cloud(inside, np.zeros_like(inside), mask[:51])
    cloud_out = Cloud(outside, np.zeros_like(outside), mask)
    far_camera = Cloud(np.vstack([camera, [[0.5, 0, 0]]]), np.zeros((51, 3)), np.zeros(51, bool))
    assert not refits_frame("outside", frame, cloud_in)
    assert refits_frame("outside", frame, cloud_out)
    assert not refits_frame("outside", frame, far_camera)  # camera points never decide: only touches
    assert refits_frame(True, frame, cloud_in) and not refits_frame(False, frame, cloud_out)
    with pytest.raises(ValueError, match="refit_frame: 'sometimes' is none of"):
        refits_frame("sometimes", frame, cloud_in)


def test_episode_got_contacts_on_the_box(episode):
    _, info = episode
    # a box right in front of the robot: Act-VH's touches make contact
    assert info["contacts"] >= 1, info["steps"]


def test_rerunning_gives_the_same_files(tiny_model, box_scene, episode, tmp_path):
    """The same episode again (the fixture's settings): its touches table, clouds and touch masks
    are byte-identical (timings live in timings.csv and episode.json only)."""
    out, _ = episode
    again = run_episode(box_scene, tiny_model, "actvh", tmp_path / "again", run="tiny_box", rep=0, touches=2,
                        completion_settings=SETTINGS)
    assert again["seed"] == episode_seed(0, "tiny_box", 0)
    names = ["touches.csv"] + [f"{stem}_k{k}.{ext}" for k in range(3)
                               for stem, ext in (("cloud", "ply"), ("touch_points", "npy"))]
    for name in names:
        assert (out / name).read_bytes() == (tmp_path / "again" / name).read_bytes(), name


class _MissEverything:
    """The box scene, but every touch clears the object (to test a step without contact)."""

    def __init__(self, scene):
        self._scene = scene

    def __getattr__(self, name):
        return getattr(self._scene, name)

    def touch(self, target_m, approach, seed=0, picture=None):
        from actvh.sim import TouchResult

        return TouchResult("no_contact", None, None, float("nan"), 0.01, reason="path cleared the object")


def test_a_step_without_contact_is_recorded_and_the_episode_goes_on(tiny_model, box_scene, tmp_path):
    info = run_episode(_MissEverything(box_scene), tiny_model, "random", tmp_path, run="tiny_box", rep=1,
                       touches=1, completion_settings=SETTINGS, settings={"max_attempts": 3, **COARSE})
    assert info["contacts"] == 0 and info["status"] == "no_contact"
    assert "no_contact" in info["steps"][0]["reason"]
    # random does not look at the variance: only the reconstruction's chain runs
    assert all(s["completion"]["chains"] == 1 and s["shape_samples"] == 0 for s in info["steps"])
    with open(tmp_path / "touches.csv") as f:
        rows = list(csv.DictReader(f))
    assert [r["attempt"] for r in rows] == ["0", "1", "2"]
    assert all(r["outcome"] == "no_contact" and r["added"] == "False" for r in rows)
    p0, _ = read_cloud(tmp_path / "cloud_k0.ply")
    p1, _ = read_cloud(tmp_path / "cloud_k1.ply")
    assert np.array_equal(p0, p1)


def test_an_object_the_camera_does_not_see_fails_naming_it(tiny_model, tmp_path):
    scene = build_scene(trimesh.creation.box(extents=BOX), "hidden_box",
                        {"camera": {"width": 160, "height": 120, "look_at_m": [0.5, 3.0, 2.0]}},
                        cache_dir=tmp_path / "sim")
    with pytest.raises(ObjectNotSeenError, match="hidden_box"):
        run_episode(scene, tiny_model, "actvh", tmp_path / "ep", run="hidden_box", rep=0, touches=1,
                    completion_settings=SETTINGS)


def test_seeds_are_stable_across_processes_and_differ_per_run_and_repetition_not_per_policy():
    seeds = {episode_seed(0, r, k) for r in ("a", "a@y90") for k in (0, 1)}
    assert len(seeds) == 4
    code = "from actvh.episode.run import episode_seed; print(episode_seed(0, '021_bleach_cleanser@y90', 2))"
    outs = set()
    for hs in ("1", "2"):
        env = {**os.environ, "PYTHONHASHSEED": hs}
        outs.add(subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                                check=True).stdout.strip())
    assert outs == {str(episode_seed(0, "021_bleach_cleanser@y90", 2))}
    assert 0 <= sub_seed(123, "touch", 0, 1) < 2**31 - 1


def test_settings_are_checked():
    assert episode_settings({"max_attempts": 2})["touch_disc"]["rings"] == 25
    with pytest.raises(ValueError, match="episodes: unknown setting"):
        episode_settings({"max_attempt": 2})
    with pytest.raises(ValueError, match="episodes.touch_disc: unknown"):
        episode_settings({"touch_disc": {"radius": 1}})


def test_episode_from_files_with_a_rotated_run(tiny_model_path, tmp_path):
    """The workflow's entry point: mesh file + checkpoint; the run's rotation is applied."""
    mesh_path = tmp_path / "mesh.ply"
    trimesh.creation.box(extents=BOX).export(mesh_path)
    out = tmp_path / "ep"
    info = run_episode_from_files(mesh_path, tiny_model_path, out, run="tiny_box@y90", policy="random",
                                  rep=0, touches=0, igr_config=TINY, sim_config=SIM,
                                  episodes={**COARSE, "random": {"max_checks": 5}}, sim_cache_dir=tmp_path / "sim")
    assert info["run"] == "tiny_box@y90" and info["touches"] == 0 and len(info["steps"]) == 1
    assert (out / "cloud_k0.ply").is_file() and (out / "episode.json").is_file()
    placed = trimesh.load(out / "object_world.ply")
    assert np.allclose(sorted(placed.extents), sorted(BOX)) and np.isclose(placed.extents[2], BOX[0])  # y90: x -> z
    with pytest.raises(FileNotFoundError, match="missing.ply"):
        run_episode_from_files(tmp_path / "missing.ply", tiny_model_path, out, run="tiny_box",
                               policy="random", rep=0, touches=0, igr_config=TINY, sim_config=SIM, episodes={})


def test_a_failed_episode_leaves_no_files_of_the_previous_run(tiny_model_path, tmp_path):
    """A checkpoint that cannot be read fails the episode; the previous run's igr_k*.ply, clouds and
    tables are gone before the model loads, so nothing stale looks like this run's result."""
    out = tmp_path / "ep"
    out.mkdir()
    stale = ["igr_k0.ply", "igr_k1.failed.json", "cloud_k0.ply", "touches.csv", "timings.csv", "episode.json"]
    for name in stale:
        (out / name).write_text("from the previous run")
    (out / "notes.txt").write_text("not an episode file")
    mesh_path = tmp_path / "mesh.ply"
    trimesh.creation.box(extents=BOX).export(mesh_path)
    broken = tmp_path / "model.pt"
    broken.write_bytes(tiny_model_path.read_bytes()[:1000])  # a truncated copy
    with pytest.raises(Exception):
        run_episode_from_files(mesh_path, broken, out, run="tiny_box", policy="random", rep=0, touches=0,
                               igr_config=TINY, sim_config=SIM, episodes={}, sim_cache_dir=tmp_path / "sim")
    assert [name for name in stale if (out / name).exists()] == []
    assert (out / "notes.txt").exists()  # only the episode's own file names are removed


def test_an_excluded_object_is_refused_before_anything_loads(tmp_path):
    """A test object that cleaning excluded (an open bowl) gets no episode: the manifest's reason,
    before the model (missing here) or the mesh is read; the folder holds no episode file."""
    from actvh.data.dataset import ObjectError, prepare_object

    open_bowl = trimesh.creation.icosphere(subdivisions=2, radius=0.04)
    open_bowl.update_faces(open_bowl.triangles_center[:, 2] < 0.03)  # the cap off: a hole no filling closes
    open_bowl.export(tmp_path / "open_bowl.stl")
    rep = prepare_object("open_bowl", tmp_path / "open_bowl", {"open_bowl": str(tmp_path / "open_bowl.stl")},
                         min_component_faces=1)
    assert rep.status == "excluded"
    out = tmp_path / "ep"
    with pytest.raises(ObjectError, match=r"open_bowl.*excluded by cleaning.*test_objects.*not watertight"):
        run_episode_from_files(tmp_path / "open_bowl" / "mesh.ply", tmp_path / "no_model.pt", out, run="open_bowl",
                               policy="random", rep=0, touches=0, igr_config=TINY, sim_config=SIM, episodes={},
                               info_path=tmp_path / "open_bowl" / "info.json")
    assert not out.exists() or not any(out.iterdir())


def _denormals_survive() -> bool:
    return bool((torch.tensor(1e-40) * 1.0).item() != 0.0) and bool(np.float32(1e-40) * np.float32(1.0) != 0.0)


@pytest.mark.parametrize("policy", ["actvh", "gpis"])
def test_the_policies_of_an_episode_run_with_denormals_kept(tiny_model_path, tmp_path, monkeypatch, policy):
    """The workflow's entry point flushes denormals to zero only inside the network's work: the
    policy's geometry (scipy KD-trees, MeanShift, trimesh; it crashed under flush-to-zero) and the
    steps between them run in the default floating-point mode, which is restored at the end."""
    import actvh.episode.run as E

    seen = []
    make = E.make_policy

    def spy(name, params=None, packages=()):
        pol = make(name, params, packages)
        propose = pol.propose

        def wrapped(state, rng):
            seen.append(_denormals_survive())
            return propose(state, rng)

        pol.propose = wrapped
        return pol

    monkeypatch.setattr(E, "make_policy", spy)
    mesh_path = tmp_path / "mesh.ply"
    trimesh.creation.box(extents=BOX).export(mesh_path)
    params = {"gpis": {"resolution": 16, "gpis": {"optimise": False, "max_points": 100}}}.get(policy, {})
    run_episode_from_files(mesh_path, tiny_model_path, tmp_path / "ep", run="tiny_box", policy=policy, rep=0,
                           touches=2, igr_config=TINY, sim_config=SIM, episodes={**COARSE, policy: params},
                           sim_cache_dir=tmp_path / "sim")
    assert seen == [True, True]
    assert _denormals_survive()


@pytest.mark.parametrize("listed", [False, True])
def test_variance_only_for_the_policies_that_use_it(tiny_model, box_scene, tmp_path, listed):
    """episodes.uncertainty_policies: a random episode skips the shape-sample grids (NaN variance,
    no samples) unless it is listed; the reconstruction and its occupancy are written either way."""
    settings = {"uncertainty_policies": ["actvh", "random"] if listed else ["actvh"]}
    out = tmp_path / "random" / "tiny_box" / "0"
    info = run_episode(box_scene, tiny_model, "random", out, run="tiny_box", rep=0, touches=1,
                       completion_settings=SETTINGS, settings=settings)
    u = np.load(out / "uncertainty_k0.npz")
    assert u["occupied"].any() and u["variance"].shape == (40, 40, 40)
    if listed:
        assert int(u["n_samples"]) > 1 and np.isfinite(u["variance"]).all()
        assert info["steps"][0]["max_variance"] is not None
    else:
        assert int(u["n_samples"]) == 0 and np.isnan(u["variance"]).all()
        assert info["steps"][0]["max_variance"] is None


def test_a_pair_starts_from_the_same_first_view_and_first_completion(tiny_model, box_scene, episode, tmp_path):
    """The episodes of one (run, repetition) share everything before the first policy call: the camera
    cloud and the k = 0 reconstruction are identical byte for byte, though Act-VH (shape samples from
    three chains) and random (one chain) complete differently otherwise; after it the touches differ."""
    out_a, _ = episode
    out_r = tmp_path / "random" / "tiny_box" / "0"
    run_episode(box_scene, tiny_model, "random", out_r, run="tiny_box", rep=0, touches=1, completion_settings=SETTINGS)
    assert (out_a / "cloud_k0.ply").read_bytes() == (out_r / "cloud_k0.ply").read_bytes()
    assert (out_a / "igr_k0.ply").read_bytes() == (out_r / "igr_k0.ply").read_bytes()
    ua, ur = np.load(out_a / "uncertainty_k0.npz"), np.load(out_r / "uncertainty_k0.npz")
    assert np.array_equal(ua["occupied"], ur["occupied"])
    assert int(ua["n_samples"]) == 3 and int(ur["n_samples"]) == 0  # the samples were made apart from it
    # another repetition is another draw: a different first completion
    out_1 = tmp_path / "random" / "tiny_box" / "1"
    run_episode(box_scene, tiny_model, "random", out_1, run="tiny_box", rep=1, touches=0, completion_settings=SETTINGS)
    assert (out_1 / "igr_k0.ply").read_bytes() != (out_r / "igr_k0.ply").read_bytes()


def test_actvh_runs_independent_chains_and_other_policies_one(episode):
    _, info = episode
    steps = info["steps"]
    assert all(s["completion"]["chains"] == 3 and s["shape_samples"] == 3 for s in steps)
    assert steps[0]["completion"]["shape_samples"] == "chains"


def test_the_mean_reconstruction_runs_every_chain_and_meshes_their_mean_sdf(tiny_model, box_scene, tmp_path):
    """igr.completion.reconstruction mean: a random episode (no variance) runs all three chains, chain 0 the
    same as under chain; the k = 0 occupancy is the sign of the mean of the chains' SDFs, each evaluated
    in its own frame; the mean differs from chain 0's own surface."""
    from actvh.episode.step import Camera, Cloud, chain_offsets, run_step

    out = tmp_path / "random" / "tiny_box" / "0"
    mean = SETTINGS.replace(reconstruction="mean")
    info = run_episode(box_scene, tiny_model, "random", out, run="tiny_box", rep=0, touches=0,
                       completion_settings=mean, settings=COARSE)
    assert info["steps"][0]["completion"]["chains"] == 3
    assert info["steps"][0]["shape_samples"] == 0  # random reads no variance
    points, normals = read_cloud(out / "cloud_k0.ply")
    cloud = Cloud(points, normals, np.zeros(len(points), dtype=bool))
    camera, seed = Camera(info["camera_position_m"], info["view_direction"]), info["seed"]
    res, bounds = COARSE["resolution"], 1.2
    step = run_step(tiny_model, cloud, camera, k=0, seed=seed, settings={"resolution": res, "bounds": bounds},
                    completion_settings=mean, with_variance=False)
    one = run_step(tiny_model, cloud, camera, k=0, seed=seed, settings={"resolution": res, "bounds": bounds},
                   completion_settings=SETTINGS, with_variance=False)
    c = step.completion
    assert len(c.chain_latents) == 3 and np.array_equal(c.chain_latents[0], one.completion.latent)
    offsets = chain_offsets(c)
    assert np.allclose(offsets[0], 0) and np.abs(offsets[1:]).max() > 0
    pts = igr.grid_points(res, bounds)
    sdf = np.mean([tiny_model.sdf(z, (pts - o).astype(np.float32)) for z, o in zip(c.chain_latents, offsets)], axis=0)
    assert np.array_equal(step.occupied, sdf.reshape(res, res, res) < 0)
    assert np.array_equal(np.load(out / "uncertainty_k0.npz")["occupied"], step.occupied)
    assert not np.array_equal(step.occupied, one.occupied)
    with pytest.raises(ValueError, match="igr.completion.reconstruction: 'median'"):
        run_step(tiny_model, cloud, camera, k=0, seed=seed, settings={"resolution": res, "bounds": bounds},
                 completion_settings=SETTINGS.replace(reconstruction="median"), with_variance=False)


def test_common_seed_completes_the_same_cloud_alike_at_every_step(tiny_model, box_scene, tmp_path):
    """igr.completion.common_seed: step k's completion draws with step 0's seed, so the same cloud completed
    at k = 1 and k = 2 from the same previous state gives the same latents; without it the two steps draw
    their own seeds and differ."""
    from actvh.episode.step import Camera, Cloud, CompletionState, completion_seed, run_step

    out = tmp_path / "random" / "tiny_box" / "0"
    info = run_episode(box_scene, tiny_model, "random", out, run="tiny_box", rep=0, touches=0,
                       completion_settings=SETTINGS, settings=COARSE)
    points, normals = read_cloud(out / "cloud_k0.ply")
    cloud = Cloud(points, normals, np.zeros(len(points), dtype=bool))
    camera, seed = Camera(info["camera_position_m"], info["view_direction"]), info["seed"]
    grid = {"resolution": COARSE["resolution"], "bounds": 1.2}

    def latent(cfg, k, previous=None):
        return run_step(tiny_model, cloud, camera, k=k, seed=seed, settings=grid, completion_settings=cfg,
                        previous=previous, with_variance=False).completion

    common = SETTINGS.replace(common_seed=True)
    assert completion_seed(common, seed, "complete", 2) == sub_seed(seed, "complete", 0)
    assert completion_seed(SETTINGS, seed, "complete", 2) == sub_seed(seed, "complete", 2)
    for cfg, same in ((common, True), (SETTINGS, False)):
        previous = CompletionState.from_completion(latent(cfg, 0), 0)
        z1, z2 = latent(cfg, 1, previous).latent, latent(cfg, 2, previous).latent
        assert np.array_equal(z1, z2) is same


def test_completion_normals_of_touch_points():
    pts = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0.5, 0.5, 0.001]])
    nrm = np.tile([0.0, 0.0, 1.0], (4, 1))
    mask = np.array([False, False, True, True])
    same, w = completion_normals(pts, nrm, mask, "approach")
    assert same is nrm and w is None
    same, w = completion_normals(pts, nrm, mask, "none")
    assert same is nrm and list(w) == [1, 1, 0, 0]
    _, w = completion_normals(pts, nrm, np.zeros(4, bool), "none")
    assert w is None
    with pytest.raises(ValueError, match="touch_normals"):
        completion_normals(pts, nrm, mask, "guess")


def test_the_oracle_gets_the_truth_and_tries_its_touches(tiny_model, box_scene, tmp_path):
    """Only an analysis policy (uses_ground_truth) sees the true mesh; the greedy oracle re-completes the
    cloud with each of its first candidates and ranks them by the Chamfer each would give."""
    out = tmp_path / "oracle" / "tiny_box" / "0"
    info = run_episode(box_scene, tiny_model, "oracle", out, run="tiny_box", rep=0, touches=1,
                       completion_settings=SETTINGS, settings=COARSE,
                       policy_params={"greedy_candidates": 2, "greedy_random": 1, "n_samples": 500,
                                      "reconstruction_samples": 2000})
    assert info["uses_ground_truth"] is True
    step = info["steps"][0]
    assert 0 < step["policy_info"]["greedy_tried"] <= 3
    # the trial completions' time is recorded, a part of the policy's (the run's cost counts it as completion)
    assert 0 < step["cpu_seconds_trials"] <= step["cpu_seconds_policy"]
    assert 0 < step["seconds_trials"] <= step["seconds_policy"]
    rows = list(csv.DictReader(open(out / "touches.csv")))
    assert rows and float(rows[0]["score"]) < 0  # minus the tried completion's Chamfer (mm)


def test_the_first_completion_is_read_from_the_memo_with_the_same_files(tiny_model, box_scene, tmp_path):
    """The first completion, the same for every policy of one (run, repetition), is computed by the first
    episode and read from results/memo by the next: that episode's files equal those of an episode that
    computed everything (but its times); another repetition does not meet the entry."""
    from actvh.methods._episode import _without_times
    from actvh.pipeline.memo import Memo

    memo = Memo(tmp_path / "memo")
    kw = dict(run="tiny_box", touches=1, completion_settings=SETTINGS, settings=COARSE)
    run_episode(box_scene, tiny_model, "actvh", tmp_path / "a", rep=0, memo=memo, **kw)
    assert (memo.hits, memo.misses) == (0, 1) and len(list((tmp_path / "memo").rglob("*.npz"))) == 1
    run_episode(box_scene, tiny_model, "random", tmp_path / "b", rep=0, memo=memo, **kw)
    assert (memo.hits, memo.misses) == (1, 1)
    run_episode(box_scene, tiny_model, "random", tmp_path / "plain", rep=0, **kw)
    for f in sorted((tmp_path / "plain").iterdir()):
        if f.name == "timings.csv":
            continue
        if f.name == "episode.json":
            a, b = (json.loads((d / f.name).read_text()) for d in (tmp_path / "b", tmp_path / "plain"))
            assert _without_times(a) == _without_times(b)
        else:
            assert (tmp_path / "b" / f.name).read_bytes() == f.read_bytes(), f.name
    run_episode(box_scene, tiny_model, "random", tmp_path / "rep1", rep=1, memo=memo, **kw)
    assert (memo.hits, memo.misses) == (1, 2)
