"""The straightforward port of the paper's model, kept as the reference for the fast one.

Every step concatenates [input; state] and multiplies by the full TF kernels, and autograd
accumulates weight gradients step by step: the way a direct port of the official code
reads. :class:`~motionlab.models.seq2seq.Seq2SeqGRU` must compute the same numbers; the
tests and ``benchmarks/train_step.py`` compare the two on the same parameters.
"""

from __future__ import annotations

import torch

from motionlab.models.seq2seq import Seq2SeqGRU, TFGRUCell


def naive_cell(cell: TFGRUCell, x: torch.Tensor, h: torch.Tensor) -> torch.Tensor:
    """One TF GRU step from the concatenated kernels."""
    n = cell.hidden_size
    gate_kernel = torch.cat([cell.input_kernel[:, : 2 * n], cell.gate_state_weight.T])
    candidate_kernel = torch.cat([cell.input_kernel[:, 2 * n :], cell.candidate_state_weight.T])
    gates = torch.sigmoid(torch.cat([x, h], 1) @ gate_kernel + cell.bias[: 2 * n])
    reset, update = gates[:, :n], gates[:, n:]
    candidate = torch.tanh(torch.cat([x, reset * h], 1) @ candidate_kernel + cell.bias[2 * n :])
    return update * h + (1 - update) * candidate


def naive_forward(
    model: Seq2SeqGRU,
    observed: torch.Tensor,
    future_frames: int,
    targets: torch.Tensor | None = None,
) -> torch.Tensor:
    """What ``model(observed, future_frames, targets)`` computes, one plain step at a time."""
    states = [observed.new_zeros(len(observed), model.hidden_size) for _ in range(model.num_layers)]

    def step(stack, frame):
        inputs = frame
        for i, cell in enumerate(stack.cells):
            states[i] = naive_cell(cell, inputs, states[i])
            inputs = states[i]

    for t in range(observed.shape[1] - 1):
        step(model.encoder, observed[:, t])
    frame, outputs = observed[:, -1], []
    for t in range(future_frames):
        step(model.decoder, frame)
        prediction = model.output(states[-1]) + (frame if model.residual else 0)
        outputs.append(prediction)
        supervised = model.decoding == "supervised" and targets is not None
        frame = targets[:, t] if supervised else prediction
    return torch.stack(outputs, 1)
