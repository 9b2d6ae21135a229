"""Snakemake adapter: the summary table behind Fig. 5a (actvh.analysis.figures.summary_table)."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1]))
import pandas as pd  # noqa: E402

from actvh.analysis.figures import summary_markdown, summary_table  # noqa: E402
from actvh.pipeline.logs import setup_logging  # noqa: E402

log = setup_logging(snakemake.log[0])
table = pd.read_csv(snakemake.input[0], keep_default_na=True)
table = table[table.policy.isin(snakemake.params.policies)]
summary = summary_table(table, snakemake.params.touches)
summary.to_csv(snakemake.output.csv, index=False)
Path(snakemake.output.md).write_text(summary_markdown(summary))
log.info("%d summary rows", len(summary))
