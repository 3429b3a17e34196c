"""The C++ GRU step computes what its Python reference computes."""

from __future__ import annotations

import os

import pytest
import torch

from motionlab.models import Seq2SeqGRU
from motionlab.models.fused import native
from motionlab.models.fused import step as gru_step


@pytest.fixture(scope="module")
def ops():
    built = native.ops()
    if built is None:
        message = "the C++ GRU step did not build (see the RuntimeWarning above)"
        if os.environ.get("CI"):
            pytest.fail(message)  # CI has a compiler: a failed build is a bug there
        pytest.skip(message)
    return built


def _step_inputs(h: int, batch: int, dtype: torch.dtype, seed: int = 0):
    g = torch.Generator().manual_seed(seed)
    projected = torch.randn(3 * h, batch, generator=g) * 2
    state = torch.rand(h, batch, generator=g) * 2 - 1
    gate_weight = (torch.randn(2 * h, h, generator=g) / h**0.5).to(dtype)
    candidate_weight = (torch.randn(h, h, generator=g) / h**0.5).to(dtype)
    return projected, state, gate_weight, candidate_weight


def _forward(implementation, projected, state, gate_weight, candidate_weight):
    h, batch = state.shape
    slots = [state.new_empty(h, batch, dtype=gate_weight.dtype) for _ in range(2)]
    outputs = implementation(projected, state, gate_weight, candidate_weight, *slots)
    return [*outputs, *slots]


@pytest.mark.parametrize("dtype", [torch.float32, torch.bfloat16])
@pytest.mark.parametrize(("h", "batch"), [(64, 5), (300, 16)])
def test_forward_matches_the_python_step(ops, dtype, h, batch) -> None:
    inputs = _step_inputs(h, batch, dtype)
    fast = _forward(ops.tf_gru_forward, *inputs)
    reference = _forward(gru_step.forward, *inputs)
    names = ["new state", "gates", "candidate", "state_c", "reset_state_c"]
    for name, a, b in zip(names, fast, reference, strict=True):
        assert a.dtype == b.dtype, name
        # bf16 slots: one rounding step of 2^-8 when the fp32 values straddle a boundary
        atol = 8e-3 if a.dtype == torch.bfloat16 else 2e-6
        torch.testing.assert_close(a.float(), b.float(), rtol=0, atol=atol, msg=name)
    assert torch.equal(fast[3], reference[3])  # the state is cast, not computed


def test_forward_reads_strided_projections(ops) -> None:
    projected, state, gw, cw = _step_inputs(64, 4, torch.float32)
    # a slot of a (3H, T, B) buffer, as the encoder passes it, and a transposed view
    buffer = torch.zeros(3 * 64, 7, 4)
    buffer[:, 3] = projected
    by_slot = _forward(ops.tf_gru_forward, buffer[:, 3], state, gw, cw)
    transposed = _forward(ops.tf_gru_forward, projected.T.contiguous().T, state, gw, cw)
    plain = _forward(ops.tf_gru_forward, projected, state, gw, cw)
    for a, b, c in zip(by_slot, transposed, plain, strict=True):
        assert torch.equal(a, c) and torch.equal(b, c)


@pytest.mark.parametrize("dtype", [torch.float32, torch.bfloat16])
@pytest.mark.parametrize("state_grad", [True, False])
def test_backward_matches_the_python_step(ops, dtype, state_grad) -> None:
    h, batch = 96, 16
    projected, state, gw, cw = _step_inputs(h, batch, dtype, seed=1)
    _, gates, cand, *_ = _forward(gru_step.forward, projected, state, gw, cw)
    d_new = torch.randn(h, batch, generator=torch.Generator().manual_seed(2))

    def run(implementation):
        d_projected = torch.full((3 * h, batch), float("nan"))
        slots = [torch.full((n, batch), float("nan"), dtype=dtype) for n in (2 * h, h)]
        d_state = implementation(
            d_new, state, gates, cand, gw.T.contiguous(), cw.T.contiguous(),
            d_projected, *slots, state_grad,
        )  # fmt: skip
        return d_state, d_projected, *slots

    fast, reference = run(ops.tf_gru_backward), run(gru_step.backward)
    if state_grad:
        torch.testing.assert_close(fast[0], reference[0], rtol=1e-5, atol=1e-6)
    else:
        assert fast[0] is None and reference[0] is None
    for a, b in zip(fast[1:], reference[1:], strict=True):
        torch.testing.assert_close(a.float(), b.float(), rtol=1e-5, atol=1e-6)


def _sequence_inputs(h: int, steps: int, batch: int, dtype: torch.dtype):
    g = torch.Generator().manual_seed(3)
    projected = torch.randn(3 * h, steps, batch, generator=g)
    _, state, gw, cw = _step_inputs(h, batch, dtype, seed=4)
    return projected, state, gw, cw


