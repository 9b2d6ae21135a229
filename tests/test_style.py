"""Tests of the source's layout: no line of the project's Python and Snakemake files is longer than 120 characters;
every relative Markdown link in README.md and docs/ resolves; every file in docs/figures/ is cited somewhere."""

import re
import subprocess
from pathlib import Path
from urllib.parse import unquote

import pytest

REPO = Path(__file__).resolve().parents[1]
MAX_LINE = 120
PATTERNS = ["*.py", "*.smk", "Snakefile"]


def source_files(patterns: list[str] = PATTERNS) -> list[Path]:
    """The project's files matching ``patterns`` (by default *.py, *.smk and Snakefile): tracked, or new and not
    ignored (so .venv, results, .snakemake and other ignored folders are left out); skips the test when the folder
    is not a git checkout."""
    try:
        res = subprocess.run(["git", "-C", str(REPO), "ls-files", "-co", "--exclude-standard", "--"] + patterns,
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


#: ``[text](target)`` and ``![alt](target)``, with an optional ``"title"``; the target is group 1.
MD_LINK = re.compile(r"!?\[[^\]]*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")


def broken_links(md: Path, root: Path = REPO) -> list[str]:
    """The relative link targets in one Markdown file under ``root`` that name no existing file or folder (URLs,
    mail addresses and in-page anchors are not checked; ``path#anchor`` is checked for ``path``)."""
    text = md.read_text(encoding="utf-8")
    broken = []
    for m in MD_LINK.finditer(text):
        target = m.group(1)
        if re.match(r"[a-zA-Z][a-zA-Z0-9+.-]*:", target) or target.startswith("#"):
            continue
        path = unquote(target.split("#", 1)[0])
        resolved = root / path.lstrip("/") if path.startswith("/") else md.parent / path
        if not resolved.exists():
            broken.append(f"{md.relative_to(root)}:{text.count(chr(10), 0, m.start()) + 1}: {target}")
    return broken


def test_broken_links_finds_a_missing_target(tmp_path):
    (tmp_path / "docs" / "figures").mkdir(parents=True)
    (tmp_path / "docs" / "figures" / "here.png").write_bytes(b"")
    page = tmp_path / "docs" / "page.md"
    page.write_text("[web](https://example.org) [anchor](#top) ![ok](figures/here.png)\n"
                    "![gone](figures/no_such_file.png \"a title\")\n")
    assert broken_links(page, root=tmp_path) == ["docs/page.md:2: figures/no_such_file.png"]


def test_markdown_links_in_readme_and_docs_resolve():
    pages = [REPO / "README.md"] + sorted((REPO / "docs").rglob("*.md"))
    assert len(pages) > 10
    broken = [b for page in pages for b in broken_links(page)]
    assert not broken, f"{len(broken)} Markdown link(s) to a missing file (file:line: target):\n" + "\n".join(broken)


def test_every_file_in_docs_figures_is_cited():
    """A file in docs/figures/ stays only while a page or the code names it (bulk data of past studies stay in git
    history, see docs/studies/README.md); citations from docs/figures/ itself do not count."""
    figures = sorted(f.name for f in (REPO / "docs" / "figures").iterdir() if f.is_file())
    assert figures
    texts = []
    for f in source_files(["*"]):
        if f.is_relative_to(REPO / "docs" / "figures"):
            continue
        try:
            texts.append(f.read_text(encoding="utf-8"))
        except (UnicodeDecodeError, OSError):
            continue  # a binary file cites nothing
    corpus = "\n".join(texts)
    uncited = [name for name in figures if name not in corpus]
    assert not uncited, (f"{len(uncited)} file(s) in docs/figures/ cited by no page or code (delete them, or name "
                         "them where they are used):\n" + "\n".join(uncited))


def test_snakemake_lint_is_clean():
    """``snakemake --lint`` finds nothing in the workflow (rules with log, conda and scripts; no rules and
    functions in one file)."""
    import shutil
    import sys

    exe = shutil.which("snakemake") or str(Path(sys.executable).with_name("snakemake"))
    if not Path(exe).exists():
        pytest.skip("snakemake is not installed")
    res = subprocess.run([exe, "--lint"], cwd=REPO, capture_output=True, text=True, timeout=600)
    out = res.stdout + res.stderr
    assert "Lints for" not in out, out
    assert res.returncode == 0, out
