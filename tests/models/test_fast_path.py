"""The fused GRU implementation computes what the reference implementation computes."""

from __future__ import annotations

import pytest
import torch

from motionlab.models import GRUStack, Seq2SeqGRU


def run_with(impl: str):
    """``forward(model, observed, frames, targets)`` with every GRU of the model on ``impl``."""

    def forward(model, observed, frames, targets=None):
        stacks = [m for m in model.modules() if isinstance(m, GRUStack)]
        before = [s.impl for s in stacks]
        for s in stacks:
            s.impl = impl
        try:
            return model(observed, frames, targets)
        finally:
            for s, old in zip(stacks, before, strict=True):
                s.impl = old

    return forward


fused, reference = run_with("fused"), run_with("reference")


@pytest.mark.parametrize(
    ("residual", "tied", "decoding", "layers"),
    [
        (True, True, "sampling", 1),
        (False, False, "supervised", 1),
        (True, False, "sampling", 2),
        (True, False, "supervised", 2),
        (False, True, "supervised", 2),
    ],
)
def test_loss_and_gradients_equal_the_reference(residual, tied, decoding, layers) -> None:
    torch.manual_seed(0)
    model = Seq2SeqGRU(
        20, 64, num_layers=layers, residual=residual, tied=tied, decoding=decoding
    ).double()
    window = torch.randn(4, 60, 20, dtype=torch.float64)
    observed, targets = window[:, :50], window[:, 50:]

    def loss_and_grads(forward):
        model.zero_grad()
        loss = ((forward(model, observed, 10, targets) - targets) ** 2).mean()
        loss.backward()
        return loss.detach(), {n: p.grad.clone() for n, p in model.named_parameters()}

    fast_loss, fast = loss_and_grads(fused)
    plain_loss, plain = loss_and_grads(reference)
    assert torch.allclose(fast_loss, plain_loss, rtol=1e-12)
    assert fast.keys() == plain.keys()
    for name in fast:
        assert torch.allclose(fast[name], plain[name], rtol=1e-9, atol=1e-12), name
    assert any(g.abs().sum() > 0 for g in fast.values())


def test_auto_picks_fused_for_fp32_on_the_cpu_and_reference_otherwise() -> None:
    from motionlab.models.fused import native

    model = Seq2SeqGRU(10, 32)
    expected = "fused" if native.ops() is not None else "reference"
    assert model.decoder.implementation() == expected
    assert model.decoder.implementation(batch=2816) == "reference"  # the large protocols
    assert model.double().decoder.implementation() == "reference"
    assert Seq2SeqGRU(10, 32, impl="reference").decoder.implementation() == "reference"


