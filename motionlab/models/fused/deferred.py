"""A weight used once per step over one sequence (the recurrent kernels, the decoder's
input projection and output layer): products with the big matrix on the left, and its
gradient accumulated over time in one product.

Two things make a batch-16 recurrent step slow on a CPU, and both are about the 8 MB
weight rather than the 16 rows multiplying it:

* ``x @ W.T`` (16 x K times K x N) is slow at 16 rows (the GEMM prepares the whole
  weight at every call; packing it once recovered most of the loss).
  ``W @ x.T`` (N x K times K x 16) streams the weight once as the left operand and is
  about 1.8x faster (fp32, 59 steps of a 2048 x 1024 and a 1024 x 1024 weight on the
  project's CPU: 63 -> 33 ms; bf16 26 -> 17 ms). The cell therefore works on
  feature-major (features x batch) tensors, see :mod:`motionlab.models.fused.step`.
  The backward's ``W.T @ g`` wants ``W.T`` contiguous: one transposed copy per sequence,
  made at the first backward (training in bf16: together with the cast, in one read),
  where ``g @ W`` would cost more.
* Autograd gives a weight used at T steps T separate outer-product gradients, each the
  size of the weight, summed one by one: memory traffic, not arithmetic. Here each use
  writes its input, and its backward its output gradient, into slot t of a
  (features, T, batch) buffer; once every use's backward is done, the gradient is one
  (N x T*B) (T*B x K) product of two views of those buffers. Same sum, other order.
"""

from __future__ import annotations

import torch
from torch.autograd import Function

from motionlab.models.fused import native


class _Record:
    """Every use's input (K, B) and output gradient (N, B) of one weight, feature-major,
    in the precision its products run in: slot t of ``inputs`` (K, T, B) and ``grads``
    (N, T, B). Slots are allocated at the first use, for the number of uses the caller
    announced, and grow if it was too few."""

    def __init__(self, out_features: int, in_features: int, uses: int, dtype: torch.dtype):
        self.shape = out_features, in_features
        self.capacity, self.dtype = max(uses, 1), dtype
        self.inputs: torch.Tensor | None = None
        self.grads: torch.Tensor | None = None
        self.used = 0
        self.written: set[int] = set()

    def input_slots(self, uses: int, like: torch.Tensor) -> tuple[int, torch.Tensor]:
        """``uses`` fresh uses: the first one's index and their (K, uses, B) slots."""
        batch = like.shape[-1]
        if self.inputs is None:
            self.capacity = max(self.capacity, uses)
            self.inputs = like.new_empty(self.shape[1], self.capacity, batch, dtype=self.dtype)
            self.grads = like.new_empty(self.shape[0], self.capacity, batch, dtype=self.dtype)
        elif self.used + uses > self.capacity:
            self.capacity = max(2 * self.capacity, self.used + uses)
            self.inputs = _grown(self.inputs, self.capacity)
            self.grads = _grown(self.grads, self.capacity)
        first, self.used = self.used, self.used + uses
        return first, self.inputs[:, first : self.used]

    def grad_slots(self, first: int, uses: int) -> torch.Tensor:
        """The (N, uses, B) slots the output gradients of uses ``first``.. go into."""
        assert self.grads is not None
        self.written.update(range(first, first + uses))
        return self.grads[:, first : first + uses]

    def weight_grad(self) -> torch.Tensor | None:
        if not self.written:
            return None
        assert self.inputs is not None and self.grads is not None
        for index in set(range(self.used)) - self.written:  # a use outside the loss's graph
            self.grads[:, index].zero_()
        n = self.used
        grads = self.grads[:, :n].reshape(self.shape[0], -1)
        inputs = self.inputs[:, :n].reshape(self.shape[1], -1)
        # a second backward (retain_graph) must not count slots only the first one reached
        self.written.clear()
        return grads @ inputs.T


def _grown(buffer: torch.Tensor, capacity: int) -> torch.Tensor:
    grown = buffer.new_empty(buffer.shape[0], capacity, buffer.shape[2])
    grown[:, : buffer.shape[1]] = buffer
    return grown


class _CollectWeightGrad(Function):
    """An alias of the weight whose backward runs after all its uses' backwards."""

    @staticmethod
    def forward(ctx, weight: torch.Tensor, record: _Record) -> torch.Tensor:  # type: ignore[override]
        ctx.record = record
        ctx.set_materialize_grads(False)
        return weight.view_as(weight)

    @staticmethod
    def backward(ctx, _unused: torch.Tensor | None):  # type: ignore[override]
        # in the precision the steps' products ran in (bf16 under autocast); autograd
        # casts the result to the weight's dtype
        return ctx.record.weight_grad(), None


