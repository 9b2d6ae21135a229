"""The package's layers (docs/architecture.md, "Packages"): every import inside ``actvh`` goes to a package
of a lower layer or its own, module-level and function-level imports alike, so the folders show the
dependency graph and no two packages import each other."""

import ast
import importlib
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "actvh"

#: bottom to top; packages of one layer do not import each other
LAYERS = [["core"], ["data"], ["igr", "shape"], ["pipeline"], ["sim"], ["policies", "methods"],
          ["episode", "analysis"], ["grasping"], ["(top)"]]
RANK = {pkg: i for i, layer in enumerate(LAYERS) for pkg in layer}


def package_of(module: str) -> str:
    """``actvh.core.frame`` -> ``core``; ``actvh.cli`` -> ``(top)``."""
    parts = module.split(".")
    if len(parts) >= 2 and (PACKAGE / parts[1]).is_dir():
        return parts[1]
    return "(top)"


def module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imported_modules(path: Path) -> list[str]:
    """The ``actvh`` modules and packages ``path`` imports (relative imports resolved)."""
    here = module_name(path).split(".")
    base = here if path.name == "__init__.py" else here[:-1]
    found = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found += [a.name for a in node.names if a.name.split(".")[0] == "actvh"]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                target = ".".join(base[:len(base) - node.level + 1] + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target.split(".")[0] != "actvh":
                continue
            # "from actvh import sim" names a package; "from actvh.core import frame" stays in actvh.core
            found += [f"{target}.{a.name}" for a in node.names] if target == "actvh" else [target]
    return found


def layer_violations() -> list[str]:
    problems = []
    for path in sorted(PACKAGE.rglob("*.py")):
        if "__pycache__" in path.parts:
            continue
        mine = package_of(module_name(path))
        for target in imported_modules(path):
            theirs = package_of(target)
            if theirs != mine and RANK[theirs] >= RANK[mine]:
                problems.append(f"{module_name(path)} ({mine}) imports {target} ({theirs})")
    return problems


def test_every_package_has_a_layer():
    packages = {p.name for p in PACKAGE.iterdir() if (p / "__init__.py").exists()}
    assert packages | {"(top)"} == set(RANK)


def test_imports_go_down_the_layers():
    assert layer_violations() == []


def test_an_upward_import_is_found(tmp_path, monkeypatch):
    """The check itself: a core module that imports the episode layer is reported."""
    fake = tmp_path / "actvh"
    for pkg in RANK:
        if pkg != "(top)":
            (fake / pkg).mkdir(parents=True)
            (fake / pkg / "__init__.py").write_text("")
    (fake / "core" / "bad.py").write_text("def f():\n    from actvh.episode.run import run_episode\n")
    (fake / "shape" / "rel.py").write_text("from ..igr import complete\n")
    monkeypatch.setitem(globals(), "PACKAGE", fake)
    assert layer_violations() == ["actvh.core.bad (core) imports actvh.episode.run (episode)",
                                  "actvh.shape.rel (shape) imports actvh.igr (igr)"]


def test_a_name_exported_twice_is_refused():
    from actvh.core.lazy import lazy_exports

    with pytest.raises(ValueError, match="dup exported by both .a and .b"):
        lazy_exports("pkg", {"a": ["dup"], "b": ["dup"]})


@pytest.mark.parametrize("package", ["core", "data", "shape", "pipeline", "episode", "analysis"])
def test_each_exported_name_exists(package):
    pkg = importlib.import_module(f"actvh.{package}")
    assert pkg.__all__, f"actvh.{package} exports nothing"
    for name in pkg.__all__:
        assert getattr(pkg, name) is not None
    with pytest.raises(AttributeError, match="no attribute 'not_there'"):
        getattr(pkg, "not_there")
