"""The robot models: robosuite's Kinova Gen3 and Robotiq 2F-85 asset files, without robosuite.

The arm (``models/assets/robots/kinova3/robot.xml``) and the gripper
(``models/assets/grippers/robotiq_gripper_85.xml``) and the meshes they name come from the
``robosuite`` 1.5.2 wheel (MIT licence, (c) Stanford Vision and Learning Lab and UT Robot
Perception and Learning Lab). robosuite itself is never installed: its requirements
(``mink==0.0.5`` among them) conflict with ours. :func:`fetch_robosuite_assets` downloads the wheel
with ``pip download --no-deps``, checks its SHA-256 and extracts only those files (about 6 MB) and
the licence into a cache folder; ``setup.sh`` runs it (``python -m actvh.data.assets``).

:func:`robosuite_root` finds the files, in this order:

1. the folder named by the environment variable ``ACTVH_ROBOSUITE_ASSETS``;
2. the cache of the running environment, ``<sys.prefix>/share/actvh/robosuite-1.5.2``;
3. an installed ``robosuite`` package (located with ``importlib.util.find_spec``, not imported).

Each holds the files at the same paths as the robosuite package (``models/assets/...``).
"""

from __future__ import annotations

import argparse
import hashlib
import importlib.util
import json
import os
import posixpath
import shutil
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

__all__ = ["ROBOSUITE_VERSION", "ROBOSUITE_WHEEL_SHA256", "MODEL_FILES", "default_cache_dir",
           "robosuite_root", "fetch_robosuite_assets", "extract_assets"]

ROBOSUITE_VERSION = "1.5.2"
#: SHA-256 of robosuite-1.5.2-py3-none-any.whl as published on PyPI.
ROBOSUITE_WHEEL_SHA256 = "b9e02df55de8949739de6ba1d196d2ba59cf33c51a76efcfbe5c2f73cdcf99ce"
#: The MuJoCo models used, relative to the robosuite package folder; their meshes come along.
MODEL_FILES = ("models/assets/robots/kinova3/robot.xml", "models/assets/grippers/robotiq_gripper_85.xml")
#: Files the models name that the wheel does not have: the 2F-85 model defines the base-link mesh
#: twice, the second time with this missing file (actvh.grasping.gripper drops that line).
KNOWN_MISSING = frozenset({"models/assets/grippers/meshes/robotiq_85_gripper/robotiq_arg2f_base_link_vis.stl"})
ENV_VAR = "ACTVH_ROBOSUITE_ASSETS"
MARKER = "SOURCE.json"


def default_cache_dir() -> Path:
    """``<sys.prefix>/share/actvh/robosuite-<version>``: the cache of the running environment."""
    return Path(sys.prefix) / "share" / "actvh" / f"robosuite-{ROBOSUITE_VERSION}"


def _has_models(root: Path) -> bool:
    return all((root / f).is_file() for f in MODEL_FILES)


def robosuite_root() -> Path:
    """The folder that holds ``models/assets/...`` (see the module docstring for the search order).

    Raises:
        FileNotFoundError: with the command that fetches the files, when none of the places has them.
    """
    tried = []
    env = os.environ.get(ENV_VAR)
    if env:
        if _has_models(Path(env)):
            return Path(env)
        tried.append(f"${ENV_VAR}={env}")
    cache = default_cache_dir()
    if _has_models(cache):
        return cache
    tried.append(str(cache))
    spec = importlib.util.find_spec("robosuite")
    if spec is not None and spec.origin is not None:
        installed = Path(spec.origin).parent
        if _has_models(installed):
            return installed
        tried.append(str(installed))
    raise FileNotFoundError(
        "the Kinova Gen3 and Robotiq 2F-85 models (robosuite's asset files) were not found in "
        + ", ".join(tried) + f". Fetch them with: {sys.executable} -m actvh.data.assets (setup.sh does)")


def referenced_files(xml_text: str, xml_path: str) -> list[str]:
    """Paths (relative to the package folder, POSIX) of every ``file=`` an MJCF model names.

    xml_path : the model's own path relative to the package folder; ``file`` attributes are
    relative to its folder (the two models set no ``meshdir``).
    """
    root = ET.fromstring(xml_text)
    if root.find("compiler[@meshdir]") is not None or root.find("compiler[@assetdir]") is not None:
        raise ValueError(f"{xml_path}: meshdir/assetdir are not handled")
    folder = posixpath.dirname(xml_path)
    return sorted({posixpath.normpath(posixpath.join(folder, el.get("file")))
                   for el in root.iter() if el.get("file")})


