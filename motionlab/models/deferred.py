"""Weight gradients of a recurrent matrix product, accumulated over time in one product.

Autograd gives a weight used at every one of T steps T separate outer-product gradients,
each the size of the weight, and sums them one by one: for a 1024-unit GRU with a batch of
16 that is memory traffic, not arithmetic, and it dominates a training step on a CPU.
Here each step's backward only stores its (input, output-gradient) pair; once every step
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
    def forward(ctx, weight: torch.Tensor, pairs: _Pairs) -> torch.Tensor:  # type: ignore[override]
        ctx.pairs = pairs
        ctx.weight_dtype = weight.dtype
        ctx.set_materialize_grads(False)
        return weight.view_as(weight)

    @staticmethod
    def backward(ctx, _unused: torch.Tensor | None):  # type: ignore[override]
        pairs: _Pairs = ctx.pairs
        if not pairs.inputs:
            return None, None
        # under autocast the stored gradients may be bf16/fp16: the one product runs in the
        # weight's own precision
        inputs = torch.cat(pairs.inputs).to(ctx.weight_dtype)
        grad = inputs.T @ torch.cat(pairs.grads).to(ctx.weight_dtype)
        pairs.inputs.clear()
        pairs.grads.clear()
        return grad, None


class _DeferredMatmul(Function):
    """``x @ weight`` whose weight gradient is left to :class:`_CollectWeightGrad`."""

    @staticmethod
    def forward(
        ctx,
        x: torch.Tensor,
        weight: torch.Tensor,
        pairs: _Pairs,  # type: ignore[override]
    ) -> torch.Tensor:
        ctx.save_for_backward(x, weight)
        ctx.pairs = pairs
        return x @ weight

    @staticmethod
    def backward(ctx, grad: torch.Tensor):  # type: ignore[override]
        x, weight = ctx.saved_tensors
        if ctx.needs_input_grad[1]:
            ctx.pairs.inputs.append(x)
            ctx.pairs.grads.append(grad)
        grad_x = grad @ weight.T.to(grad.dtype) if ctx.needs_input_grad[0] else None
        return grad_x, None, None


class RecurrentProduct:
    """``x @ weight`` for every step of one sequence, weight gradient in one product.

    Make one per weight per forward pass; outside autograd it is a plain product.
    """

    def __init__(self, weight: torch.Tensor) -> None:
        self.deferred = torch.is_grad_enabled() and weight.requires_grad
        device = weight.device.type
        if torch.is_autocast_enabled(device):
            # autocast caches the low-precision copy of a leaf weight, but the alias below
            # is not a leaf: cast once per sequence here rather than at every step
            weight = weight.to(torch.get_autocast_dtype(device))
        if self.deferred:
            self.pairs = _Pairs()
            self.weight = _CollectWeightGrad.apply(weight, self.pairs)
        else:
            self.weight = weight

    def __call__(self, x: torch.Tensor) -> torch.Tensor:
        if self.deferred:
            return _DeferredMatmul.apply(x, self.weight, self.pairs)
        return x @ self.weight
