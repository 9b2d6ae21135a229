"""The workflow's configuration checks and the dataset stage, run through snakemake."""

import json

import numpy as np
import re

import pandas as pd
import pytest
import trimesh

from workflow_utils import run_snakemake


def _tiny(tmp_path, **extra):
    box = trimesh.creation.box(extents=(0.08, 0.05, 0.03))
    box.export(tmp_path / "box.stl")
    cfg = {
        "train_objects": ["013_apple", "my_box"],
        "test_objects": ["014_lemon", "014_lemon@y90"],
        "custom_objects": {"my_box": "box.stl"},
        "dataset": {"samples_per_mesh": 300, "rotations": ["r0", "x90"], "manifest_objects": "split"},
    }
    cfg.update(extra)
    return cfg


@pytest.mark.parametrize(
    "change, message",
    [
        ({"no_such_key": 1}, "no_such_key"),
        ({"dataset": {"samples_per_mesh": "many"}}, "samples_per_mesh"),
        ({"train_objects": ["013_apple", "065-a_cups"], "test_objects": ["065-h_cups"]},
         "train_objects: '065-a_cups' is of the family '065'"),
        ({"test_objects": ["999_nothing"]}, "test_objects: unknown object '999_nothing'"),
        ({"test_objects": ["014_lemon@y45"]}, "014_lemon@y45"),
        ({"custom_objects": {"ghost": "ghost.stl"}}, "custom_objects.ghost: mesh file 'ghost.stl' does not exist"),
        ({"igr": {"pretrained": "models/none.pt"}}, "igr.pretrained: checkpoint 'models/none.pt' does not exist"),
        ({"policies": []}, "Failed validating 'minItems' in schema['properties']['policies']"),
        ({"methods": ["bpa", "hull"], "grasping": {"methods": ["hull"]}}, "methods: ['bpa', 'hull'] lack 'igr'"),
        # the README's tips combined: the quick config's small network with the shipped checkpoint
        ({"igr": {"pretrained": "models/igr_default/model.pt", "width": 128}}, "igr.width: checkpoint 192, config 128"),
    ],
)
def test_bad_config_stops_before_any_job(tmp_path, change, message):
    res = run_snakemake(tmp_path, _tiny(tmp_path, **change), "-n", timeout=120)
    assert res.returncode != 0
    assert message in res.stdout + res.stderr
    assert not (tmp_path / "results").exists()


def test_dry_run_plans_a_job_per_object(tmp_path):
    res = run_snakemake(tmp_path, _tiny(tmp_path), "-n", "results/dataset/manifest.csv", timeout=120)
    assert res.returncode == 0, res.stderr
    # 013_apple, my_box, 014_lemon: the manifest covers the split only here.
    assert "prepare_object        3" in res.stdout or "prepare_object 3" in " ".join(res.stdout.split())


def test_pretrained_with_directory_plans_no_training(tmp_path, repo):
    """The README's tips combined: --directory elsewhere and igr.pretrained: models/igr_default/model.pt
    (relative, not in that directory): the workflow folder's checkpoint is used, nothing is trained."""
    cfg = _tiny(tmp_path, igr={"pretrained": "models/igr_default/model.pt"})
    res = run_snakemake(tmp_path, cfg, "-n", timeout=300)
    assert res.returncode == 0, (res.stdout + res.stderr)[-3000:]
    assert "train_igr" not in res.stdout and "rule episode:" in res.stdout
    assert str(repo / "models" / "igr_default" / "model.pt") in res.stdout


@pytest.mark.slow
def test_dataset_stage_end_to_end(tmp_path):
    targets = ["results/dataset/manifest.csv", "results/dataset/my_box/samples.npz",
               "results/dataset/014_lemon/samples.npz"]
    res = run_snakemake(tmp_path, _tiny(tmp_path), *targets, timeout=600)
    assert res.returncode == 0, res.stderr[-3000:]
    df = pd.read_csv(tmp_path / "results/dataset/manifest.csv")
    assert set(df["object"]) == {"013_apple", "my_box", "014_lemon"}
    assert (df["status"] == "ok").all() and df["watertight"].all()
    assert dict(zip(df["object"], df["split"])) == {"013_apple": "train", "my_box": "train", "014_lemon": "test"}
    box = df.set_index("object").loc["my_box"]
    assert (box["extent_x_m"], box["extent_y_m"], box["extent_z_m"]) == pytest.approx((0.08, 0.05, 0.03))
    data = np.load(tmp_path / "results/dataset/my_box/samples.npz")
    assert data["points"].shape == (2, 300, 3)
    assert np.abs(data["points"]).max() <= 1 + 1e-5
    info = json.loads((tmp_path / "results/dataset/014_lemon/info.json").read_text())
    assert info["source"] == "ycb" and info["family"] == "014"
    for name in ("prepare", "sample"):
        assert (tmp_path / f"results/logs/dataset/my_box.{name}.log").stat().st_size > 0
        assert (tmp_path / f"results/benchmarks/dataset/my_box.{name}.tsv").exists()
    # Rerunning is a no-op: nothing is redone.
    again = run_snakemake(tmp_path, _tiny(tmp_path), *targets, timeout=300)
    assert again.returncode == 0 and "Nothing to be done" in again.stdout + again.stderr


