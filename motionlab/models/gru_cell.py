"""The parameters of the paper's GRU cell and their initialisation.

The cell is the TensorFlow 1.x GRU of the official code,
``h' = u * h + (1 - u) * tanh(W_c [x; r * h] + b_c)`` with ``[r, u] = sigmoid(W_g [x; h] + b_g)``:
the reset gate multiplies the state *before* the candidate's matrix product (PyTorch's
``nn.GRUCell`` applies it after). Its initialisation decides which numbers come out, so
the official one is the default: Glorot-uniform over each full [input; state] kernel, gate
biases 1, candidate bias 0. ``init="pytorch"`` gives PyTorch's defaults instead.

The arithmetic lives in the implementations that run a stack of these cells: the reference
in :mod:`motionlab.models.gru`, which picks an implementation, and the fused one in
:mod:`motionlab.models.fused`, which needs only this module (never ``gru``).
"""

from __future__ import annotations

import math
from typing import Literal

import torch
from torch import nn

from motionlab.errors import ConfigError

Init = Literal["tensorflow", "pytorch"]


class TFGRUCell(nn.Module):
    """The parameters of one TF-formulation GRU cell (the arithmetic lives in the unrolls).

    The TF kernels are kept split into their input rows (``input_kernel``, (in, 3H):
    reset, update, candidate columns) and their state rows, stored (out, in) like an
    ``nn.Linear`` weight (``gate_state_weight`` (2H, H), ``candidate_state_weight`` (H, H)),
    so that the input part of many steps can be one product.
    """

    def __init__(self, input_size: int, hidden_size: int, init: Init = "tensorflow") -> None:
        super().__init__()
        self.input_size, self.hidden_size = input_size, hidden_size
        self.input_kernel = nn.Parameter(torch.empty(input_size, 3 * hidden_size))
        self.gate_state_weight = nn.Parameter(torch.empty(2 * hidden_size, hidden_size))
        self.candidate_state_weight = nn.Parameter(torch.empty(hidden_size, hidden_size))
        self.bias = nn.Parameter(torch.empty(3 * hidden_size))
        self.reset_parameters(init)

    @torch.no_grad()
    def reset_parameters(self, init: Init = "tensorflow") -> None:
        h = self.hidden_size
        if init == "tensorflow":
            # Glorot-uniform over the full [in + H, 2H] gate and [in + H, H] candidate kernels,
            # drawn in TF's (in, out) layout so that a seed gives the official draw order
            fan_in = self.input_size + h
            gate_bound = math.sqrt(6.0 / (fan_in + 2 * h))
            candidate_bound = math.sqrt(6.0 / (fan_in + h))
            self.input_kernel[:, : 2 * h].uniform_(-gate_bound, gate_bound)
            self.gate_state_weight.copy_(torch.empty(h, 2 * h).uniform_(-gate_bound, gate_bound).T)
            self.input_kernel[:, 2 * h :].uniform_(-candidate_bound, candidate_bound)
            self.candidate_state_weight.copy_(
                torch.empty(h, h).uniform_(-candidate_bound, candidate_bound).T
            )
            self.bias[: 2 * h].fill_(1.0)
            self.bias[2 * h :].zero_()
        elif init == "pytorch":
            bound = 1.0 / math.sqrt(h)
            for p in self.parameters():
                p.uniform_(-bound, bound)
        else:
            raise ConfigError(f"model.init must be 'tensorflow' or 'pytorch', got {init!r}")

    def forward(self, inputs: torch.Tensor, state: torch.Tensor) -> torch.Tensor:
        """(B, in) inputs and (B, H) state -> the next state (B, H), as the formula reads."""
        h = self.hidden_size
        gates = torch.sigmoid(
            inputs @ self.input_kernel[:, : 2 * h]
            + state @ self.gate_state_weight.T
            + self.bias[: 2 * h]
        )
        reset, update = gates[:, :h], gates[:, h:]
        candidate = torch.tanh(
            inputs @ self.input_kernel[:, 2 * h :]
            + (reset * state) @ self.candidate_state_weight.T
            + self.bias[2 * h :]
        )
        return update * state + (1 - update) * candidate
