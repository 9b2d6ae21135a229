"""Touch policies behind one interface (:class:`actvh.policies.base.Policy`), registered by name.

``make_policy(name, params)`` builds one: ``"actvh"`` (:mod:`.actvh`, uncertainty of the IGR
shape samples), ``"random"`` (:mod:`.random_policy`), ``"gpis"`` (:mod:`.gpis_policy`).
"""

from __future__ import annotations

from actvh.policies.actvh import ActVHPolicy
from actvh.policies.base import Policy, PolicyState, TouchCandidate
from actvh.policies.gpis_policy import GPISPolicy
from actvh.policies.random_policy import RandomPolicy

POLICIES = {"actvh": ActVHPolicy, "random": RandomPolicy, "gpis": GPISPolicy}


def make_policy(name: str, params: dict | None = None) -> Policy:
    """The policy called ``name`` with settings ``params`` (config ``episodes.<name>``)."""
    if name not in POLICIES:
        raise ValueError(f"unknown policy {name!r} in config 'policies'; known: {sorted(POLICIES)}")
    return POLICIES[name](**(params or {}))


__all__ = ["POLICIES", "Policy", "PolicyState", "TouchCandidate", "make_policy",
           "ActVHPolicy", "RandomPolicy", "GPISPolicy"]
