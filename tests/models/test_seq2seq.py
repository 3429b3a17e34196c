"""The seq2seq GRU: the TF cell's formula, initialisation, tying, residual, decoding."""

from __future__ import annotations

import math

import pytest
import torch

from motionlab.models import Seq2SeqGRU, TFGRUCell

torch.manual_seed(0)


def unique_parameters(module: torch.nn.Module) -> int:
    return sum(p.numel() for p in module.parameters())


def test_cell_is_the_tensorflow_gru_formula() -> None:
    cell = TFGRUCell(5, 7)
    x, h = torch.randn(3, 5), torch.randn(3, 7)
    w_gates = torch.cat([cell.input_kernel[:, :14], cell.gate_state_weight.T])  # [in+H, 2H]
    w_cand = torch.cat([cell.input_kernel[:, 14:], cell.candidate_state_weight.T])  # [in+H, H]
    r, u = torch.sigmoid(torch.cat([x, h], 1) @ w_gates + cell.bias[:14]).split(7, dim=1)
    c = torch.tanh(torch.cat([x, r * h], 1) @ w_cand + cell.bias[14:])
    assert torch.allclose(cell(x, h), u * h + (1 - u) * c, atol=1e-6)


def test_tensorflow_initialisation() -> None:
    cell = TFGRUCell(54, 1024)
    h = 1024
    gate_bound = math.sqrt(6 / (54 + h + 2 * h))
    cand_bound = math.sqrt(6 / (54 + h + h))
    gates = torch.cat([cell.input_kernel[:, : 2 * h].flatten(), cell.gate_state_weight.flatten()])
    assert gates.abs().max() <= gate_bound
    assert gates.std().item() == pytest.approx(gate_bound / math.sqrt(3), rel=0.01)
    assert cell.candidate_state_weight.abs().max() <= cand_bound
    assert cell.candidate_state_weight.std().item() == pytest.approx(
        cand_bound / math.sqrt(3), rel=0.01
    )
    assert torch.all(cell.bias[: 2 * h] == 1.0) and torch.all(cell.bias[2 * h :] == 0.0)
    model = Seq2SeqGRU(54, hidden_size=64)
    assert model.output.weight.abs().max() <= 0.04 and model.output.bias.abs().max() <= 0.04


def test_pytorch_initialisation_is_one_option_away() -> None:
    cell = TFGRUCell(10, 64, init="pytorch")
    assert cell.bias.abs().max() <= 1 / 8 and not torch.all(cell.bias[:128] == 1.0)


def test_tied_shares_one_gru_untied_has_two() -> None:
    tied, untied = Seq2SeqGRU(20, 16, tied=True), Seq2SeqGRU(20, 16, tied=False)
    gru = unique_parameters(tied.decoder)
    assert tied.encoder is tied.decoder
    assert unique_parameters(tied) == gru + unique_parameters(tied.output)
    assert unique_parameters(untied) == 2 * gru + unique_parameters(untied.output)


def test_zeroed_output_layer_makes_residual_repeat_last_frame() -> None:
    model = Seq2SeqGRU(12, 16, residual=True)
    torch.nn.init.zeros_(model.output.weight)
    torch.nn.init.zeros_(model.output.bias)
    observed = torch.randn(4, 50, 12)
    assert torch.equal(model(observed, 25), observed[:, -1:].expand(4, 25, 12))


def test_prediction_length_is_free() -> None:
    model = Seq2SeqGRU(12, 16)
    assert model(torch.randn(2, 50, 12), 25).shape == (2, 25, 12)
    assert model(torch.randn(2, 50, 12), 3).shape == (2, 3, 12)


def captured_layer_outputs(model: Seq2SeqGRU, run, monkeypatch) -> list[torch.Tensor]:
    """The output layer's result at every decoder step, gradients retained."""
    outputs: list[torch.Tensor] = []

    def keep(_module, _inputs, output):
        output.retain_grad()
        outputs.append(output)

    handle = model.output.register_forward_hook(keep)
    try:
        run()
    finally:
        handle.remove()
    return outputs


def test_sampling_gradient_flows_through_fed_back_predictions(monkeypatch) -> None:
    model = Seq2SeqGRU(6, 8, decoding="sampling")
    observed = torch.randn(2, 50, 6)
    holder = {}
    outputs = captured_layer_outputs(
        model, lambda: holder.update(y=model(observed, 3)), monkeypatch
    )
    assert len(outputs) == 3
    holder["y"][:, -1].sum().backward()
    # the first step's output reaches the last prediction only through being fed back
    assert outputs[0].grad is not None and outputs[0].grad.abs().sum() > 0


def test_supervised_decoding_feeds_ground_truth(monkeypatch) -> None:
    model = Seq2SeqGRU(6, 8, decoding="supervised")
    observed, targets = torch.randn(2, 50, 6), torch.randn(2, 3, 6)
    holder = {}
    outputs = captured_layer_outputs(
        model, lambda: holder.update(y=model(observed, 3, targets=targets)), monkeypatch
    )
    assert len(outputs) == 3
    holder["y"][:, -1].sum().backward()
    assert outputs[0].grad is None or outputs[0].grad.abs().sum() == 0
    changed = targets.clone()
    changed[:, 0] += 1.0
    a, b = model(observed, 3, targets=targets), model(observed, 3, targets=changed)
    assert torch.equal(a[:, 0], b[:, 0]) and not torch.allclose(a[:, 1], b[:, 1])
    # without targets (evaluation) it forecasts from its own predictions
    sampler = Seq2SeqGRU(6, 8, decoding="sampling")
    sampler.load_state_dict(model.state_dict())
    assert torch.equal(model(observed, 3), sampler(observed, 3))


def test_a_seed_draws_the_same_weights_as_the_tensorflow_layout() -> None:
    """A seed gives the TF-layout draws, in the TF order: the state kernels are those
    draws transposed to (out, in)."""
    torch.manual_seed(7)
    cell = TFGRUCell(5, 4)
    torch.manual_seed(7)
    gate_bound, cand_bound = math.sqrt(6 / (5 + 4 + 8)), math.sqrt(6 / (5 + 4 + 4))
    inputs = torch.empty(5, 12)
    inputs[:, :8].uniform_(-gate_bound, gate_bound)
    gate_state = torch.empty(4, 8).uniform_(-gate_bound, gate_bound)
    inputs[:, 8:].uniform_(-cand_bound, cand_bound)
    candidate_state = torch.empty(4, 4).uniform_(-cand_bound, cand_bound)
    assert torch.equal(cell.input_kernel, inputs)
    assert torch.equal(cell.gate_state_weight, gate_state.T)
    assert torch.equal(cell.candidate_state_weight, candidate_state.T)
