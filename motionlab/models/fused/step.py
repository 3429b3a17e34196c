"""The TensorFlow-formulation GRU cell as autograd nodes: one per decoder step, one per
encoder sequence.

Written with ordinary tensor operations, a step is about twenty autograd nodes, each with
its own small allocation and kernel launch on (batch, 1024) tensors; at batch 16 on a CPU
that bookkeeping costs as much as the arithmetic. Here the forward saves what the
backward needs and the backward is the chain rule written out once, with the state
products' weight gradients deferred to one product per sequence
(:mod:`motionlab.models.fused.deferred`). The encoder, whose inputs are all known in advance,
runs all its steps in one node (:func:`tf_gru_sequence`); the decoder, whose next input
may be its own prediction, one node per step (:func:`tf_gru_step`). The numbers are those
of the plain formulation (``tests/models/test_fast_path.py``).

The arithmetic exists twice with one signature: :func:`forward`, :func:`backward` and
their sequence versions below, the readable reference, and their C++ twin
(:mod:`motionlab.models.fused.native`), which fuses each stretch of elementwise work into one
pass and runs whenever it is built and the tensors are fp32 on a CPU.

Layout: the step works on feature-major (features, B) tensors, so that its products are
``W @ x`` with the weight as the left operand (see :mod:`motionlab.models.fused.deferred` for
why); sequences are (features, T, B), each step's slice with contiguous rows. States are
handed to callers as (B, H) views.

Precision: the state and all elementwise work stay in the state's dtype (fp32 under
bf16 autocast too); only the two state products run in the weights' compute dtype. Their
inputs are written, cast, into the weights' slots and the elementwise operations are on
none of autocast's lists, so autocast changes nothing here.
"""

from __future__ import annotations

import torch
from torch.autograd import Function

from motionlab.models.fused import native
from motionlab.models.fused.deferred import DeferredWeight

_tanh_backward = torch.ops.aten.tanh_backward.grad_input
_sigmoid_backward = torch.ops.aten.sigmoid_backward.grad_input


# --- the Python reference -------------------------------------------------------------------


