"""Snakemake adapter: the policy comparison (actvh.analysis.comparison) from results/metrics.csv."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1]))
import pandas as pd  # noqa: E402

from actvh.analysis.comparison import comparison_markdown, policy_curves_figure, policy_table  # noqa: E402
from actvh.analysis.figures import save_figure  # noqa: E402
from actvh.pipeline.logs import setup_logging  # noqa: E402

log = setup_logging(snakemake.log[0])
metrics = pd.read_csv(snakemake.input[0])
metrics = metrics[metrics.policy.isin(snakemake.params.policies)]
k = int(snakemake.params.touches)
Path(snakemake.output.md).write_text(comparison_markdown(metrics, k, snakemake.params.methods))
pd.concat([policy_table(metrics, k, m).assign(method=m) for m in snakemake.params.methods]).to_csv(
    snakemake.output.csv, index=False)
save_figure(policy_curves_figure(metrics, "igr", k), Path(snakemake.output.png).with_suffix(""))
log.info("wrote %s, %s and %s from %d rows", snakemake.output.md, snakemake.output.csv, snakemake.output.png,
         len(metrics))
