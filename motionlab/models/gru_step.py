"""One step of the TensorFlow-formulation GRU cell as a single autograd node.

Written with ordinary tensor operations, a step is about twenty autograd nodes, each with
its own small allocation and kernel launch on (batch, 1024) tensors; at batch 16 on a CPU
that bookkeeping costs as much as the arithmetic. Here the forward saves what the
backward needs and the backward is the chain rule written out once, into one gradient
buffer, with the state products' weight gradients deferred to one product per sequence
(:mod:`motionlab.models.deferred`). The numbers are those of the plain formulation
(``tests/test_fast_path.py``).

Layout: callers see (B, features) tensors as everywhere in PyTorch, but the step works
on their feature-major transposes (features, B), so that its products are ``W @ x``
with the weight as the left operand (see :mod:`motionlab.models.deferred` for why). The
state it returns is the (B, H) view of a contiguous (H, B) tensor, so the next step's
transpose is free.

Precision: the state and all elementwise work stay in the state's dtype (fp32 under
bf16 autocast too); only the two state products run in the weights' compute dtype. Their
operands are cast to it explicitly and the elementwise operations are on none of
autocast's lists, so autocast changes nothing here.
"""

from __future__ import annotations

import torch
from torch.autograd import Function

from motionlab.models.deferred import DeferredWeight

_tanh_backward = torch.ops.aten.tanh_backward.grad_input
_sigmoid_backward = torch.ops.aten.sigmoid_backward.grad_input


def _step(
    projected: torch.Tensor, state: torch.Tensor, gate: DeferredWeight, candidate: DeferredWeight
) -> tuple[torch.Tensor, ...]:
    """All tensors feature-major: projected (3H, B), state (H, B)."""
    h = state.shape[0]
    gate_inputs, candidate_inputs = projected.split([2 * h, h])
    state_c = gate.cast(state)
    # product first: the sum takes its contiguous layout and, under autocast, the
    # state's precision by type promotion
    gates = torch.add(gate.times(state_c), gate_inputs).sigmoid_()
    reset, update = gates.chunk(2)
    reset_state_c = candidate.cast(reset * state)
    cand = torch.add(candidate.times(reset_state_c), candidate_inputs).tanh_()
    state_minus_cand = state - cand
    # u*h + (1-u)*c
    new_state = torch.addcmul(cand, update, state_minus_cand)
    return new_state, state, state_c, gates, cand, reset_state_c, state_minus_cand


class _TFGRUStep(Function):
    @staticmethod
    def forward(  # type: ignore[override]
        ctx,
        projected: torch.Tensor,
        state: torch.Tensor,
        _gate_handle: torch.Tensor,
        _candidate_handle: torch.Tensor,
        gate: DeferredWeight,
        candidate: DeferredWeight,
    ) -> torch.Tensor:
        new_state, *saved = _step(projected.T, state.T, gate, candidate)
        ctx.save_for_backward(*saved)
        ctx.weights = gate, candidate
        return new_state.T

    @staticmethod
    def backward(ctx, d_new: torch.Tensor):  # type: ignore[override]
        state, state_c, gates, cand, reset_state_c, state_minus_cand = ctx.saved_tensors
        gate, candidate = ctx.weights
        h = state.shape[0]
        d_new = d_new.T
        reset, update = gates.chunk(2)
        # d_projected = [d_gates; d_cand], written in place. Its slices are also recorded
        # for the weight gradients; that is safe because every step's `projected` feeds
        # this step only, so autograd never accumulates another gradient into it in place.
        d_projected = state.new_empty(3 * h, state.shape[1])
        d_gates, d_cand = d_projected.split([2 * h, h])
        d_reset, d_update = d_gates.chunk(2)
        d_state = d_new * update
        _tanh_backward(d_new - d_state, cand, grad_input=d_cand)
        d_cand_c = candidate.cast(d_cand)
        d_reset_state = candidate.transposed_times(d_cand_c)
        torch.mul(d_reset_state, state, out=d_reset)
        torch.mul(d_new, state_minus_cand, out=d_update)
        _sigmoid_backward(d_gates, gates, grad_input=d_gates)
        d_gates_c = gate.cast(d_gates)
        if ctx.needs_input_grad[1]:
            d_state.addcmul_(d_reset_state, reset)
            d_state += gate.transposed_times(d_gates_c)
        if gate.requires_grad:
            gate.record(d_gates_c, state_c)
        if candidate.requires_grad:
            candidate.record(d_cand_c, reset_state_c)
        return d_projected.T, d_state.T, None, None, None, None


# torch.compile must not trace into the step: the weights' gradients are gathered by side
# effects (DeferredWeight.record) that a traced graph would drop, silently leaving the state
# kernels without gradients. Compiled models run the step eagerly and everything else compiled.
@torch.compiler.disable
def tf_gru_step(
    projected: torch.Tensor, state: torch.Tensor, gate: DeferredWeight, candidate: DeferredWeight
) -> torch.Tensor:
    """h' = u*h + (1-u)*tanh(x W_xc + (r*h) W_hc + b_c), [r, u] = sigmoid(x W_xg + h W_hg + b_g).

    ``projected`` (B, 3H) holds the input parts ``x W_x + b`` of all three, [reset |
    update | candidate]; the state products use ``gate`` (2H x H) and ``candidate``
    (H x H), (out, in); ``state`` is (B, H).
    """
    projected = projected.to(state.dtype)
    if torch.is_grad_enabled() and (
        gate.requires_grad
        or candidate.requires_grad
        or projected.requires_grad
        or state.requires_grad
    ):
        return _TFGRUStep.apply(projected, state, gate.handle, candidate.handle, gate, candidate)
    return _step(projected.T, state.T, gate, candidate)[0].T
