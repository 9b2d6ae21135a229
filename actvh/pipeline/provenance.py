"""Which configuration settings change which stage's result: the ``params:`` of the workflow's rules.

Snakemake reruns a finished job when its recorded params differ from the current ones
(``--rerun-triggers params``, on by default). So every rule's params must hold exactly the settings
that change its outputs: all of them, so that a change replans the affected jobs, and no others,
so that a longer time limit or another setting of another stage reruns nothing. Job resources
(``threads``, ``mem_mb``, ``runtime_min``) and bookkeeping (``igr.checkpoint_every``;
``igr.pretrained``, whose file is the episodes' model input) are never params.

Kept free of torch and of snakemake: ``workflow/rules/common.smk`` imports it while planning.
"""

from __future__ import annotations

from importlib import metadata
from pathlib import Path
from typing import Any

from actvh.data.assets import sha256_file

#: Job resource keys: config ``resources.<rule>``; kept out of params where a caller passes them in a
#: science block.
RESOURCE_KEYS: tuple[str, ...] = ("threads", "mem_mb", "runtime_min")
#: The ``igr:`` keys of the network; equal to :data:`actvh.igr.network.NETWORK_KEYS` (tested).
IGR_NETWORK_KEYS: tuple[str, ...] = ("latent_size", "width", "depth", "skip_in", "softplus_beta",
                                     "geometric_init", "radius_init")
#: Training keys that the completion reads too (its Eikonal samples; actvh.igr.complete).
IGR_COMPLETION_SAMPLING_KEYS: tuple[str, ...] = ("local_sigma", "global_extent", "uniform_fraction")
#: ``igr:`` keys of how the episodes evaluate the network (not training): the products' library, the SDF grid.
IGR_EVALUATION_KEYS: tuple[str, ...] = ("blas", "grid")
#: ``igr:`` keys that change no trained weights: resources, checkpoint spacing, the shipped model, the completion
#: and how the episodes evaluate the network.
IGR_NOT_TRAINING: tuple[str, ...] = (RESOURCE_KEYS + ("checkpoint_every", "pretrained", "completion")
                                     + IGR_EVALUATION_KEYS)
#: The library files that a reconstruction method's results depend on besides its own module
#: (``actvh/``-relative), and the libraries whose versions count (:func:`method_code`).
EVALUATION_CODE: tuple[str, ...] = ("methods/_episode.py", "methods/_base.py", "core/metrics.py", "core/sample.py",
                                    "data/episode_files.py")
EVALUATION_LIBRARIES: tuple[str, ...] = ("numpy", "scipy", "trimesh", "open3d-cpu", "open3d", "scikit-image",
                                         "torch")
#: The per-policy sub-blocks of ``episodes:``: the built-in policies (equal to the registry's
#: :data:`actvh.policies.BUILTIN_POLICIES`, tested; repeated here so that planning imports no numpy).
POLICY_BLOCKS: tuple[str, ...] = ("actvh", "random", "gpis", "random_free", "actvh_paper", "oracle")


def igr_training_params(igr: dict[str, Any]) -> dict[str, Any]:
    """The ``igr:`` settings that change the trained model (network and training keys)."""
    return {k: v for k, v in igr.items() if k not in IGR_NOT_TRAINING}


def igr_episode_params(igr: dict[str, Any]) -> dict[str, Any]:
    """The ``igr:`` settings an episode uses: the network keys (checked against the checkpoint),
    the Eikonal sampling keys the completion reads (:data:`IGR_COMPLETION_SAMPLING_KEYS`), ``blas`` and
    ``grid`` (:data:`IGR_EVALUATION_KEYS`) and ``completion``. Other training keys change the episodes
    only through the model file, their input."""
    out = {k: igr[k] for k in IGR_NETWORK_KEYS + IGR_COMPLETION_SAMPLING_KEYS + IGR_EVALUATION_KEYS if k in igr}
    out["completion"] = dict(igr.get("completion", {}))
    return out


def episode_params(episodes: dict[str, Any], policy: str, policy_params: dict[str, Any] | None = None,
                   policy_packages: list[str] | None = None) -> dict[str, Any]:
    """The ``episodes:`` block as an episode of ``policy`` sees it: the shared settings without the
    resources, its own policy block only, and ``uncertainty_policies`` reduced to ``[policy]`` or
    ``[]`` (whether this episode computes the shape-sample variance). A change of another policy's
    settings then reruns none of this policy's episodes; :func:`actvh.episode.run.run_episode_from_files`
    takes the result as its ``episodes`` argument.

    A user's policy (not in :data:`POLICY_BLOCKS`) gets ``policy_params[policy]`` as its block and
    ``policy_packages`` under the key ``policy_packages`` (where its module is found); a built-in
    policy's block is its ``episodes.<policy>`` block as it is."""
    out = {k: v for k, v in episodes.items() if k not in RESOURCE_KEYS and k not in POLICY_BLOCKS}
    out["uncertainty_policies"] = [p for p in episodes.get("uncertainty_policies", []) if p == policy]
    if policy in POLICY_BLOCKS:
        if policy in episodes:
            out[policy] = dict(episodes[policy])
    else:
        out[policy] = dict((policy_params or {}).get(policy, {}) or {})
        out["policy_packages"] = list(policy_packages or [])
    return out


