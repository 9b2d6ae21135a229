"""Lazy package exports: a package's public names, imported from their module on first use.

A layer package (:mod:`actvh.core`, :mod:`actvh.data`, ...) names its public API in ``__init__.py``
without importing every module at once: a job that needs one reader does not pay for the rest, and a
module run as a program (``python -m actvh.core.files``, ``python -m actvh.data.assets``) is not imported
twice. Usage, in a package's ``__init__.py``::

    __getattr__, __dir__, __all__ = lazy_exports(__name__, {"frame": ["NormFrame", "to_norm"], ...})
"""

from __future__ import annotations

import importlib
from collections.abc import Callable


def lazy_exports(package: str, modules: dict[str, list[str]]) -> tuple[Callable, Callable, list[str]]:
    """``(__getattr__, __dir__, __all__)`` for ``package``: each name of ``modules[module]`` is read from
    ``package.module`` when first asked for (PEP 562). A name listed twice is an error."""
    where: dict[str, str] = {}
    for module, names in modules.items():
        for name in names:
            if name in where:
                raise ValueError(f"{package}: {name} exported by both .{where[name]} and .{module}")
            where[name] = module

    def __getattr__(name: str):
        if name not in where:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        return getattr(importlib.import_module(f"{package}.{where[name]}"), name)

    def __dir__() -> list[str]:
        return sorted(set(where) | set(modules))

    return __getattr__, __dir__, sorted(where)