def sha256_file(path: Path) -> str:
    """Hex SHA-256 of a file's bytes, read in 1 MiB blocks."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def extract_assets(wheel: str | Path, dest: str | Path, sha256: str | None = ROBOSUITE_WHEEL_SHA256) -> list[str]:
    """Extract the models, the meshes they name and the licence from a robosuite wheel into ``dest``.

    ``dest`` gets ``models/assets/...`` as in the package, ``LICENSE``, ``AUTHORS`` and
    ``SOURCE.json`` (wheel name, SHA-256, files), written last: a folder without it is incomplete.
    ``sha256`` None skips the check (tests on a made-up wheel). Returns the extracted paths.

    Raises:
        ValueError: the wheel's SHA-256 differs, or a model names a file the wheel lacks.
    """
    wheel, dest = Path(wheel), Path(dest)
    digest = sha256_file(wheel)
    if sha256 is not None and digest != sha256:
        raise ValueError(f"{wheel.name}: SHA-256 {digest} is not the expected {sha256}")
    with zipfile.ZipFile(wheel) as z:
        names = set(z.namelist())
        wanted = set()
        for model in MODEL_FILES:
            wanted.add(model)
            wanted.update(referenced_files(z.read(f"robosuite/{model}").decode(), model))
        missing = sorted(f for f in wanted if f"robosuite/{f}" not in names)
        if set(missing) - KNOWN_MISSING:
            raise ValueError(f"{wheel.name} lacks files its models name: {sorted(set(missing) - KNOWN_MISSING)}")
        files = sorted(wanted - set(missing))
        licences = {posixpath.basename(n): n for n in names
                    if ".dist-info/licenses/" in n and posixpath.basename(n) in ("LICENSE", "AUTHORS")}
        if "LICENSE" not in licences:
            raise ValueError(f"{wheel.name} has no dist-info/licenses/LICENSE")
        for rel in files:
            out = dest / rel
            out.parent.mkdir(parents=True, exist_ok=True)
            out.write_bytes(z.read(f"robosuite/{rel}"))
        for base, member in licences.items():
            (dest / base).write_bytes(z.read(member))
    (dest / MARKER).write_text(json.dumps({"wheel": wheel.name, "sha256": digest, "files": files}, indent=1))
    return files


def fetch_robosuite_assets(dest: str | Path | None = None, wheel: str | Path | None = None,
                           force: bool = False, sha256: str | None = ROBOSUITE_WHEEL_SHA256) -> Path:
    """Make the asset cache ``dest`` (default :func:`default_cache_dir`); return it.

    A complete cache (its ``SOURCE.json`` present) is kept unless ``force``. ``wheel``: a
    robosuite-1.5.2 wheel already on disk; otherwise ``pip download --no-deps robosuite==1.5.2``
    fetches it into a temporary folder (157 MB, deleted after). The files are extracted into a
    sibling folder first and moved into place, so an interrupted fetch leaves no half cache.
    ``sha256``: the wheel's expected SHA-256 (None: unchecked).
    """
    dest = Path(dest) if dest is not None else default_cache_dir()
    if (dest / MARKER).is_file() and _has_models(dest) and not force:
        return dest
    dest.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=dest.parent, prefix=f".{dest.name}.") as tmp:
        tmp = Path(tmp)
        if wheel is None:
            subprocess.run([sys.executable, "-m", "pip", "download", "--quiet", "--no-deps", "--only-binary=:all:",
                            "--dest", str(tmp / "wheel"), f"robosuite=={ROBOSUITE_VERSION}"], check=True)
            wheel = next((tmp / "wheel").glob("robosuite-*.whl"))
        extract_assets(wheel, tmp / "assets", sha256)
        if dest.exists():
            shutil.rmtree(dest)
        os.replace(tmp / "assets", dest)
    return dest


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(prog="python -m actvh.data.assets",
                                     description=fetch_robosuite_assets.__doc__.split("\n")[0])
    parser.add_argument("--dest", help=f"cache folder (default {default_cache_dir()})")
    parser.add_argument("--wheel", help="a robosuite-1.5.2 wheel on disk instead of pip download")
    parser.add_argument("--force", action="store_true", help="extract again even if the cache is complete")
    args = parser.parse_args(argv)
    path = fetch_robosuite_assets(args.dest, args.wheel, args.force)
    print(f"robosuite {ROBOSUITE_VERSION} asset files in {path}")


if __name__ == "__main__":
    main()
