"""Snakemake adapter: Fig. 6, every method's reconstruction for three objects (figures.plot_mesh_grid)."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1]))
from actvh.data.episode_files import reconstruction_dir  # noqa: E402
from actvh.analysis.figures import plot_mesh_grid  # noqa: E402
from actvh.pipeline.logs import setup_logging  # noqa: E402

log = setup_logging(snakemake.log[0])
episodes = [Path(p).parent for p in snakemake.input.episodes]
rows = [{"run": run, "episode_dir": ep, "reconstruction_dir": reconstruction_dir(ep)}
        for run, ep in zip(snakemake.params.runs, episodes)]
paths = plot_mesh_grid(rows, list(snakemake.params.methods), Path(snakemake.output.png).with_suffix(""),
                       k=snakemake.params.touches, max_faces=snakemake.params.max_faces)
log.info("wrote %s", paths)
