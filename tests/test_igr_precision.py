import numpy as np
import pytest
import torch

from actvh.igr import precision as P
from actvh.igr.network import IGRModel, IGRNetwork


def test_cpu_flags_are_read_from_cpuinfo_text():
    text = "flags\t\t: fpu sse avx512f avx512_bf16 amx_bf16 amx_tile\n"
    assert P.cpu_flags(text) == {"avx512_bf16", "amx_bf16", "amx_tile"}
    assert P.cpu_flags("flags : fpu sse avx2\n") == set()


def test_auto_follows_the_capability_and_explicit_settings_stay(monkeypatch):
    monkeypatch.setattr(P, "bf16_is_fast", lambda device="cpu": (False, "no bf16 units (test)"))
    assert P.resolve_precision("auto")[0] == "fp32"
    assert "no bf16 units" in P.resolve_precision("auto")[1]
    monkeypatch.setattr(P, "bf16_is_fast", lambda device="cpu": (True, "AMX (test)"))
    assert P.resolve_precision("auto")[0] == "bf16"
    assert P.resolve_precision("fp32")[0] == "fp32" and P.resolve_precision("bf16")[0] == "bf16"
    with pytest.raises(ValueError, match="igr.completion.precision"):
        P.resolve_precision("fp16", key="igr.completion.precision")


def test_amx_means_bf16_without_timing(monkeypatch):
    P.bf16_evidence.cache_clear()
    monkeypatch.setattr(P, "cpu_flags", lambda cpuinfo=None: {"amx_bf16", "avx512_bf16"})
    monkeypatch.setattr(P, "_matmul_seconds", lambda *a, **k: pytest.fail("timed although AMX is listed"))
    try:
        fast, why = P.bf16_is_fast("cpu")
        assert fast and "AMX" in why
    finally:
        P.bf16_evidence.cache_clear()


def test_a_timed_decision_keeps_its_times_out_of_the_reason(monkeypatch):
    """Two runs' episode.json differ only in keys named as times (tests/slurm/compare_trees.py): the reason
    text carries no measured time; the times are matmul_*_s; the log line still quotes them."""
    P.bf16_evidence.cache_clear()
    monkeypatch.setattr(P, "cpu_flags", lambda cpuinfo=None: {"avx512_bf16"})
    times = iter([0.00136, 0.00095])
    monkeypatch.setattr(P, "_matmul_seconds", lambda *a, **k: next(times))
    try:
        e = P.bf16_evidence("cpu")
        assert e["fast"] is True and e["matmul_fp32_s"] == 0.00136 and e["matmul_bf16_s"] == 0.00095
        assert " ms" not in e["why"] and "1.36" not in e["why"] and "0.95" not in e["why"], e["why"]
        assert "fp32 1.36 ms, bf16 0.95 ms" in P.bf16_is_fast("cpu")[1]
    finally:
        P.bf16_evidence.cache_clear()


def test_sign_sdf_has_the_fp32_sign_on_either_kind_of_cpu(monkeypatch):
    torch.manual_seed(0)
    net = IGRNetwork(latent_size=4, width=32, depth=3, skip_in=(2,), softplus_beta=100, geometric_init=True,
                     radius_init=0.5)
    model = IGRModel(network=net, latents=torch.zeros(1, 4))
    pts = np.random.default_rng(0).uniform(-1, 1, (4000, 3)).astype(np.float32)
    z = np.zeros(4, np.float32)
    ref = np.sign(model.sdf(z, pts))
    for fast in (True, False):
        monkeypatch.setattr(P, "bf16_is_fast", lambda device="cpu", f=fast: (f, "test"))
        assert np.array_equal(np.sign(model.sign_sdf(z, pts)), ref)