def _run_sequence(implementation, projected, state, gw, cw):
    h, steps, batch = state.shape[0], projected.shape[1], state.shape[1]
    slots = [torch.full((h, steps, batch), float("nan"), dtype=gw.dtype) for _ in range(2)]
    return [*implementation(projected, state, gw, cw, *slots), *slots]


@pytest.mark.parametrize("dtype", [torch.float32, torch.bfloat16])
def test_sequence_forward_matches_the_python_steps(ops, dtype) -> None:
    inputs = _sequence_inputs(48, 9, 6, dtype)
    fast = _run_sequence(ops.tf_gru_sequence_forward, *inputs)
    reference = _run_sequence(gru_step.sequence_forward, *inputs)
    # and the Python sequence is its steps, one after the other
    state = inputs[1]
    for t in range(9):
        step = _forward(gru_step.forward, inputs[0][:, t], state, *inputs[2:])
        state = step[0]
        assert torch.equal(step[0], reference[0][t + 1])
    atol = 8e-3 if dtype == torch.bfloat16 else 2e-6
    for a, b in zip(fast, reference, strict=True):
        torch.testing.assert_close(a.float(), b.float(), rtol=0, atol=atol)


@pytest.mark.parametrize("dtype", [torch.float32, torch.bfloat16])
@pytest.mark.parametrize("given", ["final", "outputs", "both"])
def test_sequence_backward_matches_the_python_steps(ops, dtype, given) -> None:
    h, steps, batch = 48, 9, 6
    projected, state, gw, cw = _sequence_inputs(h, steps, batch, dtype)
    states, gates, cand, *_ = _run_sequence(gru_step.sequence_forward, projected, state, gw, cw)
    g = torch.Generator().manual_seed(5)
    d_outputs = torch.randn(steps, h, batch, generator=g) if given != "final" else None
    d_final = torch.randn(h, batch, generator=g) if given != "outputs" else None

    def run(implementation):
        d_projected = torch.full((3 * h, steps, batch), float("nan"))
        slots = [torch.full((n, steps, batch), float("nan"), dtype=dtype) for n in (2 * h, h)]
        d_state = implementation(
            d_outputs, d_final, states, gates, cand, gw.T.contiguous(), cw.T.contiguous(),
            d_projected, *slots, True,
        )  # fmt: skip
        return d_state, d_projected, *slots

    fast, reference = run(ops.tf_gru_sequence_backward), run(gru_step.sequence_backward)
    for a, b in zip(fast, reference, strict=True):
        assert not b.isnan().any()
        torch.testing.assert_close(a.float(), b.float(), rtol=1e-5, atol=1e-6)


@pytest.mark.parametrize("dtype", [torch.float32, torch.bfloat16])
def test_transposed_copy_is_exact(ops, dtype) -> None:
    weight = torch.randn(300, 70) * 1e3
    copy, none = ops.transposed_copy(weight, dtype)
    assert copy.is_contiguous() and torch.equal(copy, weight.T.to(dtype)) and none is None
    copy, cast = ops.transposed_copy(weight, dtype, True)
    assert torch.equal(copy, weight.T.to(dtype)) and torch.equal(cast, weight.to(dtype))


