"""The layout of an episode's and a reconstruction's files (docs/architecture.md).

One place for their names: :mod:`actvh.episode.run` and :mod:`actvh.episode.step` write and clear an episode's
files, :mod:`actvh.methods` reads them and writes a method's, the figures and the grasping experiment
read both, the workflow's rules declare them (``workflow/rules/common.smk``) and the tests fabricate
them. Kept free of numpy and torch: the workflow imports it while planning.

- An episode's folder, ``results/episodes/<policy>/<run>/<rep>/`` (:data:`EPISODE_DIR`): the cloud
  after k touches (:func:`cloud`), which of its points came from touches (:func:`touch_mask`), the
  IGR reconstruction (:func:`igr_mesh`, or :func:`igr_failed` when it gave no surface), the shape
  samples' grids (:func:`uncertainty`) and the files named by the constants below.
- A method's folder, ``results/reconstructions/<policy>/<run>/<rep>/<method>/``
  (:data:`RECONSTRUCTION_DIR`): the mesh after k touches (:func:`method_mesh`, or
  :func:`method_failed`) and :data:`METRICS_CSV`.
"""

from __future__ import annotations

import re
from pathlib import Path

# --------------------------------------------------------------------------- an episode's folder
EPISODE_DIR = "results/episodes/{policy}/{run}/{rep}"  #: relative to the workflow's root
EPISODE_JSON = "episode.json"
TOUCHES_CSV = "touches.csv"
TIMINGS_CSV = "timings.csv"
FREE_SPACE_NPZ = "free_space.npz"
OBJECT_WORLD = "object_world.ply"  #: the true mesh as placed in the scene (world frame, metres)


def cloud(k: int) -> str:
    """The cloud after ``k`` touches (world frame, metres, with normals)."""
    return f"cloud_k{k}.ply"


def touch_mask(k: int) -> str:
    """Boolean mask over the points of :func:`cloud` ``(k)``: which came from touches."""
    return f"touch_points_k{k}.npy"


def igr_mesh(k: int) -> str:
    """The IGR reconstruction after ``k`` touches (world frame, metres)."""
    return f"igr_k{k}.ply"


def igr_failed(k: int) -> str:
    """Written instead of :func:`igr_mesh` when the completion after ``k`` touches gave no surface."""
    return f"igr_k{k}.failed.json"


def uncertainty(k: int) -> str:
    """The shape samples' variance and occupancy grids after ``k`` touches."""
    return f"uncertainty_k{k}.npz"


_CLOUD_NAME = re.compile(r"cloud_k(\d+)\.ply")

#: Every file name (glob) an episode may write in its folder.
PATTERNS: tuple[str, ...] = (cloud("*"), touch_mask("*"), igr_mesh("*"), igr_failed("*"), uncertainty("*"),
                             TOUCHES_CSV, TIMINGS_CSV, FREE_SPACE_NPZ, EPISODE_JSON, OBJECT_WORLD)


def cloud_touch_counts(episode_dir) -> list[int]:
    """The touch counts k with a :func:`cloud` file in ``episode_dir``, sorted."""
    ks = []
    for p in Path(episode_dir).glob(cloud("*")):
        m = _CLOUD_NAME.fullmatch(p.name)
        if m:
            ks.append(int(m.group(1)))
    return sorted(ks)


def declared_files(touches: int) -> dict[str, str | list[str]]:
    """The files a finished episode with N = ``touches`` always has, by role, relative to its folder:
    ``episode``, ``touches``, ``timings``, ``free_space``, ``object_world`` (one name each) and ``clouds``,
    ``touch_masks``, ``uncertainty`` (one name per k = 0..N). :func:`igr_mesh` / :func:`igr_failed` are
    not among them: which of the two exists is known only after the run."""
    ks = range(int(touches) + 1)
    return {
        "episode": EPISODE_JSON,
        "touches": TOUCHES_CSV,
        "timings": TIMINGS_CSV,
        "free_space": FREE_SPACE_NPZ,
        "object_world": OBJECT_WORLD,
        "clouds": [cloud(k) for k in ks],
        "touch_masks": [touch_mask(k) for k in ks],
        "uncertainty": [uncertainty(k) for k in ks],
    }


def declared_paths(folder: str, touches: int) -> dict[str, str | list[str]]:
    """:func:`declared_files` under ``folder`` (joined with ``/``; ``folder`` may hold wildcards)."""
    return {role: ([f"{folder}/{n}" for n in names] if isinstance(names, list) else f"{folder}/{names}")
            for role, names in declared_files(touches).items()}


# --------------------------------------------------------------------------- a method's folder
RECONSTRUCTION_DIR = "results/reconstructions/{policy}/{run}/{rep}/{method}"  #: relative to the root
METRICS_CSV = "metrics.csv"  #: one row per k (actvh.methods.COLUMNS)
#: The hash of what a method's results were made from, and a copy of its metrics table
#: (:func:`actvh.methods.evaluate_episode_methods` keeps unchanged methods' results with them).
FINGERPRINT, KEPT_METRICS = ".fingerprint", ".metrics.kept.csv"

_METHOD_FILE = re.compile(r"k(\d+)(\.ply|\.failed\.json)")


def method_mesh(k: int) -> str:
    """A method's reconstruction after ``k`` touches (world frame, metres)."""
    return f"k{k}.ply"


def method_failed(k: int) -> str:
    """Written instead of :func:`method_mesh` when the method failed on the cloud after ``k`` touches."""
    return f"k{k}.failed.json"


def method_file_touch_count(name: str) -> int | None:
    """k of a :func:`method_mesh` / :func:`method_failed` file name, None for any other name."""
    m = _METHOD_FILE.fullmatch(name)
    return int(m.group(1)) if m else None


def reconstruction_dir(episode_dir) -> Path:
    """The folder of an episode's reconstructions, ``<results>/reconstructions/<policy>/<run>/<rep>``, for
    its episode folder ``<results>/episodes/<policy>/<run>/<rep>`` (the workflow's layout); raises
    ValueError for a folder that is not under an ``episodes`` folder."""
    ep = Path(episode_dir)
    if len(ep.parts) < 4 or ep.parents[2].name != "episodes":
        raise ValueError(f"{episode_dir} is not an episode folder <results>/episodes/<policy>/<run>/<rep>")
    return ep.parents[3] / "reconstructions" / ep.parents[1].name / ep.parent.name / ep.name
