"""Snakemake adapter: Fig. 5a / Fig. 8 (actvh.analysis.figures.plot_touch_curves) from results/metrics.csv."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1]))
import pandas as pd  # noqa: E402

from actvh.analysis.figures import plot_touch_curves  # noqa: E402
from actvh.pipeline.logs import setup_logging  # noqa: E402

log = setup_logging(snakemake.log[0])
table = pd.read_csv(snakemake.input[0], keep_default_na=True)
table = table[table.policy.isin(snakemake.params.policies) & table.method.isin(snakemake.params.methods)]
paths = plot_touch_curves(table, Path(snakemake.output.png).with_suffix(""), snakemake.params.max_touches,
                          snakemake.params.spread, title=snakemake.params.get("title"),
                          policies=list(snakemake.params.policies), methods=list(snakemake.params.methods))
log.info("wrote %s from %d rows", paths, len(table))
