"""One reader per kind of file, each checking that the file parses completely.

Every stage reads its inputs through these readers, so that a damaged file (a job killed while
writing it, a full disk, a bad copy) stops the job with one line naming the file and what is wrong,
instead of being used as if it were whole. A reader raises :class:`DamagedFile`; its message ends with
how to rebuild the file (``fix``; by default :data:`REBUILD`: start the same command again with
``-R <file>``, Snakemake then reruns the job that writes it and the jobs after it).

- :func:`read_cloud` -- a PLY point cloud: points (n, 3) and normals (n, 3), metres. Parsed here with
  numpy (binary or ASCII), so a file shorter or longer than its header announces is an error, not a
  reader's warning on the console (Open3D's ``RPly: Error reading 'nz'``) with half a cloud.
- :func:`read_mesh` -- a triangle mesh (PLY checked as above, STL against its triangle count, OBJ),
  with finite vertices and face indices in range.
- :func:`read_table` -- a CSV: complete last line, every row with every field, the columns asked for,
  integer columns integer, required columns filled.
- :func:`read_npz`, :func:`read_npy` -- numpy archives (every member's CRC checked), keys, finiteness.
- :func:`check_torch_file` -- a torch checkpoint (``model.pt``, ``checkpoint.pt``): a complete zip.
- :func:`read_json` -- a JSON document.
- :func:`problem` -- what is wrong with any file of the kinds above (None when it is whole), and
  :func:`verify`, which lists the damaged files under a folder::

      .venv/bin/python -m actvh.core.files verify results     # or quick/results

Kept free of torch, Open3D and trimesh at import time: the workflow imports it while planning.
"""

from __future__ import annotations

import csv
import io
import json
import sys
import zipfile
from pathlib import Path

import numpy as np

#: how a damaged output of the workflow is rebuilt (the end of a :class:`DamagedFile` message; ``{path}``
#: is the file). Deleting it alone is not enough: Snakemake sees the finished jobs after it as up to date.
REBUILD = ("rebuild it: start the same command again with `-R {path}` added (Snakemake reruns the job that "
           "writes it and the jobs after it; `.venv/bin/python -m actvh.core.files verify results` lists every "
           "damaged file)")


class DamagedFile(ValueError):
    """A file does not parse completely or holds the wrong shape, columns or values; the message names
    the file, what is wrong and how to rebuild it."""

    def __init__(self, path, problem: str, fix: str | None = REBUILD):
        self.path, self.problem = str(path), problem
        super().__init__(f"{path}: {problem}" + (f"; {fix.replace('{path}', str(path))}" if fix else ""))


# --------------------------------------------------------------------------- PLY
_PLY_TYPES = {"char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1", "short": "i2", "int16": "i2",
              "ushort": "u2", "uint16": "u2", "int": "i4", "int32": "i4", "uint": "u4", "uint32": "u4",
              "float": "f4", "float32": "f4", "double": "f8", "float64": "f8"}


def _ply_header(path: Path, data: bytes):
    """(format, elements, data offset); elements: [(name, count, [(prop, type) or (prop, (count_t, item_t))])]."""
    if not data.startswith(b"ply"):
        raise DamagedFile(path, "is not a PLY file (it does not start with 'ply')")
    end = data.find(b"end_header")
    if end < 0:
        raise DamagedFile(path, "has no complete PLY header (no end_header line)")
    stop = data.find(b"\n", end)
    if stop < 0:
        raise DamagedFile(path, "ends right after its PLY header: it holds no data")
    fmt, elements = None, []
    for line in data[:end].decode("ascii", "replace").splitlines()[1:]:
        words = line.split()
        if not words or words[0] in ("comment", "obj_info"):
            continue
        try:
            if words[0] == "format":
                fmt = words[1]
            elif words[0] == "element":
                elements.append((words[1], int(words[2]), []))
            elif words[0] == "property" and words[1] == "list":
                elements[-1][2].append((words[4], (_PLY_TYPES[words[2]], _PLY_TYPES[words[3]])))
            elif words[0] == "property":
                elements[-1][2].append((words[2], _PLY_TYPES[words[1]]))
        except (IndexError, KeyError, ValueError):
            raise DamagedFile(path, f"has a malformed PLY header line {line!r}") from None
    if fmt not in ("ascii", "binary_little_endian", "binary_big_endian"):
        raise DamagedFile(path, f"has an unknown PLY format {fmt!r}")
    return fmt, elements, stop + 1


