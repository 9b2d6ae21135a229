"""Snakemake adapter: Fig. 7, IGR after each touch for one object (actvh.analysis.figures.plot_sequence)."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1]))
from actvh.analysis.figures import plot_sequence  # noqa: E402
from actvh.pipeline.logs import setup_logging  # noqa: E402

log = setup_logging(snakemake.log[0])
paths = plot_sequence(Path(snakemake.input.episode).parent, Path(snakemake.input.metrics).parent,
                      Path(snakemake.output.png).with_suffix(""), run=snakemake.params.run,
                      max_faces=snakemake.params.max_faces)
log.info("wrote %s", paths)
