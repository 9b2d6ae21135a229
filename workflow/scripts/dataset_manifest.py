"""Snakemake adapter: the dataset manifest (actvh.data.dataset.write_manifest)."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1]))
from actvh.data.dataset import summary, write_manifest  # noqa: E402
from actvh.pipeline.logs import setup_logging  # noqa: E402

log = setup_logging(snakemake.log[0])
df = write_manifest(snakemake.input, snakemake.params.train, snakemake.params.test, snakemake.output[0],
                    snakemake.params.validation)
text = summary(df)
log.info("\n%s", text)
print(text)  # shown on the console too