def test_sigmoid_and_tanh_are_accurate_everywhere(ops) -> None:
    """Its own polynomials, so check them over the whole range, tails and zero included."""
    h = 4000
    x = torch.cat([torch.linspace(-100, 100, h * 16 // 2), torch.logspace(-30, 1, h * 16 // 2)])
    x = x.reshape(h, 16)
    zeros = torch.zeros(h, 16)
    eye = torch.zeros(2 * h, h), torch.zeros(h, h)  # products vanish: the pre-activation is x
    projected = torch.cat([x, x, x])
    slots = [torch.empty(h, 16) for _ in range(2)]
    _, gates, cand, *_ = ops.tf_gru_forward(projected, zeros, *eye, *slots)
    torch.testing.assert_close(gates[:h], torch.sigmoid(x), rtol=3e-7, atol=1e-7)
    torch.testing.assert_close(cand, torch.tanh(x), rtol=3e-7, atol=1e-30)
    assert torch.equal(torch.sign(cand), torch.sign(x))


def _loss_and_grads(model: Seq2SeqGRU, window: torch.Tensor, autocast: bool = False):
    model.zero_grad()
    with torch.autocast("cpu", dtype=torch.bfloat16, enabled=autocast):
        loss = ((model(window[:, :50], 10) - window[:, 50:]) ** 2).mean()
    loss.backward()
    return loss.detach(), [p.grad.clone() for p in model.parameters()]


@pytest.mark.parametrize("autocast", [False, True])
@pytest.mark.parametrize(("tied", "layers"), [(True, 1), (False, 1), (True, 2)])
def test_training_step_matches_the_python_step(ops, monkeypatch, autocast, tied, layers) -> None:
    torch.manual_seed(0)
    model = Seq2SeqGRU(20, 128, tied=tied, num_layers=layers, impl="fused")
    window = torch.randn(8, 60, 20)
    fast_loss, fast = _loss_and_grads(model, window, autocast)
    monkeypatch.setattr(native, "ops", lambda: None)
    python_loss, python = _loss_and_grads(model, window, autocast)
    torch.testing.assert_close(fast_loss, python_loss, rtol=1e-4 if autocast else 1e-6, atol=0)
    # bf16: a last-bit difference in fp32 rounds some casts the other way, so the two
    # paths differ by up to about half of what bf16 itself changes (~4e-3, see
    # test_fast_path); fp32 is the real equality check
    tolerance = 6e-3 if autocast else 1e-5
    for a, b in zip(fast, python, strict=True):
        assert (a - b).norm() <= tolerance * b.norm()


def test_switched_off_the_python_step_runs(monkeypatch) -> None:
    native.ops.cache_clear()
    monkeypatch.setenv(native.ENV, "0")
    try:
        assert native.ops() is None
        model = Seq2SeqGRU(10, 32, impl="fused")
        model(torch.randn(2, 50, 10), 5).sum().backward()
        assert all(p.grad is not None for p in model.parameters())
    finally:
        native.ops.cache_clear()


def test_a_failed_build_warns_and_falls_back(monkeypatch) -> None:
    import torch.utils.cpp_extension

    def no_compiler(**_kwargs):
        raise RuntimeError("c++: command not found")

    native.ops.cache_clear()
    monkeypatch.setattr(torch.utils.cpp_extension, "load", no_compiler)
    monkeypatch.setattr(native, "_loaded", lambda: False)
    try:
        with pytest.warns(RuntimeWarning, match="tf_gru.cpp.*command not found.*MOTIONLAB_NATIVE"):
            assert native.ops() is None
    finally:
        native.ops.cache_clear()


def test_one_window_inference_matches_the_python_step(ops, monkeypatch) -> None:
    """Batch 1, the tracking use case: (H, 1) tensors whose column stride is not 1."""
    torch.manual_seed(0)
    model = Seq2SeqGRU(20, 64, impl="fused").eval()
    observed = torch.randn(1, 50, 20)
    with torch.no_grad():
        fast = model(observed, 10)
        monkeypatch.setattr(native, "ops", lambda: None)
        reference = model(observed, 10)
    torch.testing.assert_close(fast, reference, rtol=1e-5, atol=1e-6)


def test_bad_arguments_are_refused_before_anything_is_written(ops) -> None:
    h, batch = 8, 4
    projected, state, gw, cw = _step_inputs(h, batch, torch.float32)
    state_c = torch.empty(h, batch)
    canary = torch.zeros(2 * h, batch, dtype=torch.bfloat16)
    with pytest.raises(RuntimeError, match="reset_state_c must be Float"):
        ops.tf_gru_forward(projected, state, gw, cw, state_c, canary[:h])  # wrong dtype
    wide = torch.zeros(h, 2 * batch)
    with pytest.raises(RuntimeError, match=r"reset_state_c must be .* shape \[8, 4\]"):
        ops.tf_gru_forward(projected, state, gw, cw, state_c, wide[:, :2])  # wrong batch
    with pytest.raises(RuntimeError, match="gate_weight must be"):
        ops.tf_gru_forward(projected, state, gw.reshape(h, 2 * h), cw, state_c, wide[:, :batch])
    with pytest.raises(RuntimeError, match="projected must be Float"):
        ops.tf_gru_forward(projected.bfloat16(), state, gw, cw, state_c, wide[:, :batch])
    assert not canary.any() and not wide.any()


def test_one_observed_frame_means_no_encoder_steps(ops, monkeypatch) -> None:
    torch.manual_seed(0)
    model = Seq2SeqGRU(6, 16, impl="fused")
    observed = torch.randn(3, 1, 6)
    fast_loss, fast = _loss_and_grads_of(model, observed)
    monkeypatch.setattr(native, "ops", lambda: None)
    python_loss, python = _loss_and_grads_of(model, observed)
    torch.testing.assert_close(fast_loss, python_loss)
    for a, b in zip(fast, python, strict=True):
        torch.testing.assert_close(a, b, rtol=1e-5, atol=1e-7)


def _loss_and_grads_of(model: Seq2SeqGRU, observed: torch.Tensor):
    model.zero_grad()
    loss = model(observed, 4).square().mean()
    loss.backward()
    return loss.detach(), [p.grad.clone() for p in model.parameters()]