def method_params_of(method_params: dict[str, Any], methods: list[str]) -> dict[str, Any]:
    """``method_params`` of the listed methods only: the settings of a method no job runs rerun nothing."""
    return {m: method_params[m] for m in methods if m in method_params}


def library_version(name: str) -> str:
    """The installed version of distribution ``name``, '' when it is not installed."""
    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return ""


def method_module_file(method: str, method_params: dict[str, Any], method_packages: list[str]) -> Path | None:
    """The source file of the module behind ``method`` (``method_params.<method>.module``, else its
    name): ``actvh/methods/<module>.py`` for a built-in one, else found in ``method_packages``
    (importing the package, not the module); None when there is none."""
    import importlib.util

    module = (method_params.get(method) or {}).get("module", method)
    builtin = Path(__file__).parents[1] / "methods" / f"{module}.py"
    if builtin.is_file():
        return builtin
    for pkg in method_packages or []:
        try:
            spec = importlib.util.find_spec(f"{pkg}.{module}")
        except (ImportError, ValueError):
            continue
        if spec is not None and spec.origin:
            return Path(spec.origin)
    return None


def library_files_used(src: Path) -> list[str]:
    """The ``actvh/``-relative files of the library modules that ``src`` imports, directly or through them
    (read from the import statements, none executed): the ones a method's results depend on beyond its
    own source, such as ``shape/gpis.py`` for ``gpis``. The ``actvh.methods`` package and the files of
    :data:`EVALUATION_CODE` are left out (they are counted already)."""
    import ast

    root = Path(__file__).parents[1]  # actvh/

    def module_file(name: str) -> Path | None:
        parts = name.split(".")[1:]
        for candidate in (root.joinpath(*parts).with_suffix(".py"), root.joinpath(*parts, "__init__.py")):
            if parts and candidate.is_file():
                return candidate
        return None

    def imported(path: Path) -> set[str]:
        names = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), filename=str(path))):
            if isinstance(node, ast.Import):
                names.update(a.name for a in node.names)
            elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
                for a in node.names:  # `from actvh.shape import gpis` is the module; `import fit_gpis`, the package
                    sub = f"{node.module}.{a.name}"
                    names.add(sub if module_file(sub) else node.module)
        return {n for n in names if n.startswith("actvh.") and n.split(".")[1] != "methods"}

    seen: dict[str, Path] = {}
    todo = [src]
    while todo:
        for name in imported(todo.pop()):
            path = module_file(name)
            rel = path.relative_to(root).as_posix() if path else None
            if rel and rel not in seen and rel not in EVALUATION_CODE:
                seen[rel] = path
                todo.append(path)
    return sorted(seen)


def library_code(src: Path | None) -> dict[str, str]:
    """sha256 of each file of :func:`library_files_used` by ``src`` (none without a source file)."""
    root = Path(__file__).parents[1]  # actvh/
    return {rel: sha256_file(root / rel) for rel in library_files_used(src)} if src else {}


def evaluation_code() -> dict[str, str]:
    """sha256 of each file of :data:`EVALUATION_CODE`, by its ``actvh/``-relative name."""
    root = Path(__file__).parents[1]  # actvh/
    return {name: sha256_file(root / name) for name in EVALUATION_CODE}


def evaluation_libraries() -> dict[str, str]:
    """The installed versions of :data:`EVALUATION_LIBRARIES` ('' for one that is not installed)."""
    return {name: library_version(name) for name in EVALUATION_LIBRARIES}


def method_code(method: str, method_params: dict[str, Any], method_packages: list[str],
                metrics: dict[str, Any]) -> dict[str, Any]:
    """What one method's meshes depend on besides the episode's files: its module and parameters, the
    sha256 of its source and of the evaluation code (:func:`evaluation_code`), the library versions
    and the evaluation's seed. The rule ``method_code`` writes it to ``results/methods/<method>.json``
    (rerun when it changes), an input of that method's grasp jobs: they then rerun when it changes,
    not whenever an evaluation job reruns (adding a method reruns every evaluation job, each keeping
    the methods that did not change)."""
    src = method_module_file(method, method_params, method_packages)
    out = {"method": method, "params": dict(method_params.get(method) or {}),
           "source": sha256_file(src) if src else "", "code": evaluation_code(),
           "libraries": evaluation_libraries(), "seed": int((metrics or {}).get("seed", 0))}
    uses = library_code(src)
    if uses:  # only where there are any: the fingerprints of methods that use no library module stay as they were
        out["uses"] = uses
    return out


def custom_object_of(custom_objects: dict[str, str], name: str) -> dict[str, str]:
    """``custom_objects`` restricted to object ``name`` (empty for a YCB object): adding or moving
    another custom object does not rerun this object's dataset job."""
    return {name: custom_objects[name]} if name in custom_objects else {}
