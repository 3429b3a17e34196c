"""The prior-work optimiser's form of momentum, and its preset's schedule."""

from __future__ import annotations

import pytest
import torch
from conftest import compose_config
from hydra.utils import instantiate

from motionlab.training.optim import VelocitySGD


def trajectory(optimizer_class, rates, **options) -> list[float]:
    """Minimise 0.5 * p^2 from p = 1 with the given rate at each step."""
    p = torch.nn.Parameter(torch.tensor([1.0]))
    optimizer = optimizer_class([p], lr=rates[0], **options)
    seen = []
    for rate in rates:
        for group in optimizer.param_groups:
            group["lr"] = rate
        p.grad = p.detach().clone()  # the gradient of 0.5 p^2
        optimizer.step()
        seen.append(p.item())
    return seen


def test_by_hand_two_steps() -> None:
    """v1 = -lr*g0 = -0.1; p1 = 0.9. v2 = 0.5*(-0.1) - 0.1*0.9 = -0.14; p2 = 0.76."""
    assert trajectory(VelocitySGD, [0.1, 0.1], momentum=0.5) == pytest.approx([0.9, 0.76])


def test_equals_torch_momentum_while_the_rate_is_constant_and_not_after_a_drop() -> None:
    constant = [0.01] * 20
    ours = trajectory(VelocitySGD, constant, momentum=0.99)
    torch_form = trajectory(torch.optim.SGD, constant, momentum=0.99)
    assert ours == pytest.approx(torch_form, rel=1e-5)
    dropped = [0.01] * 10 + [0.001] * 10
    ours = trajectory(VelocitySGD, dropped, momentum=0.99)
    torch_form = trajectory(torch.optim.SGD, dropped, momentum=0.99)
    assert ours[9] == pytest.approx(torch_form[9], rel=1e-5)
    # after the drop torch rescales the whole velocity; ours keeps the old one
    assert abs(ours[10] - ours[9]) > 5 * abs(torch_form[10] - torch_form[9])


def test_the_preset_drops_the_rate_tenfold_past_1500_and_4500() -> None:
    cfg = compose_config("train", "optim=prior_work")
    p = torch.nn.Parameter(torch.zeros(1))
    optimizer = instantiate(cfg.optim.optimizer)([p])
    scheduler = instantiate(cfg.optim.scheduler)(optimizer)
    assert isinstance(optimizer, VelocitySGD)
    rates = []
    for _ in range(5000):
        rates.append(optimizer.param_groups[0]["lr"])
        p.grad = torch.zeros(1)
        optimizer.step()
        scheduler.step()
    assert rates[1499] == pytest.approx(1e-3) and rates[1500] == pytest.approx(1e-4)
    assert rates[4499] == pytest.approx(1e-4) and rates[4500] == pytest.approx(1e-5)
