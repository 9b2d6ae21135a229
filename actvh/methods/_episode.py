"""Run one method on every cloud of one episode and score it against the true mesh.

Reads ``results/episodes/<policy>/<run>/<rep>/`` (``cloud_k{k}.ply`` with normals,
``object_world.ply``) and writes, in ``out_dir`` (``results/reconstructions/<policy>/<run>/<rep>/<method>/``),
``k{k}.ply`` or ``k{k}.failed.json`` for every k, and ``metrics.csv`` with one row per k.
"""

from __future__ import annotations

import hashlib
import json
import logging
import re
import shutil
import time
from pathlib import Path

import numpy as np
import pandas as pd
import trimesh

from actvh.data import episode_files as files
from actvh.core import metrics as M
from actvh.pipeline import provenance
from actvh.data.assets import sha256_file
from actvh.core.files import DamagedFile, read_cloud as read_whole_cloud, read_mesh, read_table
from actvh.methods._base import Method, MethodFailed, check_mesh
from actvh.core.sample import sample_points

log = logging.getLogger(__name__)

COLUMNS = ["policy", "run", "object", "rotation", "rep", "method", "touches", "chamfer_mm", "jaccard",
           "status", "reason", "seconds", "n_points", "n_faces", "mesh"]


class EpisodeError(FileNotFoundError):
    """The episode folder lacks a file the evaluation needs."""


