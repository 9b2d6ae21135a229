"""Tests of the source's layout: no line of the project's Python and Snakemake files is longer than 120 characters."""

import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
MAX_LINE = 120
PATTERNS = ["*.py", "*.smk", "Snakefile"]


def source_files() -> list[Path]:
    """The project's *.py, *.smk and Snakefile: tracked, or new and not ignored (so .venv, results, .snakemake
    and other ignored folders are left out); skips the test when the folder is not a git checkout."""
    try:
        res = subprocess.run(["git", "-C", str(REPO), "ls-files", "-co", "--exclude-standard", "--"] + PATTERNS,
                             capture_output=True, text=True, timeout=60)
    except FileNotFoundError:
        pytest.skip("git is not installed")
    if res.returncode != 0:
        pytest.skip(f"{REPO} is not a git checkout: {res.stderr.strip()}")
    return [REPO / name for name in sorted(set(res.stdout.splitlines())) if (REPO / name).is_file()]


def test_no_source_line_is_longer_than_120_characters():
    files = source_files()
    assert any(f.name == "Snakefile" for f in files) and any(f.suffix == ".smk" for f in files)
    long = [f"{f.relative_to(REPO)}:{n}: {len(line)}"
            for f in files
            for n, line in enumerate(f.read_text(encoding="utf-8").splitlines(), start=1)
            if len(line) > MAX_LINE]
    assert not long, f"{len(long)} line(s) longer than {MAX_LINE} characters (file:line: length):\n" + "\n".join(long)
