"""The files of one episode's folder (``results/episodes/<policy>/<run>/<rep>/``, docs/architecture.md).

One place for their names: :mod:`actvh.episode` writes and clears them, the workflow's rules
declare them (``workflow/rules/common.smk``), the tests fabricate them. Kept free of numpy and
torch: the workflow imports it while planning.
"""

from __future__ import annotations

#: Every file name (glob) an episode may write in its folder (``igr_k{k}.ply`` or, when the
#: completion gave no surface, ``igr_k{k}.failed.json``).
PATTERNS: tuple[str, ...] = ("cloud_k*.ply", "touch_points_k*.npy", "igr_k*.ply", "igr_k*.failed.json",
                             "uncertainty_k*.npz", "touches.csv", "timings.csv", "free_space.npz",
                             "episode.json", "object_world.ply")


def declared_files(touches: int) -> dict[str, str | list[str]]:
    """The files a finished episode with N = ``touches`` always has, by role, relative to its folder:
    ``episode``, ``touches``, ``timings``, ``free_space``, ``object_world`` (one name each) and ``clouds``,
    ``touch_masks``, ``uncertainty`` (one name per k = 0..N). ``igr_k{k}.ply`` /
    ``igr_k{k}.failed.json`` are not among them: which of the two exists is known only after the run."""
    ks = range(int(touches) + 1)
    return {
        "episode": "episode.json",
        "touches": "touches.csv",
        "timings": "timings.csv",
        "free_space": "free_space.npz",
        "object_world": "object_world.ply",
        "clouds": [f"cloud_k{k}.ply" for k in ks],
        "touch_masks": [f"touch_points_k{k}.npy" for k in ks],
        "uncertainty": [f"uncertainty_k{k}.npz" for k in ks],
    }


def declared_paths(folder: str, touches: int) -> dict[str, str | list[str]]:
    """:func:`declared_files` under ``folder`` (joined with ``/``; ``folder`` may hold wildcards)."""
    return {role: ([f"{folder}/{n}" for n in names] if isinstance(names, list) else f"{folder}/{names}")
            for role, names in declared_files(touches).items()}


def reconstruction_dir(episode_dir) -> "Path":
    """The folder of an episode's reconstructions, ``<results>/reconstructions/<policy>/<run>/<rep>``, for
    its episode folder ``<results>/episodes/<policy>/<run>/<rep>`` (the workflow's layout,
    docs/architecture.md); raises ValueError for a folder that is not under an ``episodes`` folder."""
    from pathlib import Path

    ep = Path(episode_dir)
    if len(ep.parts) < 4 or ep.parents[2].name != "episodes":
        raise ValueError(f"{episode_dir} is not an episode folder <results>/episodes/<policy>/<run>/<rep>")
    return ep.parents[3] / "reconstructions" / ep.parents[1].name / ep.parent.name / ep.name
