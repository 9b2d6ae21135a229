"""Touch policies behind one interface (:class:`actvh.policies.base.Policy`), registered by name.

Built in: ``"actvh"`` (:mod:`.actvh`, uncertainty of the IGR shape samples), ``"random"``
(:mod:`.random_policy`), ``"gpis"`` (:mod:`.gpis_policy`); the fair-comparison ones: ``"random_free"``
(random, skipping swept space as Act-VH does), ``"actvh_paper"`` (the paper's maximum-variance rule) and
``"oracle"`` (:mod:`.oracle`, an analysis ceiling that reads the true mesh: never a robot's policy).
Their settings are the config's ``episodes.<name>`` blocks. A policy's ``needs_variance`` says whether
it reads the shape samples' variance, ``uses_ground_truth`` whether it reads the true mesh.

A policy of your own is one module in a package named in config ``policy_packages`` (imported
from the working directory, as ``method_packages`` are) and one name in ``policies``::

    # mypolicies/top_first.py
    DEFAULTS = {"max_candidates": 5}          # its settings: config policy_params.top_first
    def propose(state, rng, params):           # or propose(state, rng)
        ...                                    # -> list of TouchCandidate, best first
        return candidates                      # or (candidates, info_dict)

``state`` is a :class:`PolicyState` (the cloud, the reconstruction's mesh and occupancy, the
shape samples' variance when the policy is in ``episodes.uncertainty_policies``, earlier touches,
``state.is_reachable``); ``rng`` a ``numpy.random.Generator`` seeded from the episode, the
policy and the step. ``make_policy(name, params, packages)`` builds either kind. A module may set
``NEEDS_VARIANCE = True`` (it reads ``state.variance``) and ``USES_GROUND_TRUTH = True`` (it reads
``state.ground_truth_mesh_m``: an analysis policy); both are False when absent.
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil
from types import ModuleType

import numpy as np

from actvh.policies.actvh import ActVHPaperPolicy, ActVHPolicy
from actvh.policies.base import Policy, PolicyError, PolicyState, TouchCandidate, check_params, checked_candidates
from actvh.policies.gpis_policy import GPISPolicy
from actvh.policies.oracle import OraclePolicy
from actvh.policies.random_policy import RandomFreePolicy, RandomPolicy

#: the built-in policies; their settings live in the config's ``episodes.<name>`` blocks
BUILTIN_POLICIES: dict[str, type] = {"actvh": ActVHPolicy, "random": RandomPolicy, "gpis": GPISPolicy,
                                     "random_free": RandomFreePolicy, "actvh_paper": ActVHPaperPolicy,
                                     "oracle": OraclePolicy}
POLICIES = BUILTIN_POLICIES  # the earlier name


class ModulePolicy:
    """A user's policy module behind the :class:`Policy` interface.

    module : the module (``propose``, optional ``DEFAULTS``); params : its settings, ``DEFAULTS``
    updated by config ``policy_params.<name>`` (an unknown key raises :class:`PolicyError`).
    """

    def __init__(self, name: str, module: ModuleType, params: dict | None = None):
        self.name = name
        self.module = module
        defaults = dict(getattr(module, "DEFAULTS", {}) or {})
        unknown = set(params or {}) - set(defaults)
        if unknown:
            raise PolicyError(f"policy_params.{name}: unknown setting(s) {sorted(unknown)}; "
                              f"{module.__name__} knows {sorted(defaults)}")
        self.params = {**defaults, **(params or {})}
        self.last_info: dict = {}
        self.needs_variance = bool(getattr(module, "NEEDS_VARIANCE", False))
        self.uses_ground_truth = bool(getattr(module, "USES_GROUND_TRUTH", False))
        self._takes_params = len(inspect.signature(module.propose).parameters) >= 3

    def propose(self, state: PolicyState, rng: np.random.Generator) -> list[TouchCandidate]:
        """The module's candidates, checked (:func:`actvh.policies.base.checked_candidates`); an exception
        inside the module or a wrong return type is a :class:`PolicyError` naming the policy."""
        where = f"{self.name} ({self.module.__name__}.propose)"
        try:
            out = (self.module.propose(state, rng, dict(self.params)) if self._takes_params
                   else self.module.propose(state, rng))
        except Exception as exc:
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else "no message"
            raise PolicyError(f"policy {where} raised {type(exc).__name__}: {first}") from exc
        candidates, info = checked_candidates(where, out)
        self.last_info = {"candidates": len(candidates), **info}
        return candidates


def _import_package(pkg_name: str) -> ModuleType:
    try:
        return importlib.import_module(pkg_name)
    except ImportError as err:
        raise PolicyError(f"policy package {pkg_name!r} (config 'policy_packages') cannot be imported: "
                          f"{err}") from err


def _modules(pkg: ModuleType) -> set[str]:
    return {i.name for i in pkgutil.iter_modules(getattr(pkg, "__path__", []))
            if not i.name.startswith("_") and not i.ispkg}


def available_policies(packages: list[str] | tuple = ()) -> list[str]:
    """The built-in policy names and the modules of the given ``policy_packages`` (sorted)."""
    names = set(BUILTIN_POLICIES)
    for pkg_name in packages or []:
        names |= _modules(_import_package(pkg_name))
    return sorted(names)


def make_policy(name: str, params: dict | None = None, packages: list[str] | tuple = ()) -> Policy:
    """The policy called ``name`` with settings ``params``: a built-in one (its ``episodes.<name>``
    block) or module ``name`` of one of ``packages`` (config ``policy_packages``; its
    ``policy_params.<name>``). A user module of a built-in's name is refused."""
    if name in BUILTIN_POLICIES:
        return BUILTIN_POLICIES[name](**(params or {}))
    for pkg_name in packages or []:
        pkg = _import_package(pkg_name)
        if name in _modules(pkg):
            module = importlib.import_module(f"{pkg_name}.{name}")
            if not callable(getattr(module, "propose", None)):
                raise PolicyError(f"policy module {module.__name__} has no function propose(state, rng[, params])")
            return ModulePolicy(name, module, params)
    raise PolicyError(f"unknown policy {name!r} in config 'policies'; available: {available_policies(packages)} "
                      f"(built in, and the modules of policy_packages {list(packages or [])})")


