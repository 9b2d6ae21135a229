"""Rerun triggers: a finished run replans exactly the jobs whose result a config change affects.

The finished run is made without running a job (tests/workflow_utils.fake_finished_run: every
output created empty, then ``snakemake --touch --forceall`` records the provenance); each change is
then a dry run.
"""

import copy

import pytest
import trimesh

from actvh.pipeline import provenance
from workflow_utils import fake_finished_run, planned_jobs, run_snakemake

BASE = {
    "train_objects": ["013_apple", "my_box"],
    "test_objects": ["014_lemon", "014_lemon@y90"],
    "custom_objects": {"my_box": "box.stl"},
    "dataset": {"samples_per_mesh": 300, "rotations": ["r0", "x90"], "manifest_objects": "split"},
    "repetitions": 1, "touches": 2,
    "grasping": {"objects": ["014_lemon"], "repetitions": 1, "touches": [0, 2]},
    "figures": {"curve_touches": 2, "summary_touches": [0, 2], "mesh_touches": 2},
    "long_exploration": {"runs": []},
}
DOWNSTREAM = {"metrics_table", "summary_table", "fig_touch_curves", "fig_meshes", "fig_igr_sequence",
              "compare_policies", "grasp_episode", "grasping_table", "fig_grasping", "run_cost", "all"}


def _merge(base, change):
    out = copy.deepcopy(base)
    for k, v in change.items():
        out[k] = _merge(out.get(k, {}), v) if isinstance(v, dict) else v
    return out


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    work = tmp_path_factory.mktemp("finished")
    trimesh.creation.box(extents=(0.08, 0.05, 0.03)).export(work / "box.stl")
    fake_finished_run(work, BASE)
    return work


def _plan(work, change):
    res = run_snakemake(work, _merge(BASE, change), "-n", timeout=300)
    assert res.returncode == 0, (res.stdout + res.stderr)[-3000:]
    assert "missing provenance" not in res.stdout + res.stderr, (res.stdout + res.stderr)[-2000:]
    return planned_jobs(res.stdout)


@pytest.mark.slow
@pytest.mark.parametrize("change, expected", [
    # resources and bookkeeping rerun nothing
    ({"resources": {"episode": {"threads": 2, "mem_mb": 2000, "runtime_min": 60},
                    "train_igr": {"threads": 2, "mem_mb": 3000, "runtime_min": 100},
                    "reconstruct_episode": {"mem_mb": 5000}},
      "igr": {"checkpoint_every": 3}}, {}),
    # the case: one touch more -> every episode (3 policies x 2 runs) and all after it, no dataset/training
    ({"touches": 3}, {"episode": 6, "reconstruct_episode": 6}),
    # a completion setting or the episodes' seed -> every episode
    ({"igr": {"completion": {"steps_after_touch": 90}}}, {"episode": 6, "reconstruct_episode": 6}),
    ({"episodes": {"seed": 1}}, {"episode": 6, "reconstruct_episode": 6}),
    # a setting of one policy -> that policy's 2 episodes only
    ({"episodes": {"actvh": {"bandwidth_voxels": 3.0}}}, {"episode": 2, "reconstruct_episode": 2}),
    # a method's parameter -> the evaluations, not the episodes
    ({"method_params": {"bpa": {"radius_factor": 2.5}}}, {"reconstruct_episode": 6}),
])
def test_a_change_replans_exactly_the_affected_jobs(finished, change, expected):
    plan = _plan(finished, change)
    if not expected:
        assert plan == {}
        return
    upstream = {rule: n for rule, n in plan.items() if rule not in DOWNSTREAM}
    assert upstream == expected
    assert {"metrics_table", "all"} <= set(plan)


SIX = ["igr", "bpa", "poisson", "hull", "alpha", "gpis"]