def test_slurm_profile_is_accepted(tmp_path, repo):
    res = run_snakemake(tmp_path, _tiny(tmp_path), "-n", "--profile", str(repo / "profiles" / "slurm"),
                        "results/dataset/manifest.csv", timeout=120)
    assert res.returncode == 0, res.stderr[-2000:]
    assert "prepare_object" in res.stdout


def test_slurm_profile_plans_every_job_with_resources(tmp_path, repo):
    """The whole DAG under the SLURM profile: every job states mem_mb and runtime, and training asks
    for a GPU when igr.device is cuda (what the executor turns into sbatch --mem, --time, --gpus)."""
    cfg = _tiny(tmp_path, igr={"device": "cuda"}, repetitions=1, grasping={"objects": ["014_lemon"], "repetitions": 1},
                long_exploration={"runs": ["014_lemon"]})
    res = run_snakemake(tmp_path, cfg, "-n", "--profile", str(repo / "profiles" / "slurm"), timeout=300)
    assert res.returncode == 0, (res.stdout + res.stderr)[-3000:]
    blocks = [b for b in re.split(r"\n(?=(?:local)?rule \w+:)", res.stdout) if re.match(r"(local)?rule \w+:", b)]
    rules = {re.match(r"(?:local)?rule (\w+):", b).group(1) for b in blocks}
    assert {"train_igr", "episode", "reconstruct_episode", "grasp_episode", "metrics_table"} <= rules
    for block in blocks:
        # `all` has no action and `method_code` is a local rule (it writes one small JSON): Snakemake runs
        # them in its own process, never submits them (under the profile, without default resources, the
        # dry run prints them as `rule all:` / `rule method_code:` with only tmpdir)
        if block.startswith(("localrule", "rule all:", "rule method_code:")):
            continue
        resources = re.search(r"resources: (.*)", block).group(1)
        assert "mem_mb=" in resources and "runtime=" in resources, block[:300]
    train = next(b for b in blocks if b.startswith("rule train_igr:"))
    assert "gpu=1" in re.search(r"resources: (.*)", train).group(1)
    # the long exploration (a variant of the episode rule): its own folder, 50 touches, its own time limit
    long = next(b for b in blocks if b.startswith("rule long_episode:"))
    assert "policy=actvh_long" in long and "cloud_k50.ply" in long and "cloud_k51.ply" not in long
    assert "runtime=40" in re.search(r"resources: (.*)", long).group(1)


@pytest.mark.slow
def test_excluded_test_objects_get_no_episode_and_the_console_says_why(tmp_path):
    """An open bowl and a box in millimetres as test objects: the dataset stage excludes both, their
    episodes stop before any work with the manifest's reason, and that reason is on the console
    (not only in the job's log); nothing is scored."""
    bowl = trimesh.creation.icosphere(subdivisions=2, radius=0.04)
    bowl.update_faces(bowl.triangles_center[:, 2] < 0.03)
    bowl.export(tmp_path / "bowl.stl")
    trimesh.creation.box(extents=(200, 100, 50)).export(tmp_path / "box_mm.stl")
    cfg = {"train_objects": ["013_apple"], "test_objects": ["open_bowl", "box_mm"],
           "custom_objects": {"open_bowl": "bowl.stl", "box_mm": "box_mm.stl"},
           "dataset": {"manifest_objects": "split"}, "repetitions": 1, "policies": ["random"],
           "figures": {"mesh_policy": "random"}, "grasping": {"policy": "random"},
           "igr": {"pretrained": "models/igr_default/model.pt"}, "sim": {"collision": {"method": "hull"}}}
    targets = [f"results/episodes/random/{run}/0/episode.json" for run in ("open_bowl", "box_mm")]
    res = run_snakemake(tmp_path, cfg, *targets, timeout=900)
    out = res.stdout + res.stderr
    assert res.returncode != 0
    assert "was excluded by cleaning and cannot be used in test_objects (run 'open_bowl')" in out, out[-3000:]
    assert "not watertight" in out
    assert "millimetres: scale the mesh by 0.001" in out
    assert "ERROR ObjectError: object 'box_mm'" in out  # the script's one-line reason
    assert not list((tmp_path / "results").glob("episodes/random/*/0/*.ply"))
    assert not (tmp_path / "results" / "reconstructions").exists()
