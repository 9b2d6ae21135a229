"""Adam for the latent optimisation, without ``torch.optim``.

The completion's few small tensors (the latents (C, d) and the frame shifts (C,)) need only Adam's
arithmetic. ``torch.optim.Optimizer`` imports ``torch._dynamo`` the first time one is built (about
1 s on the machines this project runs on, 1,000 modules), and a touch episode's first completion
paid that inside its first step. :class:`Adam` computes the update of ``torch.optim.Adam`` with its
defaults on CPU tensors (``foreach`` is off there: the single-tensor path), operation for operation,
so that the parameters it gives are bit-identical to ``torch.optim.Adam``'s
(``tests/test_igr_adam.py`` checks it step by step). No weight decay, amsgrad or maximize.
"""

from __future__ import annotations

from collections.abc import Iterable

import torch


class Adam:
    """Adam with ``torch.optim.Adam``'s update (betas (0.9, 0.999), eps 1e-8, no weight decay).

    groups : ``[{"params": [tensor, ...], "lr": float}, ...]`` as for ``torch.optim``; each tensor
        is updated in place by :meth:`step` from its ``.grad``.
    """

    def __init__(self, groups: Iterable[dict], betas: tuple[float, float] = (0.9, 0.999), eps: float = 1e-8):
        self.beta1, self.beta2, self.eps = float(betas[0]), float(betas[1]), float(eps)
        self.groups = []
        for g in groups:
            lr = float(g["lr"])
            if not lr >= 0:
                raise ValueError(f"Adam: learning rate must be >= 0, got {lr}")
            params = list(g["params"])
            for p in params:
                if p.device.type != "cpu" or not p.is_floating_point():
                    raise ValueError(f"Adam: parameters must be floating-point CPU tensors, "
                                     f"got {p.dtype} on {p.device}")
            self.groups.append({"params": params, "lr": lr})
        # per parameter: the step count (float32, as torch.optim keeps it), first and second moments
        self.state: dict[int, tuple[torch.Tensor, torch.Tensor, torch.Tensor]] = {}

    def zero_grad(self) -> None:
        """Drop every parameter's gradient (``set_to_none=True``)."""
        for g in self.groups:
            for p in g["params"]:
                p.grad = None

    @torch.no_grad()
    def step(self) -> None:
        """One Adam update of every parameter that has a gradient."""
        beta1, beta2, eps = self.beta1, self.beta2, self.eps
        for g in self.groups:
            lr = g["lr"]
            for p in g["params"]:
                if p.grad is None:
                    continue
                grad = p.grad
                if id(p) not in self.state:
                    self.state[id(p)] = (torch.tensor(0.0, dtype=torch.float32),
                                         torch.zeros_like(p, memory_format=torch.preserve_format),
                                         torch.zeros_like(p, memory_format=torch.preserve_format))
                step_t, exp_avg, exp_avg_sq = self.state[id(p)]
                step_t += 1
                exp_avg.lerp_(grad, 1 - beta1)
                exp_avg_sq.mul_(beta2).addcmul_(grad, grad, value=1 - beta2)
                step = step_t.item()
                bias_correction1 = 1 - beta1**step
                bias_correction2 = 1 - beta2**step
                step_size = lr / bias_correction1
                bias_correction2_sqrt = bias_correction2**0.5
                denom = (exp_avg_sq.sqrt() / bias_correction2_sqrt).add_(eps)
                p.addcdiv_(exp_avg, denom, value=-step_size)