@pytest.mark.slow
@pytest.mark.parametrize("change, expected", [
    # a setting of the grasped policy: its episodes and their grasps
    ({"episodes": {"actvh": {"candidates": "variance"}}}, {"episode": 2, "reconstruct_episode": 2,
                                                           "grasp_episode": 2}),
    # adding a method: every evaluation job (each keeps the other methods' files), no grasp job
    ({"methods": SIX + ["alpha_3cm"], "method_params": {"alpha_3cm": {"module": "alpha", "alpha": 0.03}}},
     {"reconstruct_episode": 6, "grasp_episode": 0}),
    ({"method_params": {"bpa": {"radius_factor": 2.5}}}, {"reconstruct_episode": 6, "grasp_episode": 0}),
    # what the grasped methods' meshes depend on: their evaluation's seed, the episode
    ({"metrics": {"seed": 1}}, {"reconstruct_episode": 6, "grasp_episode": 2}),
    ({"touches": 3}, {"episode": 6, "reconstruct_episode": 6, "grasp_episode": 2}),
])
def test_grasping_reruns_only_when_its_methods_meshes_change(finished, change, expected):
    plan = _plan(finished, change)
    got = {rule: plan.get(rule, 0) for rule in expected}
    assert got == expected
    if not expected:
        assert plan == {}


def test_method_code_follows_the_module_and_its_settings():
    a = provenance.method_code("alpha", {}, [], {})
    assert a["source"] and a["source"] == provenance.method_code("alpha_3cm", {"alpha_3cm": {"module": "alpha"}},
                                                                   [], {})["source"]
    assert a != provenance.method_code("alpha", {"alpha": {"alpha": 0.03}}, [], {})
    assert a["source"] != provenance.method_code("hull", {}, [], {})["source"]
    assert provenance.method_code("nope", {}, [], {})["source"] == ""


