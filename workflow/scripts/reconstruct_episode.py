"""Snakemake adapter: every configured method on every cloud of one episode (actvh.methods.evaluate_episode_methods)."""
import os
import resource
import sys
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", str(snakemake.threads))
sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1]))
from actvh.data.dataset import split_run  # noqa: E402
from actvh.pipeline.logs import setup_logging  # noqa: E402
from actvh.methods import evaluate_episode_methods, get_method  # noqa: E402
from actvh.pipeline.memo import Memo  # noqa: E402

log = setup_logging(snakemake.log[0])
wc = snakemake.wildcards
if os.getcwd() not in sys.path:  # user method packages live in the working directory
    sys.path.insert(0, os.getcwd())
params = snakemake.params
methods = [get_method(name, params.method_params.get(name, {}), params.method_packages) for name in params.methods]
out_root = Path(snakemake.output.metrics[0]).parent.parent
obj, rotation = split_run(wc.run)
table = evaluate_episode_methods(
    Path(snakemake.input.episode).parent,
    methods,
    out_root,
    params.metrics,
    ids={"policy": wc.policy, "run": wc.run, "object": obj, "rotation": rotation, "rep": wc.rep},
    seed=int(params.metrics.get("seed", 0)),
    # results/memo beside results/reconstructions: the camera cloud's results, which other episodes share
    memo=Memo(Path(snakemake.output.metrics[0]).parents[5] / "memo"),
)
log.info("%s/%s/%s: %d methods, %d clouds each, %d rows ok of %d", wc.policy, wc.run, wc.rep, len(methods),
         len(table) // max(1, len(methods)), int((table.status == "ok").sum()), len(table))
ru = resource.getrusage(resource.RUSAGE_SELF)
log.info("process CPU %.2f s (start-up, reconstructions, metrics, files)", ru.ru_utime + ru.ru_stime)
