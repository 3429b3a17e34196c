"""siMLPe: the fast layout computes the reference's numbers, the released names load, the
forecast slides over its own output, and the loss is the authors' (in metres)."""

from __future__ import annotations

import pickle
from pathlib import Path

import pytest
import torch

from motionlab.errors import ConfigError
from motionlab.models.simlpe import SiMLPe, dct_matrix
from motionlab.models.weights import load_weights
from motionlab.training.forecaster_config import build_forecaster

TARGET = "motionlab.models.simlpe.SiMLPe"


def trained_looking(blocks: int = 3, dtype=torch.float64, seed: int = 0) -> SiMLPe:
    """A small siMLPe with weights far from their near-identity start (so that every
    block's arithmetic matters)."""
    torch.manual_seed(seed)
    model = SiMLPe(66, blocks=blocks).to(dtype)
    with torch.no_grad():
        for parameter in model.parameters():
            parameter.add_(0.1 * torch.randn_like(parameter))
    return model


def windows(batch: int = 5, dtype=torch.float64) -> tuple[torch.Tensor, torch.Tensor]:
    torch.manual_seed(1)
    observed = 300 * torch.randn(batch, 50, 66, dtype=dtype).cumsum(1) / 10
    return observed, observed[:, -10:].flip(1)


def loss_and_gradients(model: SiMLPe, impl: str) -> tuple[torch.Tensor, list[torch.Tensor]]:
    model.impl = impl
    model.zero_grad()
    observed, targets = windows(dtype=next(model.parameters()).dtype)
    loss = model.loss(model(observed, 10), targets)
    loss.backward()
    return loss.detach(), [p.grad.clone() for p in model.parameters()]


@pytest.mark.parametrize(("dtype", "rtol"), [(torch.float64, 1e-10), (torch.float32, 2e-4)])
def test_the_fast_layout_gives_the_references_loss_and_gradients(dtype, rtol) -> None:
    model = trained_looking(dtype=dtype)
    loss, grads = loss_and_gradients(model, "reference")
    fast_loss, fast_grads = loss_and_gradients(model, "fast")
    torch.testing.assert_close(fast_loss, loss, rtol=rtol, atol=0)
    # against the largest gradient: the temporal FC biases get none (each adds the same to
    # every feature of a coefficient, which the layer norm takes out), only rounding
    scale = max(g.abs().max() for g in grads)
    assert scale > 0
    for fast, reference in zip(fast_grads, grads, strict=True):
        torch.testing.assert_close(fast, reference, rtol=0, atol=rtol * scale)


def test_without_gradients_the_fast_layout_forecasts_the_references_numbers() -> None:
    """Evaluation runs the blocks without keeping anything for a backward: same forecast."""
    model = trained_looking()
    observed, _ = windows()
    with torch.no_grad():
        model.impl = "reference"
        reference = model(observed, 25)
        model.impl = "fast"
        fast = model(observed, 25)
    torch.testing.assert_close(fast, reference, rtol=1e-10, atol=1e-9)


def test_under_bf16_autocast_the_fast_layout_trains_like_the_reference() -> None:
    """The block stack's hand-written backward under autocast: products in bf16, every
    gradient back in the parameter's own dtype and within bf16's rounding of the
    reference's."""
    model = trained_looking(dtype=torch.float32)
    results = {}
    for impl in ("reference", "fast"):
        model.impl = impl
        model.zero_grad()
        observed, targets = windows(dtype=torch.float32)
        with torch.autocast("cpu", dtype=torch.bfloat16):
            predicted = model(observed, 10)
        model.loss(predicted.float(), targets).backward()
        results[impl] = [p.grad.clone() for p in model.parameters()]
    # against the largest gradient, as above: the FC biases' gradients are rounding only
    scale = max(g.norm() for g in results["reference"])
    pairs = zip(model.parameters(), results["fast"], results["reference"], strict=True)
    for parameter, fast, reference in pairs:
        assert fast.dtype == parameter.dtype
        assert (fast - reference).norm() <= 0.02 * reference.norm() + 1e-3 * scale


def test_under_bf16_autocast_the_norm_scale_is_not_rounded_to_bf16() -> None:
    """Only the products run in bf16. Adam moves the norm's scale, which sits near 1, by
    steps far below bf16's resolution there (1/128): rounded to bf16, such a step would
    not reach the forecast at all, and the scale would not train."""
    model = trained_looking(dtype=torch.float32)
    observed, _ = windows(dtype=torch.float32)
    with torch.no_grad(), torch.autocast("cpu", dtype=torch.bfloat16):
        model.norm_scale.fill_(1.0)
        before = model(observed, 10)
        model.norm_scale.add_(1e-3)
        after = model(observed, 10)
    assert not torch.equal(before, after)


def test_the_dct_is_orthonormal_and_its_first_row_is_the_mean() -> None:
    dct = dct_matrix(50)
    torch.testing.assert_close(dct @ dct.T, torch.eye(50, dtype=torch.float64))
    torch.testing.assert_close(dct[0], torch.full((50,), 50**-0.5, dtype=torch.float64))


