"""Snakemake adapter: build one test run's scene, capture, probe touches, pictures (actvh.sim.report)."""
import os
import sys
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")  # offscreen pictures; must precede the mujoco import
sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1]))
from actvh.data.dataset import load_clean_mesh  # noqa: E402
from actvh.pipeline.logs import setup_logging  # noqa: E402
from actvh.sim.report import scene_check  # noqa: E402

log = setup_logging(snakemake.log[0])
mesh = load_clean_mesh(Path(snakemake.input.mesh).parent)
out = scene_check(mesh, snakemake.wildcards.run, snakemake.params.sim, Path(snakemake.input.collision).parent,
                  snakemake.output.json, snakemake.output.camera, snakemake.output.touch)
log.info("%s: built in %.2f s, capture %.2f s (%d points)", out["run"], out["build_seconds"],
         out["capture_seconds"], out["cloud_points"])
