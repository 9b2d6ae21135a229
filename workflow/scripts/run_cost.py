"""Snakemake adapter: where the run's time went (actvh.analysis.run_account), from results/ once the rest is made."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1]))
import pandas as pd  # noqa: E402

from actvh.igr.precision import TIMING_FLAGS, cpu_flags  # noqa: E402
from actvh.pipeline.logs import setup_logging  # noqa: E402
from actvh.analysis.run_account import cost_markdown, cost_tables  # noqa: E402

log = setup_logging(snakemake.log[0])
tables = cost_tables(Path("results"), snakemake.params.long_folder)
flags = " ".join(f for f in TIMING_FLAGS if f in cpu_flags(names=TIMING_FLAGS)) or "none of " + " ".join(TIMING_FLAGS)
Path(snakemake.output.md).write_text(cost_markdown(tables, flags))
pd.concat({name: t.reset_index() for name, t in tables.items()}, names=["table"]).reset_index(level=0).to_csv(
    snakemake.output.csv, index=False)
log.info("wrote %s and %s: %d jobs", snakemake.output.md, snakemake.output.csv, int(tables["rules"].jobs.sum()))
