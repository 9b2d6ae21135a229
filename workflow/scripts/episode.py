"""Snakemake adapter: one touch episode (actvh.episode.run.run_episode_from_files)."""
import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1]))
if os.getcwd() not in sys.path:  # user policy packages (policy_packages) live in the working directory
    sys.path.insert(1, os.getcwd())
import torch  # noqa: E402

from actvh.episode.run import run_episode_from_files  # noqa: E402
from actvh.pipeline.logs import setup_logging  # noqa: E402

setup_logging(snakemake.log[0])
torch.set_num_threads(snakemake.threads)
run_episode_from_files(
    snakemake.input.mesh,
    snakemake.input.model,
    Path(snakemake.output.episode).parent,
    run=snakemake.wildcards.run,
    policy=snakemake.params.policy,
    rep=int(snakemake.wildcards.rep),
    touches=int(snakemake.params.touches),
    igr_config=dict(snakemake.params.igr),
    sim_config=dict(snakemake.params.sim),
    episodes=dict(snakemake.params.episodes),
    sim_cache_dir=snakemake.params.sim_cache,
    info_path=snakemake.input.info,
    # results/memo beside results/episodes: the first completion every policy of this run shares
    memo_dir=Path(snakemake.output.episode).parents[4] / "memo",
)
