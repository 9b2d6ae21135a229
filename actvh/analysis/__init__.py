"""The study's analysis: paired statistics clustered by object, the policy comparison, results tables,
figures, and where a run's time went. Above the methods (it reads their files).

``stats`` (paired and object-clustered comparisons), ``comparison`` (every policy on the same episodes),
``tables`` (results tables replaced without losing rows), ``figures`` (the paper's figures),
``run_account`` (CPU by phase, per policy, per rule). The names below are exported lazily
(:mod:`actvh.core.lazy`).
"""

from actvh.core.lazy import lazy_exports

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    "stats": ["clustered_comparison", "clustered_table", "paired_comparison", "paired_table"],
    "comparison": ["policy_table", "settings_table"],
    "tables": ["replace_table"],
    "figures": ["METHOD_LABELS", "POLICY_LABELS", "method_colours", "touch_curves_figure"],
    "run_account": ["cost_tables", "phase_account"],
})
