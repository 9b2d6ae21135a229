"""Work that several jobs of one run would repeat, done once: a content-addressed store (``results/memo/``).

Every policy's episode of one (run, repetition) starts from the same camera cloud and the same first
completion, and with a perfect camera every repetition sees the same cloud: the study would compute that
completion once per policy, and score the baselines that depend on the cloud alone on that cloud once per
episode. A :class:`Memo` keeps such a result under the digest of everything it depends on (:func:`digest`:
the inputs, the settings, the library code, the library versions and :func:`machine`, the CPU kind and
torch's threads, so that a hit gives the bits this machine would compute), and a job that meets the same
digest reads it instead of computing it. Its users (:func:`actvh.episode.step.run_step`'s ``memo``, the
evaluation's ``memo``) write byte for byte the files they would write without it (tested); only the times
differ, and their logs say what was reused.

A file is written whole or not at all (a temporary name, then renamed), so two jobs that compute the same
entry side by side leave one good copy. An entry that cannot be read is a miss: its work is done again
and the entry written anew. Deleting ``results/memo`` loses nothing but the saving.
"""

from __future__ import annotations

import functools
import hashlib
import io
import json
import logging
import os
import platform
import sys
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

log = logging.getLogger(__name__)

#: the format of an entry (``format`` array); an entry of another format is a miss
MEMO_FORMAT = "actvh-memo-1"
#: the CPU flags that decide which kernels torch, numpy and Open3D run (the same as the timing scripts name)
CPU_FLAGS = ("amx_bf16", "avx512_bf16", "avx512f", "avx2")


def _canonical(value: Any) -> Any:
    """A JSON-serialisable stand-in for ``value``: an array by its dtype, shape and bytes' sha256."""
    if isinstance(value, np.ndarray):
        data = np.ascontiguousarray(value)
        return {"array": str(data.dtype), "shape": list(data.shape),
                "sha256": hashlib.sha256(data.tobytes()).hexdigest()}
    if isinstance(value, dict):
        return {str(k): _canonical(v) for k, v in sorted(value.items(), key=lambda kv: str(kv[0]))}
    if isinstance(value, (list, tuple)):
        return [_canonical(v) for v in value]
    if isinstance(value, (np.floating, np.integer, np.bool_)):
        return value.item()
    if isinstance(value, (str, int, float, bool)) or value is None:
        return value
    if isinstance(value, Path):
        return str(value)
    raise TypeError(f"memo digest: cannot hash a {type(value).__name__}")


def digest(**parts: Any) -> str:
    """sha256 (hex) of named parts: numbers, strings, lists, dicts and numpy arrays (by their bytes)."""
    return hashlib.sha256(json.dumps(_canonical(parts), sort_keys=True).encode()).hexdigest()


@functools.lru_cache(maxsize=None)
def source_digest(*modules) -> str:
    """sha256 of the source files of the given modules (a package: every ``.py`` file under it); read once a
    process (an evaluation job asks for it once per method)."""
    h = hashlib.sha256()
    for module in modules:
        path = Path(module.__file__)
        files = sorted(path.parent.rglob("*.py")) if path.name == "__init__.py" else [path]
        for f in files:
            h.update(f.name.encode())
            h.update(f.read_bytes())
    return h.hexdigest()


@functools.lru_cache(maxsize=1)
def _cpu() -> tuple[str, tuple[str, ...]]:
    """The CPU's model name and which of :data:`CPU_FLAGS` it has (``/proc/cpuinfo``, read once a process)."""
    name, flags = platform.processor(), set()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name") and not name.strip():
                name = line.split(":", 1)[1].strip()
            elif line.startswith("flags"):
                flags = set(line.split(":", 1)[1].split())
                break
    except OSError:
        pass
    return name, tuple(f for f in CPU_FLAGS if f in flags)


def machine() -> dict:
    """What decides the bits of a numerical result on this machine: the CPU's model name and
    :data:`CPU_FLAGS`, and torch's version, threads and CPU capability when torch is loaded."""
    name, flags = _cpu()
    out = {"cpu": name, "flags": list(flags), "machine": platform.machine()}
    torch = sys.modules.get("torch")
    if torch is not None:
        out["torch"] = {"version": torch.__version__, "threads": torch.get_num_threads(),
                        "capability": torch.backends.cpu.get_cpu_capability()}
    return out


class Memo:
    """The store under ``root`` (``results/memo``); ``Memo(None)`` keeps nothing (every lookup a miss).

    An entry is ``root/<kind>/<key[:2]>/<key>.npz``: named numpy arrays (text as 0-d string arrays).
    ``hits`` and ``misses`` count this process's lookups.
    """

    def __init__(self, root: str | Path | None):
        self.root = None if root is None else Path(root)
        self.hits = self.misses = 0

    def __bool__(self) -> bool:
        return self.root is not None

    def path(self, kind: str, key: str) -> Path:
        return self.root / kind / key[:2] / f"{key}.npz"

    def load(self, kind: str, key: str) -> dict[str, np.ndarray] | None:
        """The arrays of entry ``key`` of ``kind``, or None (no store, no entry, or an entry that cannot
        be read: logged, and then overwritten by the next :meth:`save`)."""
        if self.root is None:
            return None
        path = self.path(kind, key)
        if not path.is_file():
            self.misses += 1
            return None
        try:
            with np.load(path, allow_pickle=False) as z:
                arrays = {name: z[name] for name in z.files}
            if str(arrays.get("format")) != MEMO_FORMAT or str(arrays.get("key")) != key:
                raise ValueError(f"not an {MEMO_FORMAT} entry for this key")
        except (OSError, EOFError, ValueError, zipfile.BadZipFile) as exc:
            log.warning("memo entry %s cannot be read (%s): computed again", path, exc)
            self.misses += 1
            return None
        self.hits += 1
        return arrays

    def save(self, kind: str, key: str, arrays: dict[str, Any]) -> None:
        """Write entry ``key`` of ``kind`` whole (a temporary file renamed into place); nothing without a store."""
        if self.root is None:
            return
        path = self.path(kind, key)
        path.parent.mkdir(parents=True, exist_ok=True)
        buf = io.BytesIO()
        np.savez(buf, format=MEMO_FORMAT, key=key, **{k: np.asarray(v) for k, v in arrays.items()})
        tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
        tmp.write_bytes(buf.getvalue())
        os.replace(tmp, path)
