"""One step of the TensorFlow-formulation GRU cell as a single autograd node.

Written with ordinary tensor operations, a step is about twenty autograd nodes, each with
its own small allocation and kernel launch on (batch, 1024) tensors; at batch 16 on a CPU
that bookkeeping costs as much as the arithmetic. Here the forward saves what the
backward needs and the backward is the chain rule written out once, into one gradient
buffer, with the state products' weight gradients deferred to one product per sequence
(:mod:`motionlab.models.deferred`). The numbers are those of the plain formulation
(``tests/test_fast_path.py``).

The step's arithmetic exists twice with one signature: :func:`forward` and
:func:`backward` below, the readable reference, and their C++ twin
(:mod:`motionlab.models.native`), which makes the same calls without the interpreter in
between and runs whenever it is built and the tensors are fp32 on a CPU.

Layout: callers see (B, features) tensors as everywhere in PyTorch, but the step works
on their feature-major transposes (features, B), so that its products are ``W @ x``
with the weight as the left operand (see :mod:`motionlab.models.deferred` for why). The
state it returns is the (B, H) view of a contiguous (H, B) tensor, so the next step's
transpose is free.

Precision: the state and all elementwise work stay in the state's dtype (fp32 under
bf16 autocast too); only the two state products run in the weights' compute dtype. Their
inputs are written, cast, into the weights' slots and the elementwise operations are on
none of autocast's lists, so autocast changes nothing here.
"""

from __future__ import annotations

import torch
from torch.autograd import Function

from motionlab.models import native
from motionlab.models.deferred import DeferredWeight

_tanh_backward = torch.ops.aten.tanh_backward.grad_input
_sigmoid_backward = torch.ops.aten.sigmoid_backward.grad_input


def forward(
    projected: torch.Tensor,
    state: torch.Tensor,
    gate_weight: torch.Tensor,
    candidate_weight: torch.Tensor,
    state_c: torch.Tensor,
    reset_state_c: torch.Tensor,
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
    """Feature-major: projected (3H, B), state (H, B). Writes the products' inputs, in the
    weights' dtype, into ``state_c`` and ``reset_state_c``; returns the new state and
    (gates, candidate, state - candidate) for the backward."""
    h = state.shape[0]
    state_c.copy_(state)
    # product first: the sum takes its contiguous layout and the state's precision
    gates = torch.add(gate_weight @ state_c, projected[: 2 * h]).sigmoid_()
    reset, update = gates.chunk(2)
    torch.mul(reset, state, out=reset_state_c)
    cand = torch.add(candidate_weight @ reset_state_c, projected[2 * h :]).tanh_()
    state_minus_cand = state - cand
    # u*h + (1-u)*c
    return torch.addcmul(cand, update, state_minus_cand), gates, cand, state_minus_cand


def backward(
    d_new: torch.Tensor,
    state: torch.Tensor,
    gates: torch.Tensor,
    cand: torch.Tensor,
    state_minus_cand: torch.Tensor,
    gate_weight_t: torch.Tensor,
    candidate_weight_t: torch.Tensor,
    d_projected: torch.Tensor,
    d_gates_c: torch.Tensor,
    d_cand_c: torch.Tensor,
    state_grad: bool,
) -> torch.Tensor | None:
    """The chain rule of :func:`forward`: writes ``d_projected`` (3H, B) and, in the
    weights' dtype, the products' output gradients ``d_gates_c`` and ``d_cand_c``;
    returns the state's gradient if ``state_grad``."""
    h = state.shape[0]
    d_new = d_new.contiguous()
    reset, update = gates.chunk(2)
    d_gates, d_cand = d_projected.split([2 * h, h])
    d_reset, d_update = d_gates.chunk(2)
    d_state = d_new * update
    _tanh_backward(d_new - d_state, cand, grad_input=d_cand)
    d_cand_c.copy_(d_cand)
    d_reset_state = candidate_weight_t @ d_cand_c
    torch.mul(d_reset_state, state, out=d_reset)
    torch.mul(d_new, state_minus_cand, out=d_update)
    _sigmoid_backward(d_gates, gates, grad_input=d_gates)
    d_gates_c.copy_(d_gates)
    if not state_grad:
        return None
    d_state.addcmul_(d_reset_state, reset)
    d_state += gate_weight_t @ d_gates_c
    return d_state


def _implementation(state: torch.Tensor, gate: DeferredWeight):
    """The C++ step where it is built and takes these tensors, else the Python one."""
    ops = native.ops()
    if ops is not None and native.supports(state, gate.dtype):
        return ops.tf_gru_forward, ops.tf_gru_backward
    return forward, backward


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
        state = state.T.contiguous()  # a copy only for a fresh (B, H) state
        step_forward, ctx.step_backward = _implementation(state, gate)
        gate_use, state_c = gate.input_slot(state)
        candidate_use, reset_state_c = candidate.input_slot(state)
        new_state, *saved = step_forward(
            projected.T, state, gate.weight, candidate.weight, state_c, reset_state_c
        )
        ctx.save_for_backward(state, *saved)
        ctx.uses = (gate, gate_use), (candidate, candidate_use)
        return new_state.T

    @staticmethod
    def backward(ctx, d_new: torch.Tensor):  # type: ignore[override]
        state, gates, cand, state_minus_cand = ctx.saved_tensors
        (gate, gate_use), (candidate, candidate_use) = ctx.uses
        # every step's `projected` feeds this step only, so autograd never accumulates
        # another gradient into d_projected in place
        d_projected = state.new_empty(3 * state.shape[0], state.shape[1])
        d_state = ctx.step_backward(
            d_new.T,
            state,
            gates,
            cand,
            state_minus_cand,
            gate.transposed(),
            candidate.transposed(),
            d_projected,
            gate.grad_slot(gate_use, state),
            candidate.grad_slot(candidate_use, state),
            ctx.needs_input_grad[1],
        )
        d_state = d_state.T if ctx.needs_input_grad[1] else None
        return d_projected.T, d_state, None, None, None, None


# torch.compile must not trace into the step: the weights' gradients are gathered by side
# effects (the slots of DeferredWeight) that a traced graph would drop, silently leaving
# the state kernels without gradients. Compiled models run the step eagerly and everything
# else compiled.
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
    state = state.T.contiguous()
    step_forward, _ = _implementation(state, gate)
    _, state_c = gate.input_slot(state)
    _, reset_state_c = candidate.input_slot(state)
    new_state, *_ = step_forward(
        projected.T, state, gate.weight, candidate.weight, state_c, reset_state_c
    )
    return new_state.T
