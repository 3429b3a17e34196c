"""The GRU the paper's model is built from: its parameters, and one way to run them.

The cell is the TensorFlow 1.x GRU of the official code,
``h' = u * h + (1 - u) * tanh(W_c [x; r * h] + b_c)`` with ``[r, u] = sigmoid(W_g [x; h] + b_g)``:
the reset gate multiplies the state *before* the candidate's matrix product (PyTorch's
``nn.GRUCell`` applies it after). Its initialisation decides which numbers come out, so
the official one is the default: Glorot-uniform over each full [input; state] kernel, gate
biases 1, candidate bias 0. ``init="pytorch"`` gives PyTorch's defaults instead.

A forward pass runs a stack of cells through an :class:`Unroll`, the narrow interface a
forecaster calls: ``sequence`` consumes a whole sequence whose frames are known in
advance (an encoder), ``step`` takes one input (a decoder feeding back its predictions).
Two implementations compute the same numbers:

- ``"reference"`` (:class:`ReferenceUnroll`, below): one plain PyTorch expression per step,
  readable against the formula above, differentiable by autograd, and capturable whole by
  ``torch.compile``. It runs on any device and dtype.
- ``"fused"`` (:mod:`motionlab.models.fused`): the same arithmetic arranged for a CPU at
  batch 16, where a step costs memory traffic and bookkeeping rather than arithmetic:
  one autograd node per encoder sequence and per decoder step, weight gradients deferred
  to one product per sequence, the elementwise work in C++.

``"auto"`` (the default) picks the fused one for float32 weights on a CPU once its C++
part builds, at batches up to ``FUSED_MAX_BATCH`` (training's 16, the official protocol's
120 windows), and the reference everywhere else (CUDA, float64, no compiler, and the
thousands of windows of the larger protocols, where the products dominate and the plain
row-major layout is faster).
"""

from __future__ import annotations

import math
from typing import Literal, Protocol

import torch
from torch import nn

from motionlab.errors import ConfigError

Init = Literal["tensorflow", "pytorch"]
Impl = Literal["auto", "fused", "reference"]
IMPLS: tuple[str, ...] = ("auto", "fused", "reference")
#: Above this batch ``auto`` runs the reference (measured: 2,816 windows ran 1.6x faster).
FUSED_MAX_BATCH = 256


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


class Unroll(Protocol):
    """One forward pass of a :class:`GRUStack`; states are one (B, H) tensor per layer."""

    def sequence(self, inputs: torch.Tensor, states: list[torch.Tensor]) -> list[torch.Tensor]:
        """Consume (B, T, in) inputs; return the states after the last step."""
        ...

    def step(self, inputs: torch.Tensor, states: list[torch.Tensor]) -> list[torch.Tensor]:
        """One step on (B, in) inputs; return the new states."""
        ...


class ReferenceUnroll:
    """Each layer's cell applied step by step, exactly as the formula reads."""

    def __init__(self, cells: nn.ModuleList) -> None:
        self.cells = cells

    def step(self, inputs: torch.Tensor, states: list[torch.Tensor]) -> list[torch.Tensor]:
        new = []
        for cell, state in zip(self.cells, states, strict=True):
            inputs = cell(inputs, state)
            new.append(inputs)
        return new

    def sequence(self, inputs: torch.Tensor, states: list[torch.Tensor]) -> list[torch.Tensor]:
        for t in range(inputs.shape[1]):
            states = self.step(inputs[:, t], states)
        return states


class GRUStack(nn.Module):
    """``num_layers`` TF-style GRU cells, each reading the state of the one below."""

    def __init__(
        self,
        input_size: int,
        hidden_size: int,
        num_layers: int = 1,
        init: Init = "tensorflow",
        impl: Impl = "auto",
    ) -> None:
        super().__init__()
        if impl not in IMPLS:
            raise ConfigError(f"model.impl must be one of {', '.join(IMPLS)}, got {impl!r}")
        self.hidden_size, self.impl = hidden_size, impl
        self.cells = nn.ModuleList(
            TFGRUCell(input_size if i == 0 else hidden_size, hidden_size, init)
            for i in range(num_layers)
        )

    def zero_states(self, batch: int, like: torch.Tensor) -> list[torch.Tensor]:
        return [like.new_zeros(batch, self.hidden_size) for _ in self.cells]

    def unroll(self, steps: int, batch: int = 1) -> Unroll:
        """The implementation for a pass of about ``steps`` steps over ``batch`` sequences
        (the fused one shares its per-sequence buffers between the steps)."""
        if self.implementation(batch) == "reference":
            return ReferenceUnroll(self.cells)
        from motionlab.models.fused import FusedUnroll

        return FusedUnroll(self.cells, steps)

    def implementation(self, batch: int = 1) -> str:
        """``"fused"`` or ``"reference"``: what ``impl`` means for the weights as they are
        and a batch of this size. On a GPU that is the reference, which ``torch.compile``
        captures whole (forward and backward, CUDA graphs included); compiling on a CPU
        keeps the fused steps (out of the graph), which stay the faster there."""
        if self.impl != "auto":
            return self.impl
        weight = self.cells[0].gate_state_weight
        if weight.device.type != "cpu" or weight.dtype != torch.float32:
            return "reference"
        if batch > FUSED_MAX_BATCH:
            return "reference"
        if torch.compiler.is_compiling():  # whether the C++ part builds is decided eagerly
            return "fused"
        from motionlab.models.fused import native

        return "fused" if native.ops() is not None else "reference"