def _binary_element_end(path, data: bytes, offset: int, count: int, props, endian: str) -> int:
    """The offset after ``count`` rows of an element starting at ``offset`` (raises when the file is shorter)."""
    lists = [i for i, (_, t) in enumerate(props) if isinstance(t, tuple)]
    if not lists:
        return offset + count * sum(np.dtype(t).itemsize for _, t in props)
    if len(lists) == 1:  # rows of equal length (a triangle mesh's faces): checked with one strided view
        i = lists[0]
        ct, it = props[i][1]
        pre = sum(np.dtype(t).itemsize for _, t in props[:i])
        post = sum(np.dtype(t).itemsize for _, t in props[i + 1:])
        csize, isize = np.dtype(ct).itemsize, np.dtype(it).itemsize
        if count == 0:
            return offset
        if offset + pre + csize > len(data):
            return len(data) + 1
        first = int(np.frombuffer(data, endian + ct, 1, offset + pre)[0])
        stride = pre + csize + first * isize + post
        end = offset + count * stride
        if end <= len(data):
            counts = np.ndarray((count,), endian + ct, data, offset + pre, (stride,))
            if (counts == first).all():
                return end
    pos = offset  # rows of different lengths: walk them
    for _ in range(count):
        for _, t in props:
            if isinstance(t, tuple):
                ct, it = t
                if pos + np.dtype(ct).itemsize > len(data):
                    return len(data) + 1
                n = int(np.frombuffer(data, endian + ct, 1, pos)[0])
                pos += np.dtype(ct).itemsize + n * np.dtype(it).itemsize
            else:
                pos += np.dtype(t).itemsize
    return pos


def _read_ply(path: Path) -> tuple[dict[str, dict[str, np.ndarray]], list]:
    """Every scalar property of every list-free element ({element: {property: (count,) array}}) and the
    header's elements; DamagedFile when the data is shorter or longer than the header announces."""
    if not path.is_file():
        raise FileNotFoundError(f"{path} does not exist")
    data = path.read_bytes()
    fmt, elements, offset = _ply_header(path, data)
    out: dict[str, dict[str, np.ndarray]] = {}
    if fmt == "ascii":
        tokens = data[offset:].split()
        pos = 0
        for name, count, props in elements:
            if all(not isinstance(t, tuple) for _, t in props):
                n = count * len(props)
                if pos + n > len(tokens):
                    raise DamagedFile(path, f"is truncated: its element {name!r} has {max(0, len(tokens) - pos)} of "
                                            f"the {n} values its header announces")
                try:
                    block = np.array(tokens[pos:pos + n], dtype=float).reshape(count, len(props))
                except ValueError:
                    raise DamagedFile(path, f"element {name!r} holds a value that is not a number") from None
                out[name] = {p: block[:, j] for j, (p, _) in enumerate(props)}
                pos += n
            else:
                for _ in range(count):
                    for _, t in props:
                        if pos >= len(tokens):
                            raise DamagedFile(path, f"is truncated inside its element {name!r}")
                        pos += 1 + (int(float(tokens[pos])) if isinstance(t, tuple) else 0)
                if pos > len(tokens):
                    raise DamagedFile(path, f"is truncated inside its element {name!r}")
        if pos != len(tokens):
            raise DamagedFile(path, f"holds {len(tokens) - pos} values more than its header announces")
        return out, elements
    endian = "<" if fmt == "binary_little_endian" else ">"
    pos = offset
    for name, count, props in elements:
        end = _binary_element_end(path, data, pos, count, props, endian)
        if end > len(data):
            raise DamagedFile(path, f"is truncated: {len(data)} bytes, fewer than its header announces "
                                    f"({count} {name} rows)")
        if all(not isinstance(t, tuple) for _, t in props):
            rows = np.frombuffer(data, np.dtype([(p, endian + t) for p, t in props]), count, pos)
            out[name] = {p: rows[p] for p, _ in props}
        pos = end
    if pos != len(data):
        raise DamagedFile(path, f"has {len(data) - pos} bytes after the data its header announces")
    return out, elements


