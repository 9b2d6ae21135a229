"""Pipeline support: the config's checks, the provenance of every job's inputs, logging. Above
:mod:`actvh.core`, :mod:`actvh.data` and :mod:`actvh.igr` (a config's model is checked when it is read);
the methods and the episode use it to read a config and fingerprint their code.

``config_check`` (:func:`load_config`, the schema and the lists, :class:`ConfigError`), ``provenance``
(the settings and code each rule's jobs depend on), ``logs`` (a rule's log file). The names below are
exported lazily (:mod:`actvh.core.lazy`).
"""

from actvh.core.lazy import lazy_exports

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    "config_check": ["ConfigError", "check_config", "load_config"],
    "provenance": ["episode_params", "evaluation_code", "method_code"],
    "logs": ["failure_line", "setup_logging"],
})
