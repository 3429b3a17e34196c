"""Weight gradients of a recurrent matrix product, accumulated over time in one product.

Autograd gives a weight used at every one of T steps T separate outer-product gradients,
each the size of the weight, and sums them one by one: for a 1024-unit GRU with a batch of
16 that is memory traffic, not arithmetic, and it dominates a training step on a CPU.
Here each step's backward only records its (input, output-gradient) pair; once every step
is done the weight's gradient is one (T*B x H)^T (T*B x K) product. Same sum, other order.
"""

from __future__ import annotations

import torch
from torch.autograd import Function


class _Pairs:
    """(input, output gradient) of every use of one weight in one forward pass."""

    def __init__(self) -> None:
        self.inputs: list[torch.Tensor] = []
        self.grads: list[torch.Tensor] = []


class _CollectWeightGrad(Function):
    """An alias of the weight whose backward runs after all its uses' backwards."""

    @staticmethod
    def forward(ctx, weight: torch.Tensor, pairs: _Pairs, dtype: torch.dtype) -> torch.Tensor:  # type: ignore[override]
        ctx.pairs, ctx.dtype = pairs, dtype
        ctx.set_materialize_grads(False)
        return weight.view_as(weight)

    @staticmethod
    def backward(ctx, _unused: torch.Tensor | None):  # type: ignore[override]
        pairs: _Pairs = ctx.pairs
        if not pairs.inputs:
            return None, None, None
        # the one product runs in the precision the steps ran in (bf16 under autocast);
        # the weight is (out, in), so its gradient is grads^T @ inputs
        inputs = torch.cat(pairs.inputs).to(ctx.dtype)
        grad = torch.cat(pairs.grads).to(ctx.dtype).T @ inputs
        pairs.inputs.clear()
        pairs.grads.clear()
        return grad, None, None


def operand_layouts(weight: torch.Tensor, dtype: torch.dtype) -> tuple[torch.Tensor, torch.Tensor]:
    """The right operands of ``x @ w.T`` (forward) and ``grad @ w`` (backward) for an
    (out, in) weight, cast once per sequence to the precision the steps run in.

    No layout copies: measured with 16-row products of a 2048 x 1024 weight on the
    project's CPU, fp32 (MKL) and bf16 (oneDNN) both run near their best on a transposed
    view in the forward and the contiguous weight in the backward; a transposed copy made
    per training step costs more than it saves.
    """
    with torch.no_grad():
        cast = weight.to(dtype)
    return cast.T, cast


class DeferredWeight:
    """One weight over the steps of one sequence: its product operands, cast and laid out
    once, and the bookkeeping that turns the steps' backwards into one gradient product.

    Pass :attr:`handle` to every autograd Function that uses the weight (it orders the
    final product after their backwards) and call :meth:`record` in their backward, as
    :mod:`motionlab.models.gru_step` does.
    """

    def __init__(self, weight: torch.Tensor) -> None:
        device = weight.device.type
        self.dtype = (
            torch.get_autocast_dtype(device) if torch.is_autocast_enabled(device) else weight.dtype
        )
        self.forward_operand, self.backward_operand = operand_layouts(weight, self.dtype)
        self.requires_grad = torch.is_grad_enabled() and weight.requires_grad
        self._pairs = _Pairs()
        self.handle = (
            _CollectWeightGrad.apply(weight, self._pairs, self.dtype)
            if self.requires_grad
            else weight
        )

    def record(self, x: torch.Tensor, grad: torch.Tensor) -> None:
        """Keep one step's (input, output gradient) for the weight's gradient."""
        self._pairs.inputs.append(x)
        self._pairs.grads.append(grad)