def read_cloud(path, normals: bool = True, fix: str | None = REBUILD) -> tuple[np.ndarray, np.ndarray | None]:
    """A PLY point cloud read completely: ``points (n, 3)`` float64 (metres) and ``normals (n, 3)``
    (None when ``normals`` is False). DamagedFile for a file that is truncated, has no ``x y z``
    (or ``nx ny nz``) vertex properties, or holds non-finite values; ``fix`` ends the message."""
    path = Path(path)
    try:
        elements, _ = _read_ply(path)
    except DamagedFile as exc:
        raise DamagedFile(path, exc.problem, fix) from None
    vertex = elements.get("vertex")
    if vertex is None or not {"x", "y", "z"} <= set(vertex):
        raise DamagedFile(path, "has no vertex element with x, y, z properties (a PLY point cloud is expected)", fix)
    pts = np.stack([vertex[a] for a in "xyz"], axis=1).astype(float)
    nrm = None
    if normals:
        if not {"nx", "ny", "nz"} <= set(vertex):
            raise DamagedFile(path, "has no normals (nx, ny, nz)", fix)
        nrm = np.stack([vertex[a] for a in ("nx", "ny", "nz")], axis=1).astype(float)
    bad = ~np.isfinite(pts).all(axis=1) | (~np.isfinite(nrm).all(axis=1) if nrm is not None else False)
    if bad.any():
        raise DamagedFile(path, f"{int(bad.sum())} of its {len(pts)} points have NaN/inf coordinates or normals", fix)
    return pts, nrm


def _stl_problem(path: Path) -> str | None:
    data = path.read_bytes()
    if len(data) >= 84:
        n = int(np.frombuffer(data, "<u4", 1, 80)[0])
        if len(data) == 84 + 50 * n:
            return None
    text = data.lstrip()
    if text.startswith(b"solid"):
        return None if b"endsolid" in data[-1024:] else "is truncated: an ASCII STL without its final 'endsolid'"
    if len(data) < 84:
        return f"is truncated: {len(data)} bytes, less than a binary STL's 84-byte header"
    return f"is not a complete binary STL: {len(data)} bytes, its header announces {n} triangles ({84 + 50 * n} bytes)"


def read_mesh(path, allow_nonfinite: bool = False, fix: str | None = REBUILD):
    """A triangle mesh (``trimesh.Trimesh``, unprocessed: ``process=False``) read completely: a PLY as
    :func:`read_cloud` checks it, a binary STL against its triangle count; at least one triangle, face
    indices in range and (unless ``allow_nonfinite``) finite vertices. DamagedFile otherwise."""
    import trimesh

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"mesh {path} does not exist")
    suffix = path.suffix.lower()
    try:
        if suffix == ".ply":
            _read_ply(path)
        elif suffix == ".stl":
            why = _stl_problem(path)
            if why:
                raise DamagedFile(path, why, fix)
    except DamagedFile as exc:
        raise DamagedFile(path, exc.problem, fix) from None
    try:
        mesh = trimesh.load(path, force="mesh", process=False)
    except Exception as exc:  # trimesh raises many types for a corrupt file
        raise DamagedFile(path, f"cannot be read as a mesh ({type(exc).__name__}: {exc})", fix) from None
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise DamagedFile(path, "holds no triangles", fix)
    faces = np.asarray(mesh.faces)
    if faces.min() < 0 or faces.max() >= len(mesh.vertices):
        raise DamagedFile(path, f"has faces that name vertices beyond its {len(mesh.vertices)}", fix)
    bad = int((~np.isfinite(np.asarray(mesh.vertices))).any(axis=1).sum())
    if bad and not allow_nonfinite:
        raise DamagedFile(path, f"{bad} of its {len(mesh.vertices)} vertices have NaN/inf coordinates", fix)
    return mesh


