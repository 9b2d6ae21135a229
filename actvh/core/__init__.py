"""The bottom layer: geometry, units, seeds and checked file reading. Imports nothing else of actvh.

``rotations`` (the rotation labels of the test runs and training), ``frame`` (the one metres <->
normalised conversion, :class:`NormFrame`), ``sample`` (area-uniform surface samples), ``metrics``
(Chamfer in mm, Jaccard), ``seeds`` (SHA-256 seeds of datasets, episodes and grasp trials), ``files``
(one checked reader per kind of file, :class:`DamagedFile`; ``python -m actvh.core.files verify``).
The names below are exported lazily (:mod:`actvh.core.lazy`).
"""

from actvh.core.lazy import lazy_exports

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    "rotations": ["TRAINING_ROTATIONS", "axis_rotation", "rotation_matrix"],
    "frame": ["NormFrame", "to_metres", "to_norm"],
    "sample": ["sample_points", "sample_surface"],
    "metrics": ["MetricError", "chamfer_mm", "evaluate", "jaccard"],
    "seeds": ["dataset_seed", "episode_seed", "stable_hash", "sub_seed", "trial_seed"],
    "files": ["DamagedFile", "check_torch_file", "read_cloud", "read_json", "read_mesh", "read_npy", "read_npz",
              "read_table"],
})
