"""Snakemake adapter: surface samples of one object in every rotation (actvh.data.dataset.write_samples)."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1]))
from actvh.data.dataset import write_samples  # noqa: E402
from actvh.pipeline.logs import setup_logging  # noqa: E402

log = setup_logging(snakemake.log[0])
write_samples(
    Path(snakemake.input.info).parent,
    snakemake.params.rotations,
    snakemake.params.samples_per_mesh,
    snakemake.params.seed,
    snakemake.output.samples,
)
log.info("%s: %d rotations x %d samples", snakemake.wildcards.object, len(snakemake.params.rotations),
         snakemake.params.samples_per_mesh)
