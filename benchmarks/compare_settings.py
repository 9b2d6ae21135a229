"""Settings compared on the same runs: the paired, object-clustered table of actvh.analysis.comparison.settings_table.

    python benchmarks/compare_settings.py --k 5 --method igr \\
        default=/tmp/val/results/metrics.csv clip=/tmp/clip/results/metrics.csv

Each argument is NAME=metrics.csv of one study of the same runs and repetitions, the first the baseline.
Rows for all objects, for YCB and for our own (runs named own_*). Prints Markdown (--out writes it too).
"""
import argparse
import sys
from pathlib import Path

import pandas as pd

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from actvh.analysis.comparison import settings_markdown, settings_table  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("studies", nargs="+", help="NAME=path/to/metrics.csv, the baseline first")
    ap.add_argument("--k", type=int, default=5)
    ap.add_argument("--method", default="igr")
    ap.add_argument("--policies", default="actvh,random", help="comma-separated; differences to the first")
    ap.add_argument("--out", type=Path)
    a = ap.parse_args()
    studies = {}
    for item in a.studies:
        name, sep, path = item.partition("=")
        if not sep or not Path(path).is_file():
            ap.error(f"{item!r}: expected NAME=path/to/metrics.csv of an existing file")
        studies[name] = pd.read_csv(path)
    table = settings_table(studies, a.k, a.method, a.policies.split(","),
                           group=lambda run: "own" if str(run).startswith("own_") else "YCB")
    md = settings_markdown(table)
    print(md)
    if a.out:
        a.out.write_text(md)
        table.to_csv(a.out.with_suffix(".csv"), index=False)


if __name__ == "__main__":
    main()