def test_the_reference_never_loads_the_fused_code() -> None:
    """``impl=reference`` (and CUDA or float64 under ``auto``) builds no C++ extension."""
    import subprocess
    import sys

    code = (
        "import sys, torch\n"
        "from motionlab.models import Seq2SeqGRU\n"
        "m = Seq2SeqGRU(6, 8, impl='reference')\n"
        "m(torch.randn(2, 50, 6), 3).sum().backward()\n"
        "m2 = Seq2SeqGRU(6, 8).double()\n"
        "m2(torch.randn(2, 50, 6, dtype=torch.float64), 3).sum().backward()\n"
        "print('motionlab.models.fused' in sys.modules)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "False"


def test_mixed_precision_runs_and_stays_close_to_fp32() -> None:
    torch.manual_seed(0)
    model = Seq2SeqGRU(20, 64)
    window = torch.randn(4, 60, 20)

    def grads(autocast: bool):
        model.zero_grad()
        with torch.autocast("cpu", dtype=torch.bfloat16, enabled=autocast):
            loss = ((model(window[:, :50], 10) - window[:, 50:]) ** 2).mean()
        loss.backward()
        return torch.cat([p.grad.flatten() for p in model.parameters()])

    full, mixed = grads(False), grads(True)
    assert mixed.dtype == torch.float32 and torch.isfinite(mixed).all()
    # the products really ran in bf16 (about 3 significant digits)...
    assert (mixed - full).norm() > 1e-4 * full.norm()
    # ...and nothing else was lost
    assert torch.nn.functional.cosine_similarity(full, mixed, dim=0) > 0.99


@pytest.mark.parametrize(
    ("tied", "decoding", "layers"), [(True, "sampling", 1), (False, "supervised", 2)]
)
def test_fp32_training_step_matches_the_reference_at_full_size(tied, decoding, layers) -> None:
    """The paper's size in fp32: feature-major products and deferred weight gradients
    change only the order of the sums, so loss and gradients agree to float rounding."""
    torch.manual_seed(0)
    model = Seq2SeqGRU(69, 1024, num_layers=layers, tied=tied, decoding=decoding)
    window = torch.randn(16, 60, 69)
    observed, targets = window[:, :50], window[:, 50:]

    def loss_and_grads(forward):
        model.zero_grad()
        loss = ((forward(model, observed, 10, targets) - targets) ** 2).mean()
        loss.backward()
        return loss.detach(), torch.cat([p.grad.flatten() for p in model.parameters()])

    fast_loss, fast = loss_and_grads(fused)
    plain_loss, plain = loss_and_grads(reference)
    assert torch.allclose(fast_loss, plain_loss, rtol=1e-5)
    assert torch.allclose(fast, plain, rtol=1e-3, atol=1e-6 * plain.abs().max().item())
    assert plain.abs().max() > 0


def test_inference_computes_what_the_reference_computes() -> None:
    """Without autograd the step takes its own path (no Function, no bookkeeping)."""
    torch.manual_seed(0)
    model = Seq2SeqGRU(12, 32, num_layers=2).double()
    observed = torch.randn(3, 50, 12, dtype=torch.float64)
    with torch.no_grad():
        inferred, plain = fused(model, observed, 7), reference(model, observed, 7)
    assert torch.allclose(inferred, plain, rtol=1e-12)


def test_torch_compile_keeps_every_gradient() -> None:
    """Compiling must not trace the step: its weight gradients come from side effects a
    traced graph drops (the state kernels then got no gradient at all)."""
    import copy

    torch.manual_seed(0)
    model = Seq2SeqGRU(8, 16)
    compiled = torch.compile(copy.deepcopy(model), backend="aot_eager")
    window = torch.randn(2, 60, 8)

    def grads(forward, parameters):
        loss = ((forward(window[:, :50], 10) - window[:, 50:]) ** 2).mean()
        loss.backward()
        return {name: p.grad for name, p in parameters}

    eager = grads(model, model.named_parameters())
    traced = grads(compiled, compiled._orig_mod.named_parameters())
    assert all(g is not None for g in traced.values()), [n for n, g in traced.items() if g is None]
    for name, grad in eager.items():
        assert torch.allclose(traced[name], grad, rtol=1e-5, atol=1e-7), name


def test_a_second_backward_counts_only_what_it_reaches() -> None:
    """retain_graph: uses the first backward reached and the second does not must not
    keep their first gradients in the deferred weight gradients."""
    from motionlab.models.fused import FusedUnroll

    torch.manual_seed(0)
    stack = GRUStack(5, 12, 1, "tensorflow").double()
    xs = torch.randn(4, 3, 5, dtype=torch.float64)
    unroll = FusedUnroll(stack.cells, 4)
    states = [torch.zeros(3, 12, dtype=torch.float64)]
    outputs = []
    for x in xs:
        states = unroll.step(x, states)
        outputs.append(states[0])
    outputs[3].sum().backward(retain_graph=True)
    stack.zero_grad()
    outputs[0].sum().backward()
    second = {n: p.grad.clone() for n, p in stack.named_parameters()}
    # the first step on its own
    stack.zero_grad()
    alone = FusedUnroll(stack.cells, 1).step(xs[0], [torch.zeros(3, 12, dtype=torch.float64)])
    alone[0].sum().backward()
    for name, p in stack.named_parameters():
        assert torch.allclose(second[name], p.grad, rtol=1e-10, atol=1e-12), name


def test_the_decoder_input_projection_stays_fp32_under_autocast() -> None:
    from motionlab.models.fused.deferred import DeferredWeight, deferred_linear

    weight, bias = torch.randn(30, 7, requires_grad=True), torch.randn(30, requires_grad=True)
    x = torch.randn(7, 4)
    with torch.autocast("cpu", dtype=torch.bfloat16):
        kept = deferred_linear(x, DeferredWeight(weight, 1, autocast=False), bias)
        cast = deferred_linear(x, DeferredWeight(weight, 1), bias)
    assert kept.dtype == torch.float32 and cast.dtype == torch.bfloat16
    torch.testing.assert_close(kept, torch.addmm(bias[:, None], weight, x))


@pytest.mark.parametrize(("tied", "decoding"), [(True, "sampling"), (False, "supervised")])
def test_the_reference_is_captured_whole_by_torch_compile(tied, decoding) -> None:
    """fullgraph=True fails on any graph break: a training step's forward and backward are
    one graph, as CUDA graphs (mode reduce-overhead) need; gradients as in eager mode."""
    import copy

    torch.manual_seed(0)
    model = Seq2SeqGRU(8, 16, tied=tied, decoding=decoding, impl="reference")
    compiled_model = copy.deepcopy(model)
    # a short window: the graph is the same steps unrolled fewer times (tracing 59 steps
    # took ~16 s), and a break in any step breaks this one too
    window = torch.randn(3, 12, 8)

    def step(m):
        predicted = m(window[:, :8], 4, window[:, 8:])
        return ((predicted - window[:, 8:]) ** 2).mean()

    compiled = torch.compile(step, fullgraph=True, backend="aot_eager")
    compiled(compiled_model).backward()
    step(model).backward()
    for (name, eager), traced in zip(
        model.named_parameters(), compiled_model.parameters(), strict=True
    ):
        assert traced.grad is not None, name
        assert torch.allclose(traced.grad, eager.grad, rtol=1e-5, atol=1e-7), name