class DeferredWeight:
    """One (out, in) weight over the ``uses`` steps of one sequence, cast once to the
    precision the products run in (autocast's, if on).

    Pass :attr:`handle` to every autograd Function that uses the weight (it orders the
    final gradient product after their backwards); each use takes an
    :meth:`input_slots` in its forward and writes its output gradients into its
    :meth:`grad_slots` in its backward, as :mod:`motionlab.models.fused.step` does.
    """

    @torch.compiler.disable  # see step.tf_gru_step
    def __init__(self, weight: torch.Tensor, uses: int = 1, autocast: bool = True) -> None:
        device = weight.device.type
        self.dtype = (
            torch.get_autocast_dtype(device)
            if autocast and torch.is_autocast_enabled(device)
            else weight.dtype
        )
        self._source = weight.detach()
        self._transposed: torch.Tensor | None = None
        ops = native.ops()
        if (
            ops is not None
            and self.dtype != weight.dtype
            and torch.is_grad_enabled()
            and weight.requires_grad
            and native.supports(self._source, self.dtype)
        ):
            # training in bf16: cast and transposed copy in one read of the fp32 weight
            self._transposed, self.weight = ops.transposed_copy(self._source, self.dtype, True)
        else:
            with torch.no_grad():
                self.weight = weight.to(self.dtype)
        self.requires_grad = torch.is_grad_enabled() and weight.requires_grad
        self._record = _Record(*weight.shape, uses, self.dtype)
        self.handle = weight
        if self.requires_grad:
            self.handle = _CollectWeightGrad.apply(weight, self._record)

    def input_slots(self, uses: int, like: torch.Tensor) -> tuple[int, torch.Tensor]:
        """The first index and the (in, uses, B) slots, in the products' precision, for
        the inputs of ``uses`` consecutive uses; ``like`` is any (.., B) tensor on the
        right device."""
        if not self.requires_grad:
            shape = (self.weight.shape[1], uses, like.shape[-1])
            return -1, like.new_empty(shape, dtype=self.dtype)
        return self._record.input_slots(uses, like)

    def grad_slots(self, first: int, uses: int, like: torch.Tensor) -> torch.Tensor:
        """(out, uses, B) slots, in the products' precision, for the output gradients of
        the uses from ``first`` on."""
        if first < 0:
            shape = (self.weight.shape[0], uses, like.shape[-1])
            return like.new_empty(shape, dtype=self.dtype)
        return self._record.grad_slots(first, uses)

    def transposed(self) -> torch.Tensor:
        """``W.T`` contiguous, in the products' precision, for the steps' input gradients."""
        if self._transposed is None:
            ops = native.ops()
            if self.weight.T.is_contiguous():  # a transposed view of a stored matrix
                self._transposed = self.weight.T
            elif ops is not None and native.supports(self._source, self.dtype):
                self._transposed, _ = ops.transposed_copy(self._source, self.dtype)
            else:
                self._transposed = self.weight.T.contiguous()
        return self._transposed


class _DeferredLinear(Function):
    @staticmethod
    def forward(  # type: ignore[override]
        ctx, x: torch.Tensor, _handle: torch.Tensor, bias: torch.Tensor, weight: DeferredWeight
    ) -> torch.Tensor:
        use, slot = weight.input_slots(1, x)
        slot = slot[:, 0].copy_(x)
        ctx.weight, ctx.use, ctx.x_dtype = weight, use, x.dtype
        # in the weight's compute dtype, which already is autocast's where it should be:
        # left to autocast, a weight kept fp32 on purpose would run in bf16 all the same
        with torch.autocast(x.device.type, enabled=False):
            return torch.addmm(bias.to(weight.dtype)[:, None], weight.weight, slot)

    @staticmethod
    def backward(ctx, d_y: torch.Tensor):  # type: ignore[override]
        weight: DeferredWeight = ctx.weight
        d_y_c = weight.grad_slots(ctx.use, 1, d_y)[:, 0].copy_(d_y)
        d_x = (weight.transposed() @ d_y_c).to(ctx.x_dtype) if ctx.needs_input_grad[0] else None
        d_bias = d_y.sum(1) if ctx.needs_input_grad[2] else None
        return d_x, None, d_bias, None


@torch.compiler.disable  # see step.tf_gru_step
def deferred_linear(x: torch.Tensor, weight: DeferredWeight, bias: torch.Tensor) -> torch.Tensor:
    """``W @ x + b`` for feature-major (in, B) ``x``, in the weight's compute precision:
    a layer applied once per decoder step, its weight gradient one product per sequence
    instead of one full-size outer product per step."""
    # without gradients the node's forward runs alone (the weight hands out a scratch slot)
    return _DeferredLinear.apply(x, weight.handle, bias, weight)
