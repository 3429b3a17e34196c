"""Running the paper's GRU: a stack of its cells (:mod:`motionlab.models.gru_cell`, the TF
1.x formulation and initialisation) behind one narrow interface, in two implementations.

A forward pass runs a stack of cells through an :class:`Unroll`, the narrow interface a
forecaster calls: ``sequence`` consumes a whole sequence whose frames are known in
advance (an encoder), ``step`` takes one input (a decoder feeding back its predictions).
Two implementations compute the same numbers:

- ``"reference"`` (:class:`ReferenceUnroll`, below): one plain PyTorch expression per step,
  readable against the cell's formula, differentiable by autograd, and capturable whole by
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

from typing import Literal, Protocol

import torch
from torch import nn

from motionlab.errors import ConfigError
from motionlab.models.gru_cell import Init, TFGRUCell

Impl = Literal["auto", "fused", "reference"]
IMPLS: tuple[str, ...] = ("auto", "fused", "reference")
#: Above this batch ``auto`` runs the reference (measured: 2,816 windows ran 1.6x faster).
FUSED_MAX_BATCH = 256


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
