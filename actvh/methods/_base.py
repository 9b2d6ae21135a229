"""The method interface: :class:`Method`, its errors, the registry and the mesh helpers
(re-exported by :mod:`actvh.methods`, whose docstring describes a method module)."""

from __future__ import annotations

import importlib
import inspect
import pkgutil
from dataclasses import dataclass, field
from types import ModuleType

import numpy as np
import trimesh

BUILTIN_PACKAGE = "actvh.methods"


class MethodFailed(RuntimeError):
    """Raised by a method that cannot reconstruct the cloud; the message is the recorded reason."""


class MethodError(ValueError):
    """A configuration error: unknown method, bad module, unknown parameter."""


@dataclass
class Method:
    """A registered method: its ``name`` in the config, the module and its merged parameters."""

    name: str
    module: ModuleType
    params: dict = field(default_factory=dict)

    @property
    def cloud_only(self) -> bool:
        """The module's ``CLOUD_ONLY`` (default False): the same cloud always gives the same mesh."""
        flag = getattr(self.module, "CLOUD_ONLY", False)
        return bool(flag(dict(self.params)) if callable(flag) else flag)

    @property
    def takes_context(self) -> bool:
        return len(inspect.signature(self.module.reconstruct).parameters) >= 4

    def __call__(self, points_m: np.ndarray, normals_m: np.ndarray, context: dict | None = None
                 ) -> trimesh.Trimesh:
        if self.takes_context:
            return self.module.reconstruct(points_m, normals_m, dict(self.params), dict(context or {}))
        return self.module.reconstruct(points_m, normals_m, dict(self.params))


def _packages(packages) -> list[str]:
    return [BUILTIN_PACKAGE] + [p for p in (packages or []) if p != BUILTIN_PACKAGE]


def available_methods(packages: list[str] | tuple = ()) -> list[str]:
    """Names of the method modules in ``actvh.methods`` and in the given user packages (sorted)."""
    names = set()
    for pkg_name in _packages(packages):
        try:
            pkg = importlib.import_module(pkg_name)
        except ImportError as err:
            raise MethodError(f"method package {pkg_name!r} (config 'method_packages') cannot be "
                              f"imported: {err}") from err
        for info in pkgutil.iter_modules(getattr(pkg, "__path__", [])):
            if not info.name.startswith("_") and not info.ispkg:
                names.add(info.name)
    return sorted(names)


def _import_method_module(module_name: str, packages) -> ModuleType:
    for pkg_name in reversed(_packages(packages)):  # user packages first: they may override
        try:
            pkg = importlib.import_module(pkg_name)
        except ImportError as err:
            raise MethodError(f"method package {pkg_name!r} (config 'method_packages') cannot be "
                              f"imported: {err}") from err
        names = {i.name for i in pkgutil.iter_modules(getattr(pkg, "__path__", []))}
        if module_name in names:
            return importlib.import_module(f"{pkg_name}.{module_name}")
    raise MethodError(f"unknown method {module_name!r} in config 'methods'; available: "
                      f"{available_methods(packages)} (packages {_packages(packages)})")


def get_method(name: str, params: dict | None = None, packages: list[str] | tuple = ()) -> Method:
    """The method called ``name`` with its ``DEFAULTS`` updated by ``params`` (config
    ``method_params.<name>``). ``params["module"]`` names the module when it differs from ``name``.

    Raises :class:`MethodError` for an unknown name, a module without ``reconstruct`` or a
    parameter the module does not declare in ``DEFAULTS`` (when it declares any).
    """
    params = dict(params or {})
    module_name = params.pop("module", name)
    module = _import_method_module(module_name, packages)
    if not callable(getattr(module, "reconstruct", None)):
        raise MethodError(f"method module {module.__name__} has no function reconstruct(points_m, "
                          f"normals_m, params)")
    defaults = dict(getattr(module, "DEFAULTS", {}) or {})
    unknown = set(params) - set(defaults)
    if defaults and unknown:
        raise MethodError(f"unknown parameter(s) {sorted(unknown)} in config 'method_params.{name}'; "
                          f"{module_name} knows {sorted(defaults)}")
    return Method(name=name, module=module, params={**defaults, **params})


def check_method_config(methods: list[str], method_params: dict | None = None,
                        packages: list[str] | tuple = ()) -> list[Method]:
    """Resolve every name of config ``methods`` before any job starts; a :class:`MethodError`
    names the method and the config key at fault. Returns the resolved methods."""
    if len(set(methods)) != len(methods):
        raise MethodError(f"config 'methods' lists a method twice: {methods}")
    return [get_method(name, (method_params or {}).get(name, {}), packages) for name in methods]


def check_mesh(mesh, min_extent_m: float = 1e-4) -> str | None:
    """Why a reconstruction is degenerate (a short reason), or None when it is usable."""
    if not isinstance(mesh, trimesh.Trimesh):
        return f"returned {type(mesh).__name__}, not a trimesh.Trimesh"
    if len(mesh.faces) == 0 or len(mesh.vertices) == 0:
        return "empty mesh (no faces)"
    if not np.isfinite(mesh.vertices).all():
        return "non-finite vertices"
    if not mesh.area > 0:
        return "zero surface area"
    if float(np.ptp(mesh.vertices, axis=0).max()) < min_extent_m:
        return f"mesh smaller than {min_extent_m * 1000:g} mm"
    return None


def open3d_cloud(points_m: np.ndarray, normals_m: np.ndarray | None = None):
    """An ``open3d.geometry.PointCloud`` from (n, 3) arrays."""
    import open3d as o3d

    pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.asarray(points_m, dtype=float)))
    if normals_m is not None:
        pcd.normals = o3d.utility.Vector3dVector(np.asarray(normals_m, dtype=float))
    return pcd


def from_open3d(mesh) -> trimesh.Trimesh:
    """The authors' clean-up of an Open3D mesh (orient, drop degenerate/duplicate/non-manifold),
    then ``trimesh.repair.fix_inversion``; returns a trimesh.Trimesh."""
    mesh.orient_triangles()
    mesh.remove_degenerate_triangles()
    mesh.remove_duplicated_vertices()
    mesh.remove_duplicated_triangles()
    mesh.remove_non_manifold_edges()
    out = trimesh.Trimesh(np.asarray(mesh.vertices), np.asarray(mesh.triangles), process=True)
    if len(out.faces):
        trimesh.repair.fix_inversion(out)
    return out
