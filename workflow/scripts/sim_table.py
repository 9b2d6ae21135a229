"""Snakemake adapter: one CSV row per probe touch of every scene check (actvh.sim.report)."""
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1]))
import pandas as pd  # noqa: E402

from actvh.pipeline.logs import setup_logging  # noqa: E402

log = setup_logging(snakemake.log[0])
rows = []
for path in snakemake.input:
    s = json.loads(Path(path).read_text())
    for t in s["touches"]:
        rows.append({"run": s["run"], "build_seconds": s["build_seconds"], "collision_parts": s["collision_parts"],
                     "capture_seconds": s["capture_seconds"], "cloud_points": s["cloud_points"],
                     "probe": t["probe"], "outcome": t["outcome"], "error_mm": t["error_mm"],
                     "true_to_mesh_mm": t["true_to_mesh_mm"], "touch_seconds": t["seconds"], "reason": t["reason"]})
pd.DataFrame(rows).to_csv(snakemake.output[0], index=False)
log.info("%d scene checks, %d touches", len(snakemake.input), len(rows))
