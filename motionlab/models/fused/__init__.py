"""The fused CPU implementation of :class:`motionlab.models.gru.Unroll`.

It computes what :class:`~motionlab.models.gru.ReferenceUnroll` computes (tests compare
losses and every gradient in float64 and at full size in fp32), arranged for a CPU at
batch 16, where one training step is memory traffic and bookkeeping, not arithmetic:

- the encoder's steps are one autograd node and each decoder step one node, whose
  backward is the chain rule written out (:mod:`.step`), instead of ~20 nodes per step;
- tensors are feature-major (features, B), so each product is ``W @ x`` with the weight
  as the left operand, streamed once (:mod:`.deferred` says why that matters);
- every weight used once per step gets its gradient as one product per sequence instead
  of one outer product per step (:mod:`.deferred`); the encoder's input projections are
  one product for all its steps;
- the elementwise work between a step's two products is one vectorised C++ pass
  (:mod:`.native`, built on first use; a Python version of the same pass otherwise).

Precision: states and elementwise work stay fp32 under bf16 autocast; the recurrent
products run in bf16; the input projections stay fp32 (small products, whose bf16 result
would only be cast back).
"""

from __future__ import annotations

import torch
from torch import nn
from torch.autograd import Function

from motionlab.models.fused.deferred import DeferredWeight, deferred_linear
from motionlab.models.fused.step import tf_gru_sequence, tf_gru_step
from motionlab.models.gru_cell import TFGRUCell


class CellProducts:
    """A cell's weights over the ``uses`` steps of one forward pass, gradients deferred:
    the two state products and, for inputs that arrive one step at a time (a decoder's),
    the input projection."""

    def __init__(self, cell: TFGRUCell, uses: int) -> None:
        self.cell = cell
        self.gates = DeferredWeight(cell.gate_state_weight, uses)
        self.candidate = DeferredWeight(cell.candidate_state_weight, uses)
        self.inputs = DeferredWeight(cell.input_kernel.T, uses, autocast=False)


class FusedUnroll:
    """One forward pass over a stack of :class:`~motionlab.models.gru_cell.TFGRUCell`."""

    def __init__(self, cells: nn.ModuleList, steps: int) -> None:
        self.products = [CellProducts(cell, steps) for cell in cells]

    def sequence(self, inputs: torch.Tensor, states: list[torch.Tensor]) -> list[torch.Tensor]:
        """(B, T, in): each layer's inputs projected in one product, its steps one node."""
        layer_inputs = inputs.permute(2, 1, 0)  # feature-major (in, T, B)
        finals = []
        for product, state in zip(self.products, states, strict=True):
            with torch.autocast(inputs.device.type, enabled=False):
                projected = _project_inputs(product.cell, layer_inputs.to(state))
            outputs, final = tf_gru_sequence(projected, state, product.gates, product.candidate)
            finals.append(final)
            layer_inputs = outputs.transpose(0, 1)  # (H, T, B) for the layer above
        return finals

    def step(self, inputs: torch.Tensor, states: list[torch.Tensor]) -> list[torch.Tensor]:
        """(B, in): one node per layer; states come back as (B, H) views."""
        new: list[torch.Tensor] = []
        for product, state in zip(self.products, states, strict=True):
            below = inputs if not new else new[-1]
            projected = deferred_linear(below.T.to(state), product.inputs, product.cell.bias)
            new.append(tf_gru_step(projected, state, product.gates, product.candidate))
        return new


def _project_inputs(cell: TFGRUCell, inputs: torch.Tensor) -> torch.Tensor:
    """Feature-major (in, T, B) -> (3H, T, B): the input part of every gate, biases
    included, for all steps in one product."""
    columns = inputs.reshape(cell.input_size, -1)
    projected = _KernelTimesColumns.apply(columns, cell.input_kernel, cell.bias)
    return projected.view(3 * cell.hidden_size, *inputs.shape[1:])


class _KernelTimesColumns(Function):
    """``kernel.T @ x + bias`` for an (in, out) kernel and (in, N) columns. Autograd's
    own backward of that product builds the kernel's gradient as (out, in) from a
    transposed copy of the (out, N) output gradient; here it is ``x @ d.T``, in the
    kernel's own layout."""

    @staticmethod
    def forward(ctx, x: torch.Tensor, kernel: torch.Tensor, bias: torch.Tensor) -> torch.Tensor:  # type: ignore[override]
        ctx.save_for_backward(x, kernel)
        return torch.addmm(bias[:, None], kernel.T, x)

    @staticmethod
    def backward(ctx, d_out: torch.Tensor):  # type: ignore[override]
        x, kernel = ctx.saved_tensors
        d_x = kernel @ d_out if ctx.needs_input_grad[0] else None
        d_kernel = x @ d_out.T if ctx.needs_input_grad[1] else None
        d_bias = d_out.sum(1) if ctx.needs_input_grad[2] else None
        return d_x, d_kernel, d_bias
