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

from motionlab.models.packed import PackedWeight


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
        # the pairs are recorded in the precision the steps' products ran in (bf16 under
        # autocast); the weight is (out, in), so its gradient is grads^T @ inputs
        grad = torch.cat(pairs.grads).T @ torch.cat(pairs.inputs)
        pairs.inputs.clear()
        pairs.grads.clear()
        return grad, None, None


class _Unpacked:
    """``grad @ w`` on the contiguous weight."""

    def __init__(self, weight: torch.Tensor) -> None:
        self.weight = weight

    def __call__(self, grad: torch.Tensor) -> torch.Tensor:
        return grad @ self.weight


class DeferredWeight:
    """One (out, in) weight over the steps of one sequence: cast and packed once for the
    forward products (``x @ w.T``) and, at the first backward, for the backward ones
    (``grad @ w``), plus the bookkeeping that turns the steps' backwards into one
    gradient product.

    Packing for the backward needs the weight transposed, and a transposed copy is slow on
    a CPU (fp32 2048 x 1024: ~7 ms, 15x a plain copy); measured side by side in whole
    training steps, it pays in bf16 (1.74x vs 1.49x the plain loop) and loses in fp32
    (1.14x vs 1.27x), so fp32 multiplies by the contiguous weight as it is.

    Pass :attr:`handle` to every autograd Function that uses the weight (it orders the
    final product after their backwards) and call :meth:`record` in their backward, as
    :mod:`motionlab.models.gru_step` does.
    """

    def __init__(self, weight: torch.Tensor) -> None:
        device = weight.device.type
        self.dtype = (
            torch.get_autocast_dtype(device) if torch.is_autocast_enabled(device) else weight.dtype
        )
        with torch.no_grad():
            self._cast = weight.to(self.dtype)
        self.forward = PackedWeight(self._cast)
        self._backward: PackedWeight | None = None
        self.requires_grad = torch.is_grad_enabled() and weight.requires_grad
        self._pairs = _Pairs()
        self.handle = (
            _CollectWeightGrad.apply(weight, self._pairs, self.dtype)
            if self.requires_grad
            else weight
        )

    def backward(self, grad: torch.Tensor) -> torch.Tensor:
        """``grad @ w``: the input gradient of one step's product."""
        if self._backward is None:
            packs = self.dtype == torch.bfloat16
            self._backward = PackedWeight(self._cast.T) if packs else _Unpacked(self._cast)
        return self._backward(grad)

    def record(self, x: torch.Tensor, grad: torch.Tensor) -> None:
        """Keep one step's (input, output gradient) for the weight's gradient."""
        self._pairs.inputs.append(x)
        self._pairs.grads.append(grad)
