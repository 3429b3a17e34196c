"""The prior-work architectures (ERD, LSTM-3LR) and their peephole LSTM."""

from __future__ import annotations

import pytest
import torch

from motionlab.models.erd import ERD
from motionlab.models.lstm import PeepholeLSTMCell
from motionlab.models.lstm3lr import LSTM3LR


def lstm(inputs: int, hidden: int) -> int:
    """Parameters of a peephole LSTM: 4 gates' input and state weights and biases, and
    3 diagonal peepholes."""
    return 4 * hidden * (inputs + hidden) + 4 * hidden + 3 * hidden


def fc(inputs: int, outputs: int) -> int:
    return inputs * outputs + outputs


def count(model: torch.nn.Module) -> int:
    return sum(p.numel() for p in model.parameters())


def test_erd_has_the_sizes_of_the_authors_code() -> None:
    """54 -> FC 500 -> FC 500 -> LSTM 1000 -> LSTM 1000 on 1500 -> FC 500, 100, 54."""
    expected = (
        fc(54, 500)
        + fc(500, 500)
        + lstm(500, 1000)
        + lstm(1500, 1000)
        + fc(2000, 500)
        + fc(500, 100)
        + fc(100, 54)
    )
    assert count(ERD(54)) == expected


def test_lstm3lr_has_the_sizes_of_the_authors_code() -> None:
    """54 -> LSTM 1000 -> LSTM 1000 on 1054 -> LSTM 1000 on 1054 -> FC 3000 -> 54."""
    expected = lstm(54, 1000) + 2 * lstm(1054, 1000) + fc(3000, 54)
    assert count(LSTM3LR(54)) == expected


def test_without_peepholes_the_cell_is_pytorchs_lstm_cell() -> None:
    """PyTorch's LSTMCell uses the same gate order (input, forget, cell, output)."""
    torch.manual_seed(0)
    cell = PeepholeLSTMCell(7, 5)
    with torch.no_grad():
        cell.peephole.zero_()
        cell.bias.uniform_(-0.5, 0.5)
    reference = torch.nn.LSTMCell(7, 5)
    with torch.no_grad():
        reference.weight_ih.copy_(cell.input_weight)
        reference.weight_hh.copy_(cell.state_weight)
        reference.bias_ih.copy_(cell.bias)
        reference.bias_hh.zero_()
    x, h, c = torch.randn(3, 7), torch.randn(3, 5), torch.randn(3, 5)
    ours, theirs = cell(x, (h, c)), reference(x, (h, c))
    assert torch.allclose(ours[0], theirs[0], atol=1e-6)
    assert torch.allclose(ours[1], theirs[1], atol=1e-6)


def test_peepholes_read_the_cell_state() -> None:
    torch.manual_seed(0)
    cell = PeepholeLSTMCell(4, 3)
    x, h, c = torch.randn(2, 4), torch.randn(2, 3), torch.randn(2, 3)
    with_peepholes = cell(x, (h, c))
    with torch.no_grad():
        cell.peephole.zero_()
    assert not torch.allclose(with_peepholes[0], cell(x, (h, c))[0])


def test_the_gradient_into_the_previous_state_is_clipped_elementwise() -> None:
    torch.manual_seed(0)
    clipped, free = PeepholeLSTMCell(4, 3, state_grad_clip=25.0), PeepholeLSTMCell(4, 3)
    free.load_state_dict(clipped.state_dict())
    x, h0, c0 = torch.randn(2, 4), torch.randn(2, 3), torch.randn(2, 3)
    grads = {}
    for name, cell in (("clipped", clipped), ("free", free)):
        h, c = h0.clone().requires_grad_(), c0.clone().requires_grad_()
        new_h, new_c = cell(x, (h, c))
        (1e4 * (new_h.sum() + new_c.sum())).backward()
        grads[name] = (h.grad, c.grad)
    assert grads["free"][1].abs().max() > 25  # there was something to clip
    for clipped_grad, free_grad in zip(grads["clipped"], grads["free"], strict=True):
        assert torch.equal(clipped_grad, free_grad.clamp(-25, 25))


@pytest.mark.parametrize("model", [ERD(10, 8, 12, (8, 6)), LSTM3LR(10, 12)])
def test_they_forecast_by_feeding_back_their_predictions(model) -> None:
    observed = torch.randn(2, 50, 10)
    forecast = model(observed, 25)
    assert forecast.shape == (2, 25, 10)
    # the first forecast frame is the step after the last observed frame; the second
    # reads the first
    state = model.initial_state(2, observed)
    for t in range(50):
        first, state = model.step(observed[:, t], state)
    second, _ = model.step(first, state)
    assert torch.allclose(forecast[:, 0], first) and torch.allclose(forecast[:, 1], second)


def test_the_noise_schedule_of_the_authors() -> None:
    from motionlab.callbacks import noise_at

    expected = {0: 1e-5, 249: 1e-5, 250: 0.01, 499: 0.01, 500: 0.05, 1000: 0.1, 1300: 0.2}
    expected |= {1999: 0.2, 2000: 0.3, 2500: 0.5, 3299: 0.5, 3300: 0.7, 15000: 0.7}
    assert {k: noise_at(k) for k in expected} == expected


def test_input_noise_hits_half_of_the_frames_every_column() -> None:
    torch.manual_seed(0)
    model = LSTM3LR(54, 8)
    model.input_noise_std = 0.3
    frames = torch.zeros(200, 150, 54)
    noisy = model.noisy(frames)
    hit = (noisy != 0).any(dim=-1)
    assert hit.float().mean().item() == pytest.approx(0.5, abs=0.01)
    assert bool((noisy[hit] != 0).all())  # a chosen frame is noisy in every column
    assert noisy[hit].std().item() == pytest.approx(0.3, rel=0.02)
    model.input_noise_std = 0.0
    assert torch.equal(model.noisy(frames), frames)


@pytest.mark.parametrize("model", [ERD(6, 8, 10, (8, 6)), LSTM3LR(6, 10)])
def test_truncated_backpropagation_skips_the_first_steps(model) -> None:
    """150 input frames, truncation 100: no gradient flows back into the first 50 steps
    (their inputs, and through them the recurrent weights' first uses)."""
    torch.manual_seed(0)
    window = torch.randn(3, 151, 6, requires_grad=True)
    model.training_loss(window).backward()
    reached = window.grad.abs().sum(dim=(0, 2))
    assert torch.all(reached[:50] == 0) and torch.all(reached[51:] > 0)
    model.truncate = None  # without truncation the early inputs get gradient too
    window.grad = None
    model.training_loss(window).backward()
    assert torch.all(window.grad.abs().sum(dim=(0, 2))[:50] > 0)
    model.truncate = 100
