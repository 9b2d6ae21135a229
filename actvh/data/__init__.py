"""Objects and files: the dataset of object meshes, their families, the robot's asset files, the layout of
an episode's files. Above :mod:`actvh.core`.

``dataset`` (the catalogue, cleaning, the split, training samples), ``families`` (objects that are one
object at another size or colour), ``assets`` (robosuite's Kinova Gen3 and Robotiq files, without
robosuite; ``python -m actvh.data.assets``), ``episode_files`` (the names of an episode's and a
reconstruction's files). The names below are exported lazily (:mod:`actvh.core.lazy`).
"""

from actvh.core.lazy import lazy_exports

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    "dataset": ["MAX_SIZE_M", "MESH_SUFFIXES", "SIZE_RTOL", "ObjectError", "catalogue", "check_split",
                "load_clean_mesh", "load_object_mesh", "read_info", "require_usable", "split_run"],
    "families": ["family"],
    "assets": ["robosuite_root", "sha256_file"],
})