# --------------------------------------------------------------------------- tables
def read_table(path, columns=None, integer=(), required=(), dtype=None, fix: str | None = REBUILD):
    """A CSV read completely (``pandas.DataFrame``): its last line ends with a newline, every row has
    every field of the header, ``columns`` are all present, ``integer`` columns hold whole numbers (read
    as int64), ``required`` columns are filled in every row. ``dtype`` goes to ``pandas.read_csv``."""
    import pandas as pd

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"table {path} does not exist")
    data = path.read_bytes()
    if not data.strip():
        raise DamagedFile(path, "is empty", fix)
    if not data.endswith(b"\n"):
        raise DamagedFile(path, "is truncated: its last line is incomplete (no final newline)", fix)
    try:
        text = data.decode("utf-8")
        rows = list(csv.reader(io.StringIO(text)))
    except (UnicodeDecodeError, csv.Error) as exc:
        raise DamagedFile(path, f"is not a readable CSV ({exc})", fix) from None
    width = len(rows[0])
    short = [i + 1 for i, r in enumerate(rows) if r and len(r) != width]
    if short:
        raise DamagedFile(path, f"line {short[0]} has {len(rows[short[0] - 1])} fields, the header {width}", fix)
    try:
        table = pd.read_csv(io.StringIO(text), keep_default_na=True, dtype=dtype)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, ValueError) as exc:
        raise DamagedFile(path, f"is not a readable CSV ({exc})", fix) from None
    missing = [c for c in (columns or []) if c not in table.columns]
    if missing:
        raise DamagedFile(path, f"lacks the column(s) {missing}", fix)
    for c in required:
        empty = table[c].isna()
        if empty.any():
            raise DamagedFile(path, f"row {int(np.flatnonzero(empty)[0]) + 2} has no {c}", fix)
    for c in integer:
        values = pd.to_numeric(table[c], errors="coerce")
        whole = values.notna() & np.isfinite(values) & (values == values.round())
        if not whole.all():
            i = int(np.flatnonzero(~whole)[0])
            raise DamagedFile(path, f"row {i + 2}: {c} = {table[c].iloc[i]} is not a whole number", fix)
        table[c] = values.astype("int64")
    return table


# --------------------------------------------------------------------------- arrays, checkpoints, JSON
def _zip_problem(path: Path) -> str | None:
    try:
        with zipfile.ZipFile(path) as z:
            bad = z.testzip()
    except (zipfile.BadZipFile, OSError, EOFError, ValueError) as exc:
        return f"is not a complete zip archive ({type(exc).__name__}: {exc})"
    return None if bad is None else f"member {bad!r} fails its CRC check (the file is damaged)"


def read_npz(path, keys=(), finite=(), fix: str | None = REBUILD) -> dict[str, np.ndarray]:
    """Every array of an npz (every member's CRC checked), as a dict; ``keys`` must be present and the
    arrays named in ``finite`` hold no NaN/inf."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"array file {path} does not exist")
    why = _zip_problem(path)
    if why:
        raise DamagedFile(path, why, fix)
    try:
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
    except Exception as exc:  # ValueError, OSError, ... for a damaged member
        raise DamagedFile(path, f"cannot be read as npz ({type(exc).__name__}: {exc})", fix) from None
    missing = [k for k in keys if k not in arrays]
    if missing:
        raise DamagedFile(path, f"lacks the array(s) {missing}; it has {sorted(arrays)}", fix)
    for k in finite:
        if k in arrays and arrays[k].dtype.kind in "fc" and not np.isfinite(arrays[k]).all():
            raise DamagedFile(path, f"array {k!r} holds NaN/inf", fix)
    return arrays


def read_npy(path, fix: str | None = REBUILD) -> np.ndarray:
    """One .npy array read completely."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"array file {path} does not exist")
    try:
        return np.load(path, allow_pickle=False)
    except Exception as exc:  # ValueError (truncated data), OSError, ...
        raise DamagedFile(path, f"cannot be read as npy ({type(exc).__name__}: {exc}); is it truncated?", fix) from None


