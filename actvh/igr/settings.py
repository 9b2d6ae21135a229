"""The completion's settings as one object, built once where the config is read.

:class:`CompletionSettings` holds the ``igr.completion`` block (:data:`COMPLETION_DEFAULTS`, the schema's
defaults) and the three training keys the completion's Eikonal samples share with training
(``local_sigma``, ``global_extent``, ``uniform_fraction``; None: the value that trained the checkpoint).
The episode and ``next-touch`` build it from the ``igr:`` block (:meth:`CompletionSettings.from_config`)
and pass it down: :func:`actvh.episode.step.run_step`, then :func:`actvh.igr.complete`. The model itself carries
only its weights, latents and how to evaluate them (device, ``igr.blas``, ``igr.grid``).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

#: The training keys (``igr:``) that the completion's Eikonal samples read; None in the settings: the
#: checkpoint's own training value (:attr:`actvh.igr.IGRModel.train_config`), else the schema default.
SAMPLING_DEFAULTS: dict[str, float] = {"local_sigma": 0.01, "global_extent": 1.8, "uniform_fraction": 0.125}


@dataclass(frozen=True)
class CompletionSettings:
    """``igr.completion`` (its keys and schema defaults, in the schema's order; the descriptions are in
    ``workflow/schemas/config.schema.yaml``) plus the Eikonal sampling keys (None: the checkpoint's)."""

    steps: int = 300
    steps_after_touch: int = 150
    warm_start: bool = False
    sample_every: int = 50
    points_per_step: int = 256
    lr: float = 0.005
    cool_fraction: float = 0.0
    cool_lr_factor: float = 0.1
    latent_weight: float = 0.01
    normal_weight: float = 1.0
    eikonal_weight: float = 0.1
    init_std: float | None = None
    warm_start_std: float = 0.001
    precision: str = "fp32"
    gradient: str = "manual"
    optimise_offset: bool = True
    offset_lr: float = 0.005
    offset_min: float = -0.1
    offset_max: float = 0.8
    touch_normals: str = "none"
    refit_frame: bool | str = True
    shape_samples: str = "chains"
    chains: int = 3
    reconstruction: str = "chain"
    common_seed: bool = False
    free_space: bool = True
    free_space_weight: float = 1.0
    free_space_points_per_step: int = 128
    free_space_region: str = "all"
    local_sigma: float | None = None
    global_extent: float | None = None
    uniform_fraction: float | None = None

    @classmethod
    def from_config(cls, igr_config: dict[str, Any] | None) -> "CompletionSettings":
        """The settings of an ``igr:`` block: its ``completion`` sub-block over the defaults, and its
        sampling keys where it has them. An unknown ``igr.completion`` key raises ValueError naming it."""
        igr_config = dict(igr_config or {})
        block = dict(igr_config.get("completion") or {})
        unknown = sorted(set(block) - set(COMPLETION_DEFAULTS))
        if unknown:
            raise ValueError(f"igr.completion: unknown setting(s) {unknown}; known: {sorted(COMPLETION_DEFAULTS)}")
        sampling = {k: igr_config[k] for k in SAMPLING_DEFAULTS if igr_config.get(k) is not None}
        return cls(**block, **sampling)

    def replace(self, **changes: Any) -> "CompletionSettings":
        """A copy with ``changes`` applied; an unknown key raises ValueError naming it."""
        unknown = sorted(set(changes) - {f.name for f in dataclasses.fields(self)})
        if unknown:
            raise ValueError(f"unknown completion setting(s) {unknown}")
        return dataclasses.replace(self, **changes)

    def record(self) -> dict[str, Any]:
        """The ``igr.completion`` keys and values, in :data:`COMPLETION_DEFAULTS`' order (episode.json)."""
        return {k: getattr(self, k) for k in COMPLETION_DEFAULTS}

    def sampling(self, train_config: dict[str, Any] | None = None) -> tuple[float, float, float]:
        """(local_sigma, global_extent, uniform_fraction) of the Eikonal samples: these settings', else
        ``train_config``'s (the checkpoint's training block), else the schema defaults."""
        train_config = train_config or {}
        return tuple(float(getattr(self, k) if getattr(self, k) is not None else train_config.get(k, d))
                     for k, d in SAMPLING_DEFAULTS.items())


#: schema defaults of ``igr.completion``, the fields of :class:`CompletionSettings` but the sampling keys
#: (tests/test_defaults.py checks them against the schema).
COMPLETION_DEFAULTS: dict[str, Any] = {f.name: f.default for f in dataclasses.fields(CompletionSettings)
                                       if f.name not in SAMPLING_DEFAULTS}
