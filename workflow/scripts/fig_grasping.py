"""Snakemake adapter: Fig. 9 and its summary table (actvh.grasping.figures)."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1]))
import pandas as pd  # noqa: E402

from actvh.grasping.figures import plot_grasping, success_summary  # noqa: E402
from actvh.pipeline.logs import setup_logging  # noqa: E402

log = setup_logging(snakemake.log[0])
table = pd.read_csv(snakemake.input[0])
summary = success_summary(table)
summary.to_csv(snakemake.output.summary, index=False)
plot_grasping(table, snakemake.output.png, snakemake.output.pdf)
log.info("summary:\n%s", summary.to_string(index=False))
