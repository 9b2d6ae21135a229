"""Snakemake adapter: train the IGR shape prior (actvh.igr.train.train)."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1]))
import torch  # noqa: E402

from actvh.igr.train import train, write_model_info  # noqa: E402
from actvh.pipeline.logs import setup_logging  # noqa: E402

log = setup_logging(snakemake.log[0])
torch.set_num_threads(snakemake.threads)
ckpt = train(
    snakemake.input.samples,
    # checkpoint spacing is bookkeeping, not a param (it would rerun the training)
    {**snakemake.params.igr, "checkpoint_every": snakemake.config["igr"]["checkpoint_every"]},
    snakemake.output.model,
    loss_csv=snakemake.output.loss_csv,
    loss_png=snakemake.output.loss_png,
)
write_model_info(ckpt, snakemake.output.info, repo_dir=Path(snakemake.scriptdir).parents[1],
                 threads=snakemake.threads)
