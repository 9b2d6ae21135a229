"""What the robot knows of the shape besides the network's completion: the cloud with its touch discs,
free space from the finger's paths, the uncertainty grids of the shape samples, and GPIS. Above
:mod:`actvh.core`.

``touch_cloud`` (the camera points plus a disc per touch), ``free_space`` (the finger's swept paths,
:class:`FreePaths`), ``uncertainty`` (occupancy variance, evidence candidates, clusters), ``gpis`` (the
Gaussian-process implicit surface of the GPIS policy and method). The names below are exported lazily
(:mod:`actvh.core.lazy`).
"""

from actvh.core.lazy import lazy_exports

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    "touch_cloud": ["disc_size", "touch_disc", "write_cloud"],
    "free_space": ["FreePaths", "free_segment", "outside_hull", "segment_distances", "voxels_near_paths"],
    "uncertainty": ["occupancy_variance", "rank_clusters", "voxel_centres"],
    "gpis": ["GPIS", "GPISError", "fit_gpis"],
})
