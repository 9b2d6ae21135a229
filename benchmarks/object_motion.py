"""How often touches moved a free object, whether the robot saw it, and how good its estimate was.

    python benchmarks/object_motion.py RUN/results [--policies actvh,random_free] [--threshold 2] [--csv touches.csv]

Reads ``episode.json`` of every episode under ``RUN/results/episodes`` (a run with ``sim.object.free``;
``docs/simulator.md``, "Objects that can move"). Per touch step: the simulator's ``true_shift_mm`` (this
touch's push) and ``true_offset_mm`` (from the first look), the robot's second look (``moved``,
``look_shift_mm``) and its estimate's error (``estimate_error_mm``). Printed: per policy, the touch steps,
the share after which the object truly moved by more than ``--threshold`` mm, the robot's detection
against that truth (hits, misses, false alarms), the median and largest push, and per object how many of
its touches moved it; ``--csv`` writes the per-touch rows. The simulator's numbers are for scoring only.
"""

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from actvh.analysis.stats import object_of  # noqa: E402


def touch_rows(results: Path, policies: list[str] | None) -> pd.DataFrame:
    """One row per touch step with a look (policy, run, rep, k, handling, the step's object_motion record)."""
    rows = []
    for path in sorted((results / "episodes").glob("*/*/*/episode.json")):
        info = json.loads(path.read_text())
        if policies and info["policy"] not in policies:
            continue
        for st in info["steps"]:
            m = st.get("object_motion")
            if m:
                rows.append({"policy": info["policy"], "run": info["run"], "rep": info["rep"], "k": st["k"],
                             "outcome": st.get("outcome"), "handling": info["object_motion"]["handling"], **m})
    return pd.DataFrame(rows)


def summary(rows: pd.DataFrame, threshold_mm: float) -> pd.DataFrame:
    """Per policy: touch steps, truly moved share, detection hits / misses / false alarms, pushes."""
    out = []
    for policy, g in rows.groupby("policy"):
        moved = g.true_shift_mm > threshold_mm
        seen = g["moved"].astype(bool) if "moved" in g else pd.Series(False, index=g.index)
        out.append({"policy": policy, "touch steps": len(g), "objects": g.run.map(object_of).nunique(),
                    "moved > thr": f"{int(moved.sum())} ({100 * moved.mean():.0f} %)",
                    "seen (hits)": int((moved & seen).sum()), "missed": int((moved & ~seen).sum()),
                    "false alarms": int((~moved & seen).sum()),
                    "push median mm": float(np.median(g.true_shift_mm)), "push max mm": float(g.true_shift_mm.max()),
                    "estimate error median mm": float(np.nanmedian(g["estimate_error_mm"]))
                    if "estimate_error_mm" in g else float("nan")})
    return pd.DataFrame(out)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("results", type=Path, help="a run's results/ folder")
    ap.add_argument("--policies", default="", help="comma-separated policies (default: all)")
    ap.add_argument("--threshold", type=float, default=2.0, help="a push counts above this, mm (default 2)")
    ap.add_argument("--csv", type=Path, help="write the per-touch rows here")
    args = ap.parse_args()
    rows = touch_rows(args.results, [p for p in args.policies.split(",") if p])
    if rows.empty:
        sys.exit(f"{args.results}: no episode with a touch step that recorded object_motion (sim.object.free?)")
    if args.csv:
        rows.to_csv(args.csv, index=False)
    print(summary(rows, args.threshold).to_string(index=False, float_format=lambda x: f"{x:.2f}"))
    per_object = rows.assign(moved=rows.true_shift_mm > args.threshold).pivot_table(
        index="run", columns="policy", values="moved", aggfunc="sum")
    print("\ntouch steps that moved the object by more than the threshold, per run:")
    print(per_object.to_string())


if __name__ == "__main__":
    main()
