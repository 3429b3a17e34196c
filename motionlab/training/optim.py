"""Optimisers the configs build that PyTorch does not have as such.

``VelocitySGD`` is momentum SGD in the form the prior-work (S-RNN) code uses,
``v = momentum * v - lr * g; p = p + v``: the velocity is kept in parameter units, so
after a learning-rate drop the old velocity keeps its old step size and decays away.
PyTorch's ``SGD(momentum=...)`` keeps ``v = momentum * v + g`` and steps ``p -= lr * v``,
which rescales the whole velocity at once; the two agree only while the rate is constant.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable

import torch


class VelocitySGD(torch.optim.Optimizer):
    """``v = momentum * v - lr * grad; p += v`` per parameter."""

    def __init__(
        self, params: Iterable[torch.Tensor], lr: float = 1e-3, momentum: float = 0.99
    ) -> None:
        if lr <= 0 or not 0 <= momentum < 1:
            raise ValueError(f"VelocitySGD needs lr > 0 and 0 <= momentum < 1: {lr}, {momentum}")
        super().__init__(params, {"lr": lr, "momentum": momentum})

    @torch.no_grad()
    def step(self, closure: Callable[[], float] | None = None) -> float | None:
        loss = None
        if closure is not None:
            with torch.enable_grad():
                loss = closure()
        for group in self.param_groups:
            for p in group["params"]:
                if p.grad is None:
                    continue
                velocity = self.state[p].get("velocity")
                if velocity is None:
                    velocity = self.state[p]["velocity"] = torch.zeros_like(p)
                velocity.mul_(group["momentum"]).add_(p.grad, alpha=-group["lr"])
                p.add_(velocity)
        return loss
