"""Snakemake adapter: one method on every cloud of one episode (actvh.methods.evaluate_episode)."""
import os
import sys
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", str(snakemake.threads))
sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1]))
from actvh.dataset import split_run  # noqa: E402
from actvh.logs import setup_logging  # noqa: E402
from actvh.methods import evaluate_episode, get_method  # noqa: E402

log = setup_logging(snakemake.log[0])
wc = snakemake.wildcards
if os.getcwd() not in sys.path:  # user method packages live in the working directory
    sys.path.insert(0, os.getcwd())
method = get_method(wc.method, snakemake.params.method_params, snakemake.params.method_packages)
obj, rotation = split_run(wc.run)
table = evaluate_episode(
    Path(snakemake.input.episode).parent,
    method,
    Path(snakemake.output.metrics).parent,
    snakemake.params.metrics,
    ids={"policy": wc.policy, "run": wc.run, "object": obj, "rotation": rotation, "rep": wc.rep},
    seed=int(snakemake.params.metrics.get("seed", 0)),
)
log.info("%s on %s/%s/%s: %d clouds, %d ok", wc.method, wc.policy, wc.run, wc.rep, len(table),
         int((table.status == "ok").sum()))
