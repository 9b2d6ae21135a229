"""The simulator rules (workflow/rules/sim.smk) run through snakemake on a custom box."""

import json
import subprocess
import sys

import pandas as pd
import pytest
import trimesh
import yaml

from workflow_utils import REPO


@pytest.mark.slow
def test_sim_rules_write_the_cache_the_checks_and_the_pictures(tmp_path):
    trimesh.creation.box(extents=(0.08, 0.12, 0.15)).export(tmp_path / "box.stl")
    cfg = {"train_objects": ["013_apple"], "test_objects": ["my_box", "my_box@x90"],
           "custom_objects": {"my_box": "box.stl"},
           "dataset": {"samples_per_mesh": 300, "rotations": ["r0"], "manifest_objects": "split"}}
    (tmp_path / "config.yaml").write_text(yaml.safe_dump(cfg))
    # the repository's Snakefile once it includes sim.smk; until then a wrapper that does
    snakefile = REPO / "Snakefile"
    if "sim.smk" not in snakefile.read_text():
        snakefile = tmp_path / "Snakefile"
        snakefile.write_text(
            f'configfile: "{REPO / "config/config.yaml"}"\n'
            f'include: "{REPO / "workflow/rules/common.smk"}"\n'
            f'include: "{REPO / "workflow/rules/dataset.smk"}"\n'
            f'include: "{REPO / "workflow/rules/sim.smk"}"\n')
    cmd = [sys.executable, "-m", "snakemake", "-s", str(snakefile), "--directory", str(tmp_path),
           "--configfile", str(tmp_path / "config.yaml"), "--cores", "2", "results/sim/scene_checks.csv"]
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=900, cwd=tmp_path)
    assert res.returncode == 0, res.stderr[-3000:]
    meta = json.loads((tmp_path / "results/sim/my_box/collision.json").read_text())
    assert meta["parts"] >= 1
    table = pd.read_csv(tmp_path / "results/sim/scene_checks.csv")
    assert set(table.run) == {"my_box", "my_box@x90"}
    side = table[(table.run == "my_box") & (table.probe == "robot_side")].iloc[0]
    assert side.outcome == "contact" and side.error_mm < 5
    assert (table[table.probe == "top"].outcome == "contact").all()
    for run in ("my_box", "my_box@x90"):
        for kind in ("camera", "touch"):
            png = tmp_path / f"results/figures/sim/{run}_{kind}.png"
            assert png.stat().st_size > 10_000