def test_a_fresh_model_forecasts_the_last_frame() -> None:
    """The authors' initialisation (gain 1e-8 on the output and block FCs): it starts as
    the zero-velocity baseline."""
    observed, _ = windows(dtype=torch.float32)
    predicted = SiMLPe(66, blocks=4)(observed, 25)
    torch.testing.assert_close(predicted, observed[:, -1:].expand(-1, 25, -1), atol=1e-3, rtol=0)


def test_longer_forecasts_slide_the_window_over_the_models_own_output() -> None:
    model = trained_looking()
    observed, _ = windows()
    forecast = model(observed, 25)
    first = model(observed, 10)
    torch.testing.assert_close(forecast[:, :10], first)
    slid = torch.cat([observed[:, 10:], first], dim=1)
    torch.testing.assert_close(forecast[:, 10:20], model(slid, 10))
    assert forecast.shape == (5, 25, 66)


def test_the_loss_is_the_mean_joint_distance_plus_that_of_the_velocities_in_metres() -> None:
    targets = torch.zeros(2, 10, 66)
    shifted = targets.clone().unflatten(-1, (22, 3))
    shifted[..., 0], shifted[..., 1] = 3.0, 4.0  # every joint 5 mm off, the same each frame
    model = SiMLPe(66, blocks=1)
    assert model.loss(shifted.flatten(-2), targets).item() == pytest.approx(0.005)
    growing = shifted * torch.arange(1, 11.0)[None, :, None, None]  # 5 mm more each frame
    expected = 0.005 * 5.5 + 0.005  # mean distance 5 x mean(1..10), velocity 5 mm a frame
    assert model.loss(growing.flatten(-2), targets).item() == pytest.approx(expected)


def authors_state_dict(model: SiMLPe, blocks_named: str) -> dict[str, torch.Tensor]:
    """``model``'s weights as the authors' code names and shapes them."""
    state = {
        "motion_fc_in.weight": model.fc_in.weight,
        "motion_fc_in.bias": model.fc_in.bias,
        "motion_fc_out.weight": model.fc_out.weight,
        "motion_fc_out.bias": model.fc_out.bias,
    }
    for n in range(model.blocks):
        state[f"{blocks_named}.{n}.fc0.fc.weight"] = model.temporal_weight[n]
        state[f"{blocks_named}.{n}.fc0.fc.bias"] = model.temporal_bias[n]
        state[f"{blocks_named}.{n}.norm0.alpha"] = model.norm_scale[n].reshape(1, -1, 1)
        state[f"{blocks_named}.{n}.norm0.beta"] = model.norm_shift[n].reshape(1, -1, 1)
    return {k: v.detach().clone().float() for k, v in state.items()}


@pytest.mark.parametrize("blocks_named", ["motion_transformer.transformer", "motion_mlp.mlps"])
def test_the_authors_weights_load_under_either_name(tmp_path: Path, blocks_named: str) -> None:
    source = trained_looking(dtype=torch.float32, seed=5)
    path = tmp_path / "released.pth"
    torch.save(authors_state_dict(source, blocks_named), path)
    model, _ = build_forecaster({"_target_": TARGET, "blocks": 3, "weights": str(path)}, 54)
    for name, value in source.state_dict().items():
        assert torch.equal(model.state_dict()[name], value), name


def test_weights_that_do_not_fit_are_one_line_naming_the_file(tmp_path: Path) -> None:
    path = tmp_path / "three_blocks.pth"
    torch.save(authors_state_dict(trained_looking(dtype=torch.float32), "motion_mlp.mlps"), path)
    with pytest.raises(ConfigError) as error:
        build_forecaster({"_target_": TARGET, "blocks": 4, "weights": str(path)}, 54)
    assert str(path) in str(error.value) and "does not fit" in str(error.value)
    assert "\n" not in str(error.value)


class Payload:
    """Any object that is not tensors: unpickling it would run code."""


def test_a_file_that_is_not_weights_only_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "pickled.pth"
    path.write_bytes(pickle.dumps(Payload()))
    with pytest.raises(ConfigError, match="not a weights-only state dict"):
        load_weights(SiMLPe(66, blocks=1), path)
    with pytest.raises(ConfigError, match="no such file"):
        load_weights(SiMLPe(66, blocks=1), tmp_path / "absent.pth")


def test_a_motionlab_checkpoints_model_weights_load_too(tmp_path: Path) -> None:
    source = trained_looking(dtype=torch.float32, blocks=2)
    path = tmp_path / "last.ckpt"
    prefixed = {f"model.{k}": v for k, v in source.state_dict().items()}
    torch.save({"state_dict": prefixed, "global_step": 7}, path)
    model = SiMLPe(66, blocks=2)
    load_weights(model, path)
    assert torch.equal(model.temporal_weight, source.temporal_weight)
