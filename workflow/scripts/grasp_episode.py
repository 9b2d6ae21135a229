"""Snakemake adapter: grasp trials of one method on one episode (actvh.grasping.experiment)."""
import os
import sys
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", str(snakemake.threads))
sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1]))
import trimesh  # noqa: E402

from actvh.data import episode_files as files  # noqa: E402
from actvh.data.dataset import split_run  # noqa: E402
from actvh.grasping.experiment import collision_parts_for, grasp_episode  # noqa: E402
from actvh.pipeline.logs import setup_logging  # noqa: E402

log = setup_logging(snakemake.log[0])
wc = snakemake.wildcards
obj, rotation = split_run(wc.run)
episode_dir = Path(snakemake.input.episode).parent
object_world = trimesh.load(episode_dir / files.OBJECT_WORLD, force="mesh")
parts = None  # execution.collision: hull
if snakemake.params.execution.get("collision", "decompose") == "decompose":
    parts = collision_parts_for(object_world, trimesh.load(snakemake.input.mesh, force="mesh"),
                                Path(snakemake.input.collision).parent, rotation, snakemake.params.sim,
                                name=wc.run)
table = grasp_episode(
    Path(snakemake.input.reconstructions).parent,
    episode_dir / files.OBJECT_WORLD,
    run=wc.run, rep=wc.rep, method=wc.method, touches=snakemake.params.touches,
    planner=dict(snakemake.params.planner), execution=dict(snakemake.params.execution),
    sim_config=dict(snakemake.params.sim), collision_parts=parts, out_csv=snakemake.output[0],
)
log.info("%s/%s %s: %d of %d grasps held", wc.run, wc.rep, wc.method, int(table.success.sum()), len(table))
