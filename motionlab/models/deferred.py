"""A recurrent weight over one sequence: products with the big matrix on the left, and
its gradient accumulated over time in one product.

Two things make a batch-16 recurrent step slow on a CPU, and both are about the 8 MB
weight rather than the 16 rows multiplying it:

* ``x @ W.T`` (16 x K times K x N) is slow at 16 rows (the GEMM prepares the whole
  weight at every call; packing it once recovered most of the loss).
  ``W @ x.T`` (N x K times K x 16) streams the weight once as the left operand and is
  about 1.8x faster (fp32, 59 steps of a 2048 x 1024 and a 1024 x 1024 weight on the
  project's CPU: 63 -> 33 ms; bf16 26 -> 17 ms). The cell therefore works on
  feature-major (features x batch) tensors, see :mod:`motionlab.models.gru_step`.
  The backward's ``W.T @ g`` wants ``W.T`` contiguous: one transposed copy per sequence,
  made at the first backward (~4 ms for both weights), where ``g @ W`` would cost more.
* Autograd gives a weight used at T steps T separate outer-product gradients, each the
  size of the weight, summed one by one: memory traffic, not arithmetic. Here each
  step's backward records its (output gradient, input) pair and, once every step is
  done, the gradient is one (N x T*B) (T*B x K) product. Same sum, other order.
"""

from __future__ import annotations

import torch
from torch.autograd import Function


class _Pairs:
    """(output gradient, input) of every use of one weight in one forward pass, each
    feature-major: (N, B) and (K, B)."""

    def __init__(self) -> None:
        self.grads: list[torch.Tensor] = []
        self.inputs: list[torch.Tensor] = []


class _CollectWeightGrad(Function):
    """An alias of the weight whose backward runs after all its uses' backwards."""

    @staticmethod
    def forward(ctx, weight: torch.Tensor, pairs: _Pairs) -> torch.Tensor:  # type: ignore[override]
        ctx.pairs = pairs
        ctx.set_materialize_grads(False)
        return weight.view_as(weight)

    @staticmethod
    def backward(ctx, _unused: torch.Tensor | None):  # type: ignore[override]
        pairs: _Pairs = ctx.pairs
        if not pairs.inputs:
            return None, None
        # recorded in the precision the steps' products ran in (bf16 under autocast);
        # autograd casts the result to the weight's dtype
        grad = torch.cat(pairs.grads, dim=1) @ torch.cat(pairs.inputs, dim=1).T
        pairs.grads.clear()
        pairs.inputs.clear()
        return grad, None


class DeferredWeight:
    """One (out, in) weight over the steps of one sequence, cast once to the precision the
    products run in (autocast's, if on).

    Pass :attr:`handle` to every autograd Function that uses the weight (it orders the
    final gradient product after their backwards) and call :meth:`record` in their
    backward, as :mod:`motionlab.models.gru_step` does.
    """

    @torch.compiler.disable  # see gru_step.tf_gru_step
    def __init__(self, weight: torch.Tensor) -> None:
        device = weight.device.type
        self.dtype = (
            torch.get_autocast_dtype(device) if torch.is_autocast_enabled(device) else weight.dtype
        )
        with torch.no_grad():
            self._weight = weight.to(self.dtype)
        self._transposed: torch.Tensor | None = None
        self.requires_grad = torch.is_grad_enabled() and weight.requires_grad
        self._pairs = _Pairs()
        self.handle = weight
        if self.requires_grad:
            self.handle = _CollectWeightGrad.apply(weight, self._pairs)

    def cast(self, x: torch.Tensor) -> torch.Tensor:
        """``x`` in the products' precision (itself when that is its own)."""
        return x.to(self.dtype)

    def times(self, x: torch.Tensor) -> torch.Tensor:
        """``W @ x`` for feature-major (in, B) ``x`` already :meth:`cast`."""
        return self._weight @ x

    def transposed_times(self, grad: torch.Tensor) -> torch.Tensor:
        """``W.T @ grad`` for feature-major (out, B) ``grad`` already :meth:`cast`: a step's
        input gradient."""
        if self._transposed is None:
            self._transposed = self._weight.T.contiguous()
        return self._transposed @ grad

    def record(self, grad: torch.Tensor, x: torch.Tensor) -> None:
        """Keep one step's (output gradient, input), both :meth:`cast`, for the gradient."""
        self._pairs.grads.append(grad)
        self._pairs.inputs.append(x)
