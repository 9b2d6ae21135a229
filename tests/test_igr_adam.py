"""Tests of actvh.igr.adam: torch.optim.Adam's update bit for bit, without importing torch._dynamo."""

import subprocess
import sys
from pathlib import Path

import pytest
import torch

from actvh.igr.adam import Adam

REPO = Path(__file__).resolve().parents[1]


def _pair(lrs=(0.005, 0.02)):
    """Two copies of the same parameters (a (3, 8) latent block and (3,) shifts), one per optimiser."""
    gen = torch.Generator().manual_seed(0)
    start = [torch.randn(3, 8, generator=gen), torch.randn(3, generator=gen)]
    ours = [t.clone().requires_grad_(True) for t in start]
    ref = [t.clone().requires_grad_(True) for t in start]
    groups = lambda ps: [{"params": [ps[0]], "lr": lrs[0]}, {"params": [ps[1]], "lr": lrs[1]}]  # noqa: E731
    return ours, ref, Adam(groups(ours)), torch.optim.Adam(groups(ref))


def test_updates_are_bit_identical_to_torch_optim_adam_over_300_steps():
    ours, ref, opt, ref_opt = _pair()
    gen = torch.Generator().manual_seed(1)
    for step in range(300):
        scale = 10.0 ** (step % 7 - 3)  # gradients from 1e-3 to 1e3
        grads = [torch.randn(p.shape, generator=gen) * scale for p in ours]
        for ps in (ours, ref):
            for p, g in zip(ps, grads):
                p.grad = g.clone()
        if step % 50 == 7:  # a step where the shifts have no gradient: Adam leaves them and their state
            ours[1].grad = ref[1].grad = None
        opt.step()
        ref_opt.step()
        opt.zero_grad()
        ref_opt.zero_grad(set_to_none=True)
        for a, b in zip(ours, ref):
            assert torch.equal(a, b), f"step {step}: {a} != {b}"
    assert all(p.grad is None for p in ours)


def test_updates_follow_a_real_loss_like_torch_optim_adam():
    ours, ref, opt, ref_opt = _pair(lrs=(0.01, 0.01))
    target = torch.linspace(-1, 1, 8)
    loss_of = lambda ps: ((ps[0] - target) ** 2).sum() + torch.nn.functional.softplus(ps[1]).sum()  # noqa: E731
    first = float(loss_of(ours))
    for _ in range(100):
        for ps, o in ((ours, opt), (ref, ref_opt)):
            loss = loss_of(ps)
            o.zero_grad()
            loss.backward()
            o.step()
    assert torch.equal(ours[0], ref[0]) and torch.equal(ours[1], ref[1])
    assert float(loss_of(ours)) < 0.5 * first


def test_bad_settings_are_errors():
    with pytest.raises(ValueError, match="learning rate"):
        Adam([{"params": [torch.zeros(3, requires_grad=True)], "lr": -1.0}])
    with pytest.raises(ValueError, match="floating-point"):
        Adam([{"params": [torch.zeros(3, dtype=torch.int64)], "lr": 0.1}])


def test_a_completion_does_not_import_torch_dynamo():
    # torch.optim's first optimiser imports torch._dynamo (about 1 s); the completion must not
    code = (
        "import sys, numpy as np, torch\n"
        "from actvh.igr import CompletionSettings, IGRModel, Observation, build_network, complete\n"
        "cfg = {'latent_size': 4, 'width': 16, 'depth': 2, 'skip_in': [], 'completion': {'points_per_step': 32}}\n"
        "net = build_network(cfg)\n"
        "model = IGRModel(network=net, latents=torch.zeros(1, 4))\n"
        "pts = np.random.default_rng(0).normal(size=(64, 3)) * 0.05\n"
        "obs = Observation(pts, pts / np.linalg.norm(pts, axis=1, keepdims=True))\n"
        "c = complete(model, obs, CompletionSettings.from_config(cfg).replace(steps=3), seed=0)\n"
        "assert np.isfinite(c.losses).all()\n"
        "print('torch._dynamo' in sys.modules)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True,
                         env={"PYTHONPATH": str(REPO), "PATH": "/usr/bin:/bin"}, timeout=300)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip().splitlines()[-1] == "False"