def check_torch_file(path, fix: str | None = REBUILD) -> None:
    """DamagedFile unless ``path`` is a complete torch checkpoint (torch's zip format, every CRC checked)."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"checkpoint {path} does not exist")
    why = _zip_problem(path)
    if why:
        raise DamagedFile(path, why.replace("zip archive", "torch checkpoint (a zip archive)")
                          + ": it is truncated or not a torch file", fix)


def read_json(path, fix: str | None = REBUILD):
    """A JSON document read completely."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path} does not exist")
    try:
        return json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise DamagedFile(path, f"is not complete JSON ({exc})", fix) from None


# --------------------------------------------------------------------------- any file
def problem(path) -> str | None:
    """What is wrong with ``path`` as a file of its kind (by suffix: .ply, .stl, .obj, .csv, .npz, .npy,
    .pt, .json, .png, .pdf), None when it is whole or of another kind."""
    path = Path(path)
    suffix = path.suffix.lower()
    try:
        if suffix == ".ply":
            _, elements = _read_ply(path)
            if any(name == "face" for name, _, _ in elements):
                read_mesh(path, fix=None)
        elif suffix in (".stl", ".obj"):
            read_mesh(path, allow_nonfinite=True, fix=None)
        elif suffix == ".csv":
            read_table(path, fix=None)
        elif suffix == ".npz":
            read_npz(path, fix=None)
        elif suffix == ".npy":
            read_npy(path, fix=None)
        elif suffix == ".pt":
            check_torch_file(path, fix=None)
        elif suffix == ".json":
            read_json(path, fix=None)
        elif suffix == ".png":
            data = path.read_bytes()
            if not data.startswith(b"\x89PNG") or data[-8:-4] != b"IEND":
                return "is not a complete PNG (no IEND chunk at its end)"
        elif suffix == ".pdf":
            data = path.read_bytes()
            if not data.startswith(b"%PDF") or b"%%EOF" not in data[-1024:]:
                return "is not a complete PDF (no %%EOF at its end)"
    except DamagedFile as exc:
        return exc.problem
    return None


#: folders of a results tree that hold no stage's output (logs, times)
SKIPPED_FOLDERS = ("logs", "benchmarks", ".snakemake")


def verify(root) -> list[tuple[str, str]]:
    """``(path, problem)`` of every damaged file under ``root`` (:func:`problem`), sorted by path;
    the folders of :data:`SKIPPED_FOLDERS` and temporary files (a leading ``.`` but for the kept
    metrics, ``.metrics.kept.csv``) are left out."""
    root = Path(root)
    out = []
    for p in sorted(root.rglob("*")):
        rel = p.relative_to(root).parts
        if not p.is_file() or any(part in SKIPPED_FOLDERS for part in rel[:-1]):
            continue
        if p.name.startswith(".") and p.name != ".metrics.kept.csv":
            continue
        why = problem(p)
        if why:
            out.append((str(p), why))
    return out


def main(argv=None) -> int:
    """``python -m actvh.core.files verify [FOLDER ...]``: list the damaged files (exit 1 when there are any) and
    the option that rebuilds them: ``-R`` with their paths relative to the working directory (the folder
    holding ``results/``, which ``--directory`` sets)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] != "verify":
        print("usage: python -m actvh.core.files verify [FOLDER ...]   (default: results)", file=sys.stderr)
        return 2
    folders = argv[1:] or ["results"]
    damaged = [(f, d) for f in folders for d in verify(f)]
    targets = []
    for folder, (path, why) in damaged:
        print(f"damaged: {path}: {why}")
        root = Path(folder).resolve()
        base = root.parent if root.name == "results" else root
        targets.append(str(Path(path).resolve().relative_to(base)))
    if damaged:
        print(f"{len(damaged)} damaged file(s); rebuild them: start the same command again with "
              f"-R {' '.join(targets)} (Snakemake reruns the jobs that write them and the jobs after them; "
              f"delete a damaged results/igr/model.pt first)")
        return 1
    print(f"no damaged file under {', '.join(folders)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
