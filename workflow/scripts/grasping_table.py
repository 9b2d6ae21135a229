"""Snakemake adapter: concatenate the grasp trials into results/grasping.csv."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1]))
import pandas as pd  # noqa: E402

from actvh.pipeline.logs import setup_logging  # noqa: E402
from actvh.analysis.tables import replace_table  # noqa: E402

log = setup_logging(snakemake.log[0])
table = pd.concat([pd.read_csv(f) for f in snakemake.input], ignore_index=True)
table = table.sort_values(["object", "run", "method", "touches", "rep"]).reset_index(drop=True)
lost = replace_table(table, snakemake.output[0], ["run", "rep", "method", "touches"])
if lost:
    log.warning(lost)
    print(f"WARNING {lost}", flush=True)  # on the console too
log.info("%d grasp trials, %d successes", len(table), int(table.success.sum()))
