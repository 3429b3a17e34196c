"""The model on an accelerator: the reference GRU there computes what the float64 CPU
reference computes, compiled with CUDA graphs it keeps its gradients, and evaluation and
prediction follow the model's device. Runs on CUDA when there is one; with
MOTIONLAB_TEST_DEVICE=cpu (``benchmarks/gpu_check.sh --cpu``) the same checks run on the
CPU; skipped otherwise."""

from __future__ import annotations

import copy
import os

import pytest
import torch

from motionlab.models import Seq2SeqGRU

DEVICE = os.environ.get("MOTIONLAB_TEST_DEVICE", "cuda")

pytestmark = pytest.mark.skipif(
    DEVICE == "cuda" and not torch.cuda.is_available(),
    reason="no CUDA device (MOTIONLAB_TEST_DEVICE=cpu runs these checks on the CPU)",
)


def loss_and_grads(model: Seq2SeqGRU, window: torch.Tensor, forward=None):
    model.zero_grad()
    forward = model if forward is None else forward
    predicted = forward(window[:, :50], 10, window[:, 50:])
    loss = ((predicted - window[:, 50:]) ** 2).mean()
    loss.backward()
    return loss.detach().cpu().double(), [
        p.grad.detach().cpu().double() for p in model.parameters()
    ]


@pytest.mark.parametrize(("tied", "decoding"), [(True, "sampling"), (False, "supervised")])
def test_auto_on_the_device_computes_what_the_float64_reference_computes(tied, decoding):
    torch.manual_seed(0)
    model = Seq2SeqGRU(69, 256, tied=tied, decoding=decoding)
    window = torch.randn(16, 60, 69)
    exact_loss, exact = loss_and_grads(copy.deepcopy(model).double(), window.double())
    on_device = copy.deepcopy(model).to(DEVICE)
    assert on_device.decoder.implementation(16) == ("reference" if DEVICE == "cuda" else "fused")
    loss, grads = loss_and_grads(on_device, window.to(DEVICE))
    assert torch.allclose(loss, exact_loss, rtol=1e-4)
    for a, b in zip(grads, exact, strict=True):
        assert (a - b).norm() <= 1e-3 * b.norm() + 1e-7


def test_a_compiled_training_step_keeps_its_gradients():
    torch.manual_seed(0)
    model = Seq2SeqGRU(69, 256, impl="reference").to(DEVICE)
    compiled = copy.deepcopy(model)
    mode = "reduce-overhead" if DEVICE == "cuda" else None
    step = torch.compile(compiled, mode=mode, fullgraph=True)
    window = torch.randn(16, 60, 69, device=DEVICE)
    _, eager = loss_and_grads(model, window)
    for _ in range(3):  # warm-up and recording of the CUDA graph, then replays
        _, traced = loss_and_grads(compiled, window, forward=step)
    for a, b in zip(traced, eager, strict=True):
        assert (a - b).norm() <= 1e-4 * b.norm() + 1e-7


def test_evaluation_follows_the_models_device(synthetic_folder):
    from motionlab.data import load_motion_data
    from motionlab.evaluation.runner import evaluate_model

    torch.manual_seed(0)
    data = load_motion_data(synthetic_folder, actions=["walking", "eating"], one_hot=True)
    model = Seq2SeqGRU(data.width, 64)
    on_cpu = evaluate_model(copy.deepcopy(model), data, 400).to_dict()
    on_device = evaluate_model(copy.deepcopy(model).to(DEVICE), data, 400).to_dict()
    for action, values in on_cpu["actions"].items():
        for ms, value in values.items():
            assert on_device["actions"][action][ms] == pytest.approx(value, rel=1e-4)


def test_simlpes_fast_backward_under_bf16_autocast_on_the_device():
    """The hand-written block backward under the device's own autocast rules (on a GPU
    they differ from the CPU's: the layer norm is among its fp32 operations)."""
    from motionlab.models.simlpe import SiMLPe

    torch.manual_seed(0)
    model = SiMLPe(66, blocks=3).to(DEVICE)
    with torch.no_grad():
        for parameter in model.parameters():
            parameter.add_(0.1 * torch.randn_like(parameter))
    observed = (300 * torch.randn(8, 50, 66).cumsum(1) / 10).to(DEVICE)
    targets = observed[:, -10:].flip(1)
    grads = {}
    for impl in ("reference", "fast"):
        model.impl = impl
        model.zero_grad()
        with torch.autocast(DEVICE, dtype=torch.bfloat16):
            predicted = model(observed, 10)
        model.loss(predicted.float(), targets).backward()
        grads[impl] = [p.grad.detach().cpu().double() for p in model.parameters()]
    scale = max(g.norm() for g in grads["reference"])
    for fast, reference in zip(grads["fast"], grads["reference"], strict=True):
        assert (fast - reference).norm() <= 0.02 * reference.norm() + 1e-3 * scale