def test_method_code_counts_the_library_modules_a_method_imports(tmp_path, monkeypatch):
    """A change to shape/gpis.py reruns the GPIS method (its fingerprint holds that file's sha256), not the
    methods that import no library module (their fingerprints have no ``uses``)."""
    from pathlib import Path

    from actvh.data.assets import sha256_file

    root = Path(provenance.__file__).parents[1]
    gpis = provenance.method_code("gpis", {}, [], {})
    assert set(gpis["uses"]) == {"shape/gpis.py", "core/frame.py"}  # core/frame.py: through shape/gpis.py
    assert gpis["uses"]["shape/gpis.py"] == sha256_file(root / "shape" / "gpis.py")
    assert "uses" not in provenance.method_code("hull", {}, [], {})
    assert "data/episode_files.py" not in provenance.method_code("igr", {}, [], {})["uses"]  # in EVALUATION_CODE
    pkg = tmp_path / "my_methods"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "mine.py").write_text("import numpy\nfrom actvh.shape import gpis\nfrom actvh.methods import MethodFailed\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    assert provenance.method_code("mine", {}, ["my_methods"], {})["uses"] == gpis["uses"]


def test_episode_params_hold_the_science_and_no_resources():
    episodes = {"seed": 3, "threads": 2, "mem_mb": 10, "runtime_min": 5, "uncertainty_policies": ["actvh"],
                "actvh": {"bandwidth_voxels": 2.0}, "random": {"n_faces": 5}, "gpis": {}}
    a = provenance.episode_params(episodes, "actvh")
    r = provenance.episode_params(episodes, "random")
    assert a == {"seed": 3, "uncertainty_policies": ["actvh"], "actvh": {"bandwidth_voxels": 2.0}}
    assert r == {"seed": 3, "uncertainty_policies": [], "random": {"n_faces": 5}}
    igr = {"width": 8, "epochs": 3, "threads": 2, "mem_mb": 1, "runtime_min": 1, "checkpoint_every": 1,
           "pretrained": None, "local_sigma": 0.02, "completion": {"steps": 7}}
    assert provenance.igr_episode_params(igr) == {"width": 8, "local_sigma": 0.02, "completion": {"steps": 7}}
    assert provenance.igr_training_params(igr) == {"width": 8, "epochs": 3, "local_sigma": 0.02}
    # how the episodes evaluate the network: their params at every value, never training's
    fast = {**igr, "blas": "auto", "grid": "band"}
    assert provenance.igr_episode_params(fast) == {"width": 8, "local_sigma": 0.02, "blas": "auto", "grid": "band",
                                                   "completion": {"steps": 7}}
    dense = {**igr, "blas": "torch", "grid": "dense"}
    assert provenance.igr_episode_params(dense) != provenance.igr_episode_params(fast)
    assert provenance.igr_training_params(fast) == provenance.igr_training_params(igr)
    # every setting of a policy's block and of the completion, also at its default
    evidence = {"candidates": "evidence"}
    assert provenance.episode_params({"actvh": evidence}, "actvh")["actvh"] == evidence
    assert provenance.igr_episode_params({"completion": {"free_space_region": "all"}})["completion"] == \
        {"free_space_region": "all"}


def test_the_network_keys_agree_with_the_network():
    from actvh.igr.network import NETWORK_KEYS

    assert provenance.IGR_NETWORK_KEYS == NETWORK_KEYS


@pytest.mark.slow
def test_a_smaller_metrics_table_is_reported_and_the_previous_one_kept(finished, tmp_path):
    """policies [actvh, random, gpis] -> [actvh] after a finished run: results/metrics.csv is rebuilt
    from the actvh episodes only; the console says which rows are left out and the previous table
    stays as metrics.previous.csv (nothing computed is lost)."""
    import shutil

    import pandas as pd

    work = tmp_path / "run"
    shutil.copytree(finished, work, symlinks=True)
    for f in (work / "results" / "reconstructions").glob("*/*/*/*/metrics.csv"):
        policy, run, rep, method = f.parts[-5:-1]
        pd.DataFrame({"policy": policy, "run": run, "object": run.split("@")[0], "rotation": "r0", "rep": rep,
                      "method": method, "touches": [0, 1, 2], "chamfer_mm": 1.0, "jaccard": 0.5, "status": "ok",
                      "reason": "", "seconds": 0.1, "n_points": 10, "n_faces": 4,
                      "mesh": "k0.ply"}).to_csv(f, index=False)
    full = run_snakemake(work, BASE, "results/metrics.csv", timeout=600)
    assert full.returncode == 0, (full.stdout + full.stderr)[-3000:]
    assert len(pd.read_csv(work / "results" / "metrics.csv")) == 3 * 2 * 6 * 3  # policies x runs x methods x k
    fewer = run_snakemake(work, _merge(BASE, {"policies": ["actvh"]}), "results/metrics.csv", timeout=600)
    assert fewer.returncode == 0, (fewer.stdout + fewer.stderr)[-3000:]
    out = fewer.stdout + fewer.stderr
    assert "WARNING results/metrics.csv: 36 rows replace 108; 72 rows" in out
    assert "gpis/014_lemon/0/alpha/0" in out  # the first of the groups left out, sorted
    assert len(pd.read_csv(work / "results" / "metrics.csv")) == 36
    assert len(pd.read_csv(work / "results" / "metrics.previous.csv")) == 108


def test_resources_are_their_own_block_and_a_key_that_no_longer_exists_is_named(tmp_path):
    from actvh.pipeline.config_check import ConfigError, load_config

    old = tmp_path / "old.yaml"
    old.write_text("igr: {threads: 2}\n")
    with pytest.raises(ConfigError, match=r"igr: Additional properties are not allowed \('threads' was unexpected\)"):
        load_config(old, workflow=False)
    cfg = load_config(None, workflow=False)
    assert cfg["resources"]["episode"] == {"threads": 1, "mem_mb": 3000, "runtime_min": 30}
    assert cfg["resources"]["train_igr"]["runtime_min"] == 90 and "threads" not in cfg["igr"]



def test_an_episode_fingerprint_follows_the_library_modules_its_method_imports(monkeypatch):
    """A forced rerun recomputes GPIS when shape/gpis.py changed (its kept results are not restored); the hull,
    which imports no library module, keeps its fingerprint."""
    from actvh.methods import _episode, get_method

    args = ({"cloud_k0.ply": "abc"}, {"chamfer_samples": 10}, {"policy": "actvh"}, 0)
    gpis, hull = get_method("gpis"), get_method("hull")
    before = _episode.method_fingerprint(gpis, *args), _episode.method_fingerprint(hull, *args)
    real = provenance.sha256_file
    monkeypatch.setattr(provenance, "sha256_file",
                        lambda path: "edited" if str(path).endswith("shape/gpis.py") else real(path))
    assert _episode.method_fingerprint(gpis, *args) != before[0]
    assert _episode.method_fingerprint(hull, *args) == before[1]
