"""What one cloud's evaluation costs, per method, as the cloud grows with the touches (run by hand).

    python benchmarks/bench_evaluation.py EPISODE_DIR [--touches 5 20 50] [--config config/config.yaml]

EPISODE_DIR is a finished episode (``results/episodes/<policy>/<run>/<rep>``, e.g. a long exploration's
for 50 touches). Each configured method (``methods:``, with its ``method_params``) reconstructs the clouds
after the given touch counts and is scored as the evaluation job scores it (``metrics``), on one thread, in
a temporary folder; the episode's files are not changed. Prints per method and cloud the cloud's size, the
reconstruction's seconds (wall) and the scoring's (Chamfer and Jaccard), and per touch count the sum over
the methods: the evaluation of an n-touch episode costs about the sum over its n + 1 clouds.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("episode", type=Path)
    ap.add_argument("--touches", type=int, nargs="+", default=[5, 20, 50])
    ap.add_argument("--config", nargs="+", default=[str(REPO / "config/config.yaml")])
    args = ap.parse_args(argv)

    import pandas as pd
    import yaml
    from snakemake.utils import update_config, validate

    from actvh.core import metrics as M
    from actvh.methods import EpisodeInputs, evaluate_episode, get_method

    cfg: dict = {}
    for path in args.config:
        update_config(cfg, yaml.safe_load(Path(path).read_text()) or {})
    validate(cfg, str(REPO / "workflow/schemas/config.schema.yaml"), set_default=True)
    params = M.metric_params(cfg["metrics"])
    inputs = EpisodeInputs(args.episode, params)
    inputs.points  # the true mesh's samples, drawn once, as in the job
    timed_metrics = M.evaluate

    def evaluate(*a, **k):  # the scoring's seconds, apart from the reconstruction's
        t0 = time.perf_counter()
        try:
            return timed_metrics(*a, **k)
        finally:
            scoring.append(time.perf_counter() - t0)

    M.evaluate = evaluate
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for name in cfg["methods"]:
            method = get_method(name, cfg["method_params"].get(name, {}), cfg.get("method_packages", []))
            for n in args.touches:
                scoring: list[float] = []
                table = evaluate_episode(args.episode, method, Path(tmp) / name, params, seed=int(params["seed"]),
                                         ks=[n], inputs=inputs)
                row = table.iloc[0]
                rows.append({"method": name, "touches": n, "n_points": int(row.n_points), "status": row.status,
                             "reconstruction_s": float(row.seconds), "scoring_s": sum(scoring)})
    out = pd.DataFrame(rows)
    out["total_s"] = out.reconstruction_s + out.scoring_s
    pd.set_option("display.width", 160)
    print(f"# {args.episode}, one thread; seconds are wall")
    print(out.round(3).to_string(index=False))
    print("\nper cloud, all methods (seconds):")
    print(out.groupby("touches")[["reconstruction_s", "scoring_s", "total_s"]].sum().round(2).to_string())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