def policy_settings(name: str, episodes: dict, policy_params: dict | None = None) -> dict:
    """The settings a policy gets: ``episodes.<name>`` for a built-in policy, ``policy_params.<name>``
    for a user's."""
    if name in BUILTIN_POLICIES:
        return dict((episodes or {}).get(name, {}) or {})
    return dict((policy_params or {}).get(name, {}) or {})


def check_policy_config(policies: list[str], episodes: dict, policy_params: dict | None = None,
                        packages: list[str] | tuple = ()) -> list[Policy]:
    """Build every policy of config ``policies`` before any job starts, so that an unknown name or
    setting stops the run with a :class:`PolicyError` naming the config key."""
    if len(set(policies)) != len(policies):
        raise PolicyError(f"config 'policies' lists a policy twice: {policies}")
    stray = sorted(set(policy_params or {}) & set(BUILTIN_POLICIES))
    if stray:
        raise PolicyError(f"policy_params: {stray} are built-in policies; their settings are episodes.<name>")
    known = available_policies(packages)
    unknown = [p for p in (episodes or {}).get("uncertainty_policies", []) if p not in known]
    if unknown:
        raise PolicyError(f"episodes.uncertainty_policies: unknown policy name(s) {unknown}; available: {known}")
    out = []
    for name in policies:
        try:
            out.append(make_policy(name, policy_settings(name, episodes, policy_params), packages))
        except PolicyError:
            raise
        except (TypeError, ValueError) as exc:
            raise PolicyError(f"policy {name!r}: {exc}") from exc
    return out


__all__ = ["BUILTIN_POLICIES", "POLICIES", "Policy", "PolicyState", "TouchCandidate", "PolicyError",
           "checked_candidates",
           "ModulePolicy", "available_policies", "make_policy", "policy_settings", "check_policy_config",
           "check_params", "ActVHPolicy", "ActVHPaperPolicy", "RandomPolicy", "RandomFreePolicy", "GPISPolicy",
           "OraclePolicy"]
