"""Snakemake adapter: concatenate the per-episode metrics.csv into results/metrics.csv."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1]))
from actvh.pipeline.logs import setup_logging  # noqa: E402
from actvh.methods import collect_metrics  # noqa: E402
from actvh.analysis.tables import replace_table  # noqa: E402

log = setup_logging(snakemake.log[0])
table = collect_metrics(list(snakemake.input))
lost = replace_table(table, snakemake.output[0], ["policy", "run", "rep", "method", "touches"])
if lost:
    log.warning(lost)
    print(f"WARNING {lost}", flush=True)  # on the console too
log.info("%d rows, %d not ok", len(table), int((table.status != "ok").sum()))
