"""One step of the TensorFlow-formulation GRU cell as a single autograd node.

Written with ordinary tensor operations, a step is about twenty autograd nodes, each with
its own small allocation and kernel launch on (batch, 1024) tensors; at batch 16 on a CPU
that bookkeeping costs as much as the arithmetic. Here the forward saves four tensors and
the backward is the chain rule written out once, with the state products' weight
gradients deferred to one product per sequence (:mod:`motionlab.models.deferred`).
The numbers are those of the plain formulation (``tests/test_fast_path.py``).
"""

from __future__ import annotations

import torch
from torch.autograd import Function

from motionlab.models.deferred import DeferredWeight


def _affine(bias: torch.Tensor, x: torch.Tensor, weight: DeferredWeight) -> torch.Tensor:
    """``bias + x @ weight.T`` in ``x``'s precision, the product in the weight's."""
    if bias.dtype == x.dtype == weight.dtype:
        return torch.addmm(bias, x, weight.forward_operand)
    return (x.to(weight.dtype) @ weight.forward_operand).to(x.dtype).add_(bias)


def _step(
    projected: torch.Tensor, state: torch.Tensor, gate: DeferredWeight, candidate: DeferredWeight
) -> tuple[torch.Tensor, ...]:
    h = state.shape[1]
    gate_inputs, candidate_inputs = projected.split([2 * h, h], dim=1)
    gates = torch.sigmoid(_affine(gate_inputs, state, gate))
    reset, update = gates.chunk(2, dim=1)
    reset_state = reset * state
    cand = torch.tanh(_affine(candidate_inputs, reset_state, candidate))
    # u*h + (1-u)*c, in two kernels
    new_state = torch.addcmul(cand, update, state - cand)
    return new_state, gates, cand, reset_state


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
        # products are cast explicitly (DeferredWeight.dtype); everything else stays in the
        # state's precision whatever autocast would pick
        with torch.autocast(state.device.type, enabled=False):
            new_state, gates, cand, reset_state = _step(projected, state, gate, candidate)
        ctx.save_for_backward(state, gates, cand, reset_state)
        ctx.weights = gate, candidate
        ctx.projected_dtype = projected.dtype
        return new_state

    @staticmethod
    def backward(ctx, d_new: torch.Tensor):  # type: ignore[override]
        state, gates, cand, reset_state = ctx.saved_tensors
        gate, candidate = ctx.weights
        reset, update = gates.chunk(2, dim=1)
        d_update = d_new * (state - cand)
        d_state = d_new * update
        d_cand = torch.ops.aten.tanh_backward(d_new - d_state, cand)
        d_reset_state = (d_cand.to(candidate.dtype) @ candidate.backward_operand).to(state.dtype)
        d_gates = torch.ops.aten.sigmoid_backward(
            torch.cat([d_reset_state * state, d_update], dim=1), gates
        )
        if ctx.needs_input_grad[1]:
            d_state.addcmul_(d_reset_state, reset)
            d_state += (d_gates.to(gate.dtype) @ gate.backward_operand).to(state.dtype)
        if gate.requires_grad:
            gate.record(state, d_gates)
        if candidate.requires_grad:
            candidate.record(reset_state, d_cand)
        d_projected = torch.cat([d_gates, d_cand], dim=1).to(ctx.projected_dtype)
        return d_projected, d_state, None, None, None, None


def tf_gru_step(
    projected: torch.Tensor, state: torch.Tensor, gate: DeferredWeight, candidate: DeferredWeight
) -> torch.Tensor:
    """h' = u*h + (1-u)*tanh(x W_xc + (r*h) W_hc + b_c), [r, u] = sigmoid(x W_xg + h W_hg + b_g).

    ``projected`` holds the input parts ``x W_x + b`` of all three, [reset | update |
    candidate]; the state products use ``gate`` (2H x H) and ``candidate`` (H x H), (out, in).
    """
    if torch.is_grad_enabled() and (
        gate.requires_grad
        or candidate.requires_grad
        or projected.requires_grad
        or state.requires_grad
    ):
        return _TFGRUStep.apply(projected, state, gate.handle, candidate.handle, gate, candidate)
    with torch.autocast(state.device.type, enabled=False):
        return _step(projected, state, gate, candidate)[0]