def forward(
    projected: torch.Tensor,
    state: torch.Tensor,
    gate_weight: torch.Tensor,
    candidate_weight: torch.Tensor,
    state_c: torch.Tensor,
    reset_state_c: torch.Tensor,
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Feature-major: projected (3H, B), state (H, B). Writes the products' inputs, in the
    weights' dtype, into ``state_c`` and ``reset_state_c``; returns the new state and
    (gates [r; u], candidate) for the backward."""
    h = state.shape[0]
    state_c.copy_(state)
    # product first: the sum takes its contiguous layout and the state's precision
    gates = torch.add(gate_weight @ state_c, projected[: 2 * h]).sigmoid_()
    reset, update = gates.chunk(2)
    torch.mul(reset, state, out=reset_state_c)
    cand = torch.add(candidate_weight @ reset_state_c, projected[2 * h :]).tanh_()
    # u*h + (1-u)*c
    return torch.addcmul(cand, update, state - cand), gates, cand


def backward(
    d_new: torch.Tensor,
    state: torch.Tensor,
    gates: torch.Tensor,
    cand: torch.Tensor,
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
    reset, update = gates.chunk(2)
    d_gates, d_cand = d_projected.split([2 * h, h])
    d_reset, d_update = d_gates.chunk(2)
    d_state = d_new * update
    _tanh_backward(d_new - d_state, cand, grad_input=d_cand)
    d_cand_c.copy_(d_cand)
    d_reset_state = candidate_weight_t @ d_cand_c
    torch.mul(d_reset_state, state, out=d_reset)
    torch.mul(d_new, state - cand, out=d_update)
    _sigmoid_backward(d_gates, gates, grad_input=d_gates)
    d_gates_c.copy_(d_gates)
    if not state_grad:
        return None
    d_state.addcmul_(d_reset_state, reset)
    d_state += gate_weight_t @ d_gates_c
    return d_state


def sequence_forward(
    projected: torch.Tensor,
    state: torch.Tensor,
    gate_weight: torch.Tensor,
    candidate_weight: torch.Tensor,
    state_c: torch.Tensor,
    reset_state_c: torch.Tensor,
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """:func:`forward` over T steps: projected (3H, T, B), slots (H, T, B). Returns every
    state (T + 1, H, B), the initial one first, the gates (T, 2H, B) and the candidates
    (T, H, B), time-major (see the C++ twin for why)."""
    h, steps, batch = state.shape[0], projected.shape[1], state.shape[1]
    states = state.new_empty(steps + 1, h, batch)
    gates = state.new_empty(steps, 2 * h, batch)
    cand = state.new_empty(steps, h, batch)
    states[0] = state
    for t in range(steps):
        outputs = forward(
            projected[:, t], states[t], gate_weight, candidate_weight,
            state_c[:, t], reset_state_c[:, t],
        )  # fmt: skip
        states[t + 1], gates[t], cand[t] = outputs
    return states, gates, cand


def sequence_backward(
    d_outputs: torch.Tensor | None,
    d_final: torch.Tensor | None,
    states: torch.Tensor,
    gates: torch.Tensor,
    cand: torch.Tensor,
    gate_weight_t: torch.Tensor,
    candidate_weight_t: torch.Tensor,
    d_projected: torch.Tensor,
    d_gates_c: torch.Tensor,
    d_cand_c: torch.Tensor,
    state_grad: bool,
) -> torch.Tensor | None:
    """The chain rule of :func:`sequence_forward`, last step first: ``d_outputs``
    (T, H, B) are the gradients of states 1..T, ``d_final`` (H, B) that of state T (either
    may be None)."""
    carry = d_final if d_final is not None else states.new_zeros(states.shape[1:])
    for t in reversed(range(gates.shape[0])):
        d_new = carry if d_outputs is None else carry + d_outputs[t]
        carry = backward(
            d_new, states[t], gates[t], cand[t], gate_weight_t, candidate_weight_t,
            d_projected[:, t], d_gates_c[:, t], d_cand_c[:, t], state_grad or t > 0,
        )  # fmt: skip
    return carry


# --- the autograd nodes ----------------------------------------------------------------------


def _implementation(state: torch.Tensor, gate: DeferredWeight):
    """The C++ ops where they are built and take these tensors, else the Python ones:
    (step forward, step backward, sequence forward, sequence backward)."""
    ops = native.ops()
    if ops is not None and native.supports(state, gate.dtype):
        return (
            ops.tf_gru_forward,
            ops.tf_gru_backward,
            ops.tf_gru_sequence_forward,
            ops.tf_gru_sequence_backward,
        )
    return forward, backward, sequence_forward, sequence_backward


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
        step_forward, ctx.step_backward, *_ = _implementation(state, gate)
        gate_use, state_c = gate.input_slots(1, state)
        candidate_use, reset_state_c = candidate.input_slots(1, state)
        new_state, gates, cand = step_forward(
            projected, state, gate.weight, candidate.weight, state_c[:, 0], reset_state_c[:, 0]
        )
        ctx.save_for_backward(state, gates, cand)
        ctx.uses = (gate, gate_use), (candidate, candidate_use)
        return new_state.T

    @staticmethod
    def backward(ctx, d_new: torch.Tensor):  # type: ignore[override]
        state, gates, cand = ctx.saved_tensors
        (gate, gate_use), (candidate, candidate_use) = ctx.uses
        # every step's `projected` feeds this step only, so autograd never accumulates
        # another gradient into d_projected in place
        d_projected = state.new_empty(3 * state.shape[0], state.shape[1])
        d_state = ctx.step_backward(
            d_new.T.contiguous(),
            state,
            gates,
            cand,
            gate.transposed(),
            candidate.transposed(),
            d_projected,
            gate.grad_slots(gate_use, 1, state)[:, 0],
            candidate.grad_slots(candidate_use, 1, state)[:, 0],
            ctx.needs_input_grad[1],
        )
        d_state = d_state.T if ctx.needs_input_grad[1] else None
        return d_projected, d_state, None, None, None, None


class _TFGRUSequence(Function):
    @staticmethod
    def forward(  # type: ignore[override]
        ctx,
        projected: torch.Tensor,
        state: torch.Tensor,
        _gate_handle: torch.Tensor,
        _candidate_handle: torch.Tensor,
        gate: DeferredWeight,
        candidate: DeferredWeight,
    ) -> tuple[torch.Tensor, torch.Tensor]:
        ctx.set_materialize_grads(False)
        state = state.T.contiguous()
        steps = projected.shape[1]
        *_, run_forward, ctx.run_backward = _implementation(state, gate)
        gate_first, state_c = gate.input_slots(steps, state)
        candidate_first, reset_state_c = candidate.input_slots(steps, state)
        states, gates, cand = run_forward(
            projected, state, gate.weight, candidate.weight, state_c, reset_state_c
        )
        ctx.save_for_backward(states, gates, cand)
        ctx.uses = (gate, gate_first), (candidate, candidate_first)
        return states[1:], states[-1].T

    @staticmethod
    def backward(ctx, d_outputs: torch.Tensor | None, d_final: torch.Tensor | None):  # type: ignore[override]
        states, gates, cand = ctx.saved_tensors
        (gate, gate_first), (candidate, candidate_first) = ctx.uses
        steps, batch = gates.shape[0], states.shape[2]
        d_projected = states.new_empty(3 * states.shape[1], steps, batch)
        d_state = ctx.run_backward(
            None if d_outputs is None else d_outputs.contiguous(),
            None if d_final is None else d_final.T.contiguous(),
            states,
            gates,
            cand,
            gate.transposed(),
            candidate.transposed(),
            d_projected,
            gate.grad_slots(gate_first, steps, states),
            candidate.grad_slots(candidate_first, steps, states),
            ctx.needs_input_grad[1],
        )
        d_state = d_state.T if ctx.needs_input_grad[1] else None
        return d_projected, d_state, None, None, None, None


# torch.compile must not trace into these: the weights' gradients are gathered by side
# effects (the slots of DeferredWeight) that a traced graph would drop, silently leaving
# the state kernels without gradients. Compiled models run them eagerly and everything
# else compiled.
@torch.compiler.disable
def tf_gru_step(
    projected: torch.Tensor, state: torch.Tensor, gate: DeferredWeight, candidate: DeferredWeight
) -> torch.Tensor:
    """h' = u*h + (1-u)*tanh(W_xc x + W_hc (r*h) + b_c), [r; u] = sigmoid(W_xg x + W_hg h + b_g).

    ``projected`` (3H, B) holds the input parts ``W_x x + b`` of all three, [reset;
    update; candidate], feature-major; the state products use ``gate`` (2H x H) and
    ``candidate`` (H x H), (out, in); ``state`` and the result are (B, H).
    """
    # without gradients (inference) the node's forward runs alone and records nothing:
    # the weights then hand out scratch slots
    projected = projected.to(state.dtype)
    return _TFGRUStep.apply(projected, state, gate.handle, candidate.handle, gate, candidate)


@torch.compiler.disable
def tf_gru_sequence(
    projected: torch.Tensor, state: torch.Tensor, gate: DeferredWeight, candidate: DeferredWeight
) -> tuple[torch.Tensor, torch.Tensor]:
    """:func:`tf_gru_step` over a whole sequence: ``projected`` (3H, T, B) -> every new
    state, time-major (T, H, B), and the last one as (B, H)."""
    projected = projected.to(state.dtype)
    return _TFGRUSequence.apply(projected, state, gate.handle, candidate.handle, gate, candidate)