def read_cloud(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """points (n, 3) metres and unit normals (n, 3) of a PLY cloud, read completely
    (:func:`actvh.core.files.read_cloud`): a truncated file or one without normals raises
    :class:`actvh.core.files.DamagedFile` naming it and how to rebuild it."""
    path = Path(path)
    if not path.exists():
        raise EpisodeError(f"cloud {path} does not exist")
    return read_whole_cloud(path)


def episode_ks(episode_dir: str | Path) -> list[int]:
    """The touch counts k with a ``cloud_k{k}.ply`` in the episode folder, sorted."""
    return files.cloud_touch_counts(episode_dir)


def load_mesh(path: str | Path) -> trimesh.Trimesh:
    """A triangle mesh from a file (metres), read completely (:func:`actvh.core.files.read_mesh`)."""
    mesh = read_mesh(path)
    return trimesh.Trimesh(mesh.vertices, mesh.faces, process=True)


class EpisodeInputs:
    """What every method's evaluation of one episode reads, loaded once and shared.

    ``mesh``: the true mesh (``object_world.ply``); ``points``: its ``chamfer_samples`` Chamfer
    samples (seed ``seed + 1``); ``voxels``: its Jaccard voxels per grid, filled as the methods are
    scored (half of an episode's 36 reconstructions share a grid); :meth:`cloud` reads
    ``cloud_k{k}.ply`` once and returns copies.
    """

    def __init__(self, episode_dir: str | Path, metric_params: dict | None = None):
        self.episode_dir = Path(episode_dir)
        self._params = M.metric_params(metric_params)
        if not (self.episode_dir / files.OBJECT_WORLD).exists():
            raise EpisodeError(f"episode {self.episode_dir} has no object_world.ply (the true mesh)")
        self._mesh = self._points = None
        self._clouds: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        self.voxels: dict = {}

    @property
    def mesh(self) -> trimesh.Trimesh:
        """The true mesh, read on first use (a job whose methods are all kept never reads it)."""
        if self._mesh is None:
            self._mesh = load_mesh(self.episode_dir / files.OBJECT_WORLD)
        return self._mesh

    @property
    def points(self) -> np.ndarray:
        """The true mesh's Chamfer samples, drawn on first use."""
        if self._points is None:
            self._points = sample_points(self.mesh, self._params["chamfer_samples"], self._params["seed"] + 1)
        return self._points

    def cloud(self, k: int) -> tuple[np.ndarray, np.ndarray]:
        """Copies of the points (n, 3) and normals (n, 3) of ``cloud_k{k}.ply`` (a method may change them)."""
        if k not in self._clouds:
            self._clouds[k] = read_cloud(self.episode_dir / files.cloud(k))
        return tuple(a.copy() for a in self._clouds[k])


#: the memo's kind (:mod:`actvh.pipeline.memo`) of a cloud-only method's result on a camera cloud
CAMERA_CLOUD = "camera_cloud_result"


def _camera_cloud_key(method: Method, p: dict, truth_sha: str, points: np.ndarray, normals: np.ndarray) -> str:
    """The memo key of ``method``'s mesh and scores on a cloud (a method with ``cloud_only``): the cloud, the
    true mesh, the method's module source and parameters, the metric settings, the evaluation code and
    libraries and the machine; not the episode (every policy's and, with a perfect camera, every
    repetition's episode of one run starts from the same camera cloud)."""
    import actvh.core
    import actvh.methods
    import actvh.shape
    from actvh.pipeline import memo

    src = getattr(method.module, "__file__", None)
    return memo.digest(module=method.module.__name__, source=sha256_file(Path(src)) if src else "",
                       params=method.params, metrics=p, truth=truth_sha, points=points, normals=normals,
                       # the whole of what a built-in method may import (the GPIS method's core is actvh.shape)
                       code=memo.source_digest(actvh.methods, actvh.shape, actvh.core),
                       libraries=provenance.evaluation_libraries(), machine=memo.machine())


def _kept_row(kept: dict, out_dir: Path, k: int, ids: dict, seconds: float) -> dict:
    """The row and file of touch count ``k`` from a memo entry (:func:`_camera_cloud_key`)."""
    stored = json.loads(str(kept["row"]))
    row = dict(ids, **stored, seconds=seconds)
    ply, failed = out_dir / files.method_mesh(k), out_dir / files.method_failed(k)
    if stored["status"] in ("ok", "metric_failed"):
        ply.write_bytes(kept["mesh"].tobytes())
        failed.unlink(missing_ok=True)
        row["mesh"] = ply.name
    else:
        ply.unlink(missing_ok=True)
        failed.write_text(json.dumps({"status": row["status"], "reason": row["reason"], "seconds": seconds, "k": k},
                                     indent=1))
        row["mesh"] = failed.name
    return row


def _keep_row(memo, key: str, row: dict, out_dir: Path) -> None:
    """Keep a fresh camera-cloud row (its result fields) and its mesh file's bytes in the memo."""
    stored = {c: row[c] for c in ("chamfer_mm", "jaccard", "status", "reason", "n_points", "n_faces")}
    stored = {c: (None if isinstance(v, float) and not np.isfinite(v) else v) for c, v in stored.items()}
    mesh = out_dir / row["mesh"]
    data = np.frombuffer(mesh.read_bytes(), dtype=np.uint8) if mesh.suffix == ".ply" else np.zeros(0, np.uint8)
    memo.save(CAMERA_CLOUD, key, {"row": json.dumps(stored), "mesh": data})


def evaluate_episode(episode_dir: str | Path, method: Method, out_dir: str | Path,
                     metric_params: dict | None = None, ids: dict | None = None, seed: int = 0,
                     ks: list[int] | None = None, inputs: EpisodeInputs | None = None, memo=None,
                     truth_sha: str | None = None) -> pd.DataFrame:
    """Reconstruct every ``cloud_k{k}.ply`` of ``episode_dir`` with ``method``, score, write files.

    ids : ``{"policy", "run", "object", "rotation", "rep"}`` copied into every row.
    inputs : the episode's :class:`EpisodeInputs` when several methods share them (read here otherwise).
    Returns the table written to ``out_dir/metrics.csv`` (columns :data:`COLUMNS`). A failure or a
    degenerate mesh gives ``k{k}.failed.json`` and a row with status ``failed``/``degenerate``, its
    reason and empty metrics; a metric that cannot be computed gives status ``metric_failed``.
    For a method with ``cloud_only`` (see :mod:`actvh.methods`), a cloud identical to the previous
    k's (a step without contact) reuses that k's mesh and metrics: ``seconds`` 0 and the reason
    ``cloud of k=... repeated``. With ``memo`` (:class:`actvh.pipeline.memo.Memo`) such a method's result on
    the camera cloud (k = 0), which other episodes of the run share, is read from it when kept there by
    another episode's evaluation on this kind of machine (the same file and row, but the seconds); ``truth_sha``:
    the true mesh file's sha256 (read here when not given).
    """
    episode_dir = Path(episode_dir)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    p = M.metric_params(metric_params)
    if inputs is None:
        inputs = EpisodeInputs(episode_dir, p)
    ks = episode_ks(episode_dir) if ks is None else list(ks)
    if not ks:
        raise EpisodeError(f"episode {episode_dir} has no cloud_k{{k}}.ply")
    for stale in list(out_dir.glob(files.method_mesh("*"))) + list(out_dir.glob(files.method_failed("*"))):
        k_stale = files.method_file_touch_count(stale.name)
        if k_stale is not None and k_stale not in ks:  # from an earlier episode with more touches
            stale.unlink()
    rows = []
    reuse = method.cloud_only
    previous = None  # (k, points, normals, row) of the last cloud, for a method whose mesh depends on it alone
    for k in ks:
        points, normals = inputs.cloud(k)
        if reuse and previous is not None and np.array_equal(points, previous[1]) \
                and np.array_equal(normals, previous[2]):
            row = _repeat_row(previous[0], previous[3], k, out_dir)
            log.info("%s k=%d: the cloud of k=%d again (no contact): its result reused", method.name, k, previous[0])
            rows.append(row)
            continue
        row_ids = {**(ids or {}), "method": method.name, "touches": k}
        key = None
        if memo and reuse and k == 0:
            t0 = time.perf_counter()
            truth_sha = truth_sha or sha256_file(episode_dir / files.OBJECT_WORLD)
            key = _camera_cloud_key(method, p, truth_sha, points, normals)
            kept = memo.load(CAMERA_CLOUD, key)
            if kept is not None:
                row = _kept_row(kept, out_dir, k, row_ids, time.perf_counter() - t0)
                log.info("%s k=%d: the camera cloud's result read from the memo (%s)", method.name, k, memo.root)
                rows.append(row)
                previous = (k, *inputs.cloud(k), row)
                continue
        row = _score_cloud(method, points, normals, k, out_dir, inputs, p, row_ids,
                           {"episode_dir": episode_dir, "k": k, "seed": seed + k})
        if key is not None:
            _keep_row(memo, key, row, out_dir)
        rows.append(row)
        previous = (k, *inputs.cloud(k), row)  # fresh copies: the method may have changed its input
    table = pd.DataFrame(rows).reindex(columns=COLUMNS)
    table.to_csv(out_dir / files.METRICS_CSV, index=False)
    return table


def _repeat_row(k_prev: int, row_prev: dict, k: int, out_dir: Path) -> dict:
    """The row and files of touch count ``k`` copied from ``k_prev`` (same cloud, same method result)."""
    row = dict(row_prev, touches=k, seconds=0.0)
    if row["status"] == "ok":
        row["reason"] = f"cloud of k={k_prev} repeated: its result reused"
    src = out_dir / row_prev["mesh"]
    dst = out_dir / (files.method_mesh(k) if row_prev["mesh"].endswith(".ply") else files.method_failed(k))
    other = out_dir / (files.method_failed(k) if dst.suffix == ".ply" else files.method_mesh(k))
    if dst.suffix == ".ply":
        shutil.copyfile(src, dst)
    else:
        info = json.loads(src.read_text())
        dst.write_text(json.dumps(dict(info, k=k, seconds=0.0), indent=1))
    other.unlink(missing_ok=True)
    row["mesh"] = dst.name
    return row


#: Files of an episode folder that hold only times (left out of the fingerprint), and the keys of
#: ``episode.json`` that are times (dropped before it is hashed: ``seconds``, ``*_seconds_*``,
#: ``elapsed*`` and ``*_s``, as tests/slurm/compare_trees.py reads them): a rerun that changes nothing
#: else keeps every method's results.
_TIMING_FILES = (files.TIMINGS_CSV,)
_TIMING_KEY = re.compile(r"(^|_)seconds($|_)|^elapsed|_s$")


def _without_times(value):
    if isinstance(value, dict):
        return {k: _without_times(v) for k, v in value.items() if not (isinstance(k, str) and _TIMING_KEY.search(k))}
    if isinstance(value, list):
        return [_without_times(v) for v in value]
    return value


def episode_digest(episode_dir: str | Path) -> dict[str, str]:
    """sha256 of every file of an episode folder, by name (what any method may read), but for the
    times: ``timings.csv`` is left out and ``episode.json`` is hashed without its time keys."""
    out = {}
    for p in sorted(Path(episode_dir).iterdir()):
        if not p.is_file() or p.name in _TIMING_FILES:
            continue
        if p.name == files.EPISODE_JSON:
            try:
                record = _without_times(json.loads(p.read_text()))
                out[p.name] = hashlib.sha256(json.dumps(record, sort_keys=True).encode()).hexdigest()
                continue
            except (json.JSONDecodeError, UnicodeDecodeError):
                pass
        out[p.name] = sha256_file(p)
    return out


def method_fingerprint(method: Method, episode: dict[str, str], metric_params: dict, ids: dict | None,
                       seed: int) -> str:
    """A digest of everything one method's results on one episode depend on: the episode's files
    (:func:`episode_digest`), the method's module source and parameters, the metric settings, the
    seed, the row ids and the evaluation code (this module, ``actvh.methods``, ``actvh.core.metrics``) and the
    library modules the method imports (:func:`actvh.pipeline.provenance.library_files_used`; left out where
    there are none, so those methods' fingerprints are as before)."""
    code = provenance.evaluation_code()
    src = getattr(method.module, "__file__", None)
    code["method"] = sha256_file(Path(src)) if src else method.module.__name__
    uses = provenance.library_code(Path(src) if src else None)
    if uses:
        code["uses"] = uses
    code["libraries"] = provenance.evaluation_libraries()
    blob = json.dumps({"method": method.name, "module": method.module.__name__, "params": method.params,
                       "metrics": metric_params, "ids": ids or {}, "seed": seed, "episode": episode, "code": code},
                      sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()


def _kept(method_dir: Path, fingerprint: str) -> pd.DataFrame | None:
    """Restore ``metrics.csv`` of a method whose results were made from the same fingerprint and
    return its table; None when there is nothing to keep."""
    fp, kept = method_dir / files.FINGERPRINT, method_dir / files.KEPT_METRICS
    if not (fp.exists() and kept.exists()) or fp.read_text().strip() != fingerprint:
        return None
    try:
        table = read_metrics(kept)
    except DamagedFile as exc:  # rebuilt: the method runs again
        log.warning("%s; the method runs again", exc.args[0].split("; ")[0])
        return None
    if not all((method_dir / m).exists() for m in table["mesh"].dropna().astype(str)):
        return None
    shutil.copyfile(kept, method_dir / files.METRICS_CSV)
    return table


def _score_cloud(method: Method, points: np.ndarray, normals: np.ndarray, k: int, out_dir: Path,
                 inputs: EpisodeInputs, p: dict, ids: dict, context: dict) -> dict:
    """One cloud's row: ``method``'s mesh (written as ``k{k}.ply``, or ``k{k}.failed.json`` with the
    reason: a failure or a degenerate mesh), its seconds and its Chamfer and Jaccard against the truth."""
    ply, failed = out_dir / files.method_mesh(k), out_dir / files.method_failed(k)
    row = dict(ids, chamfer_mm=np.nan, jaccard=np.nan, status="ok", reason="", n_points=len(points), n_faces=0,
               mesh="")
    t0 = time.perf_counter()
    mesh = None
    try:
        mesh = method(points, normals, context)
        why = check_mesh(mesh)
        if why:
            row.update(status="degenerate", reason=why)
    except MethodFailed as err:
        row.update(status="failed", reason=str(err))
    except DamagedFile:  # a damaged input is no method's failure: the job stops, naming the file
        raise
    except Exception as err:  # a crash of a third-party method must not stop the run
        row.update(status="failed", reason=f"{type(err).__name__}: {err}")
    row["seconds"] = time.perf_counter() - t0
    if row["status"] == "ok":
        row["n_faces"] = len(mesh.faces)
        mesh.export(ply)
        failed.unlink(missing_ok=True)
        row["mesh"] = ply.name
        try:
            row.update({key: float(v) for key, v in M.evaluate(mesh, inputs.mesh, p, inputs.points,
                                                                inputs.voxels).items()})
        except M.MetricError as err:
            row.update(status="metric_failed", reason=str(err))
    else:
        ply.unlink(missing_ok=True)
        failed.write_text(json.dumps({"status": row["status"], "reason": row["reason"],
                                      "seconds": row["seconds"], "k": k}, indent=1))
        row["mesh"] = failed.name
    log.info("%s k=%d: %s %s (%.2f s) chamfer %.2f mm jaccard %.3f", method.name, k, row["status"],
             row["reason"], row["seconds"], row["chamfer_mm"], row["jaccard"])
    return row


def evaluate_episode_methods(episode_dir: str | Path, methods: list[Method], out_root: str | Path,
                             metric_params: dict | None = None, ids: dict | None = None,
                             seed: int = 0, reuse: bool = True, memo=None) -> pd.DataFrame:
    """:func:`evaluate_episode` for each method, into ``out_root/<method.name>/``, in one process.

    The true mesh, its Chamfer samples and the clouds are read once for all methods (one job per
    episode instead of one per method and episode: the Python and library start-up, about 4 s,
    is paid once). With ``reuse`` a method whose folder holds results made from the same
    :func:`method_fingerprint` (same episode files, module source, parameters, metric settings,
    seed and evaluation code) is not run again: its ``metrics.csv`` is restored from the copy kept
    beside it. So adding a method to ``methods:``, or changing one entry of ``method_params``,
    costs that method's work only. ``memo``: see :func:`evaluate_episode`. Returns the methods' tables
    concatenated.
    """
    episode_dir = Path(episode_dir)
    p = M.metric_params(metric_params)
    inputs = EpisodeInputs(episode_dir, p)
    digest = episode_digest(episode_dir)
    tables = []
    for method in methods:
        t0 = time.perf_counter()
        method_dir = Path(out_root) / method.name
        fingerprint = method_fingerprint(method, digest, p, ids, seed)
        table = _kept(method_dir, fingerprint) if reuse else None
        if table is not None:
            log.info("%s: kept, its results were made from the same episode files, code and settings",
                     method.name)
            tables.append(table)
            continue
        (method_dir / files.FINGERPRINT).unlink(missing_ok=True)
        table = evaluate_episode(episode_dir, method, method_dir, p, ids, seed, inputs=inputs, memo=memo,
                                 truth_sha=digest.get(files.OBJECT_WORLD))
        shutil.copyfile(method_dir / files.METRICS_CSV, method_dir / files.KEPT_METRICS)
        (method_dir / files.FINGERPRINT).write_text(fingerprint + "\n")
        log.info("%s: %d clouds, %d ok, %.1f s", method.name, len(table), int((table.status == "ok").sum()),
                 time.perf_counter() - t0)
        tables.append(table)
    return pd.concat(tables, ignore_index=True)


#: columns of a method's metrics.csv that are whole numbers, and those every row fills
INTEGER_COLUMNS = ("touches", "n_points", "n_faces")
REQUIRED_COLUMNS = ("method", "touches", "status", "mesh")
STATUSES = ("ok", "failed", "degenerate", "metric_failed")


def read_metrics(path: str | Path) -> pd.DataFrame:
    """One method's ``metrics.csv`` read completely (:func:`actvh.core.files.read_table`): every column of
    :data:`COLUMNS`, whole numbers in :data:`INTEGER_COLUMNS`, :data:`REQUIRED_COLUMNS` filled, a known
    status, touch counts 0, 1, 2, ... and finite scores on every ``ok`` row; else
    :class:`actvh.core.files.DamagedFile` naming the file."""
    table = read_table(path, COLUMNS, INTEGER_COLUMNS, REQUIRED_COLUMNS, dtype={"reason": str, "rep": str})
    bad = ~table["status"].isin(STATUSES)
    if bad.any():
        raise DamagedFile(path, f"row {int(np.flatnonzero(bad)[0]) + 2} has the unknown status "
                                f"{table['status'][bad].iloc[0]!r}")
    if list(table["touches"]) != list(range(len(table))):
        raise DamagedFile(path, f"its touch counts are {list(table['touches'])}, not 0, 1, ..., {len(table) - 1}")
    ok = table["status"] == "ok"
    scores = table.loc[ok, ["chamfer_mm", "jaccard"]].apply(pd.to_numeric, errors="coerce")
    if not np.isfinite(scores.to_numpy(dtype=float)).all():
        raise DamagedFile(path, "an 'ok' row has an empty or non-finite chamfer_mm or jaccard")
    return table


def collect_metrics(paths: list[str | Path]) -> pd.DataFrame:
    """Concatenate per-(episode, method) ``metrics.csv`` files into the tidy table (sorted).

    Each file is read by :func:`read_metrics`; a file with fewer touch counts than the other files of
    its policy (a table cut at a line's end) is :class:`actvh.core.files.DamagedFile` too."""
    frames = [read_metrics(p) for p in paths]
    if not frames:
        return pd.DataFrame(columns=COLUMNS)
    most: dict[str, int] = {}
    for f in frames:
        for policy in set(f["policy"].astype(str)):
            most[policy] = max(most.get(policy, 0), len(f))
    for p, f in zip(paths, frames):
        policy = f["policy"].astype(str).iloc[0]
        if len(f) < most[policy]:
            raise DamagedFile(p, f"has rows for {len(f)} touch counts, the other episodes of policy {policy!r} "
                                 f"{most[policy]}: is it truncated?")
    table = pd.concat(frames, ignore_index=True).reindex(columns=COLUMNS)
    table["reason"] = table["reason"].fillna("")
    return table.sort_values(["policy", "run", "rep", "method", "touches"], kind="stable").reset_index(drop=True)
