"""Snakemake adapter: the cached convex decomposition of one object (actvh.sim.collision)."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1]))
from actvh.data.dataset import load_clean_mesh  # noqa: E402
from actvh.pipeline.logs import setup_logging  # noqa: E402
from actvh.sim.collision import load_or_compute  # noqa: E402

log = setup_logging(snakemake.log[0])
mesh = load_clean_mesh(Path(snakemake.input.mesh).parent)
parts, info = load_or_compute(mesh, Path(snakemake.output.npz).parent, snakemake.params.collision)
log.info("%s: %d convex parts (%s, %.1f s, cached %s)", snakemake.wildcards.object, len(parts),
         info["params"]["method"], info["seconds"], info["cached"])
