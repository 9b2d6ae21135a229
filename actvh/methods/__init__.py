"""Reconstruction methods behind one interface, registered by module name.

A method is a module ``actvh/methods/<name>.py`` -- or ``<package>.<name>`` for a package listed in
config ``method_packages`` -- that defines::

    DEFAULTS = {...}                                   # optional: its parameters and their defaults
    def reconstruct(points_m, normals_m, params):      # or (points_m, normals_m, params, context)
        ...                                            # -> trimesh.Trimesh, metres, world frame

``points_m`` (n, 3) and ``normals_m`` (n, 3, unit, outward) are the episode's cloud after k touches
in the world frame; ``params`` is ``DEFAULTS`` updated by config ``method_params.<name>``;
``context`` (only for methods with a fourth argument) is ``{"episode_dir": Path, "k": int,
"seed": int}``. A method signals a failure by raising :class:`MethodFailed` (any other exception
is recorded as a failure too). ``method_params.<name>.module`` may name another module, so one
module can run under several names with different settings (``alpha_3cm: {module: alpha,
alpha: 0.03}``).

A module may set ``CLOUD_ONLY = True`` (or a function of ``params`` returning a bool) when its
mesh depends on the points, normals and parameters alone, not on ``context`` nor on chance: then
the evaluation of an episode reuses the mesh and metrics of touch count k - 1 for k when the two
clouds are identical (a touch step without contact), instead of reconstructing again.

Adding a baseline: write ``mypkg/mymethod.py`` with ``reconstruct``, then add ``method_packages:
[mypkg]`` and ``mymethod`` to ``methods:`` in the config (see docs/configuration.md).
"""

from actvh.methods._base import (BUILTIN_PACKAGE, Method, MethodError, MethodFailed, available_methods,  # noqa: F401
                                 check_mesh, check_method_config, from_open3d, get_method, open3d_cloud)
from actvh.methods._episode import (COLUMNS, EpisodeInputs, collect_metrics, episode_ks, evaluate_episode,
                                    evaluate_episode_methods, load_mesh, read_cloud)

__all__ = ["Method", "MethodError", "MethodFailed", "available_methods", "get_method", "check_mesh",
           "check_method_config", "open3d_cloud", "from_open3d",
           "COLUMNS", "EpisodeInputs", "collect_metrics", "episode_ks", "evaluate_episode", "evaluate_episode_methods",
           "load_mesh", "read_cloud"]
