"""STS-GCN's port against its authors' forward pass: their model code, run once
(``benchmarks/reference/stsgcn_authors_forward.py``), gave ``data/stsgcn_authors_forward.pt``:
a small model with seeded random weights (stored there), and the released 25-frame 3D and
angle models (their inputs and outputs only; the weights are read from the release's
folder, and those tests skip without it). The port loads the authors' parameter names and
forecasts the same frames from the 50 frames the contract gives, of which it reads the
last 10."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
import torch
from omegaconf import OmegaConf

from motionlab.errors import ConfigError
from motionlab.models.stsgcn import ANGLE_COLUMNS, STSGCN, STSGCNAngles
from motionlab.training.forecaster_config import build_forecaster

REPO = Path(__file__).resolve().parents[2]
FIXTURE = torch.load(
    Path(__file__).parent / "data" / "stsgcn_authors_forward.pt", weights_only=True
)
#: Released weights: below MOTIONLAB_CHECKPOINTS, else the shared folder beside the checkout.
CHECKPOINTS = Path(
    os.environ.get("MOTIONLAB_CHECKPOINTS") or REPO.parent / "shared" / "checkpoints"
)
RELEASE = CHECKPOINTS / "stsgcn"


def released(name: str) -> Path:
    path = RELEASE / name
    if not path.exists():
        message = f"STS-GCN's released weights not found at {path} (MOTIONLAB_CHECKPOINTS)"
        if os.environ.get("MOTIONLAB_CHECKPOINTS"):
            pytest.fail(message)  # the weights' folder is configured: a missing file is an error
        pytest.skip(message)
    return path


def preset(name: str, **keys) -> torch.nn.Module:
    """The model a conf/model preset builds (with ``keys`` set), in eval mode."""
    config = OmegaConf.to_container(OmegaConf.load(REPO / "conf" / "model" / f"{name}.yaml"))
    config.update(keys)
    model, _ = build_forecaster(config, normalized_width=54)
    return model.eval()


def with_history(window: torch.Tensor, frames: int = 50, seed: int = 0) -> torch.Tensor:
    """``window`` behind ``frames - len`` frames of noise: the contract's 50 frames."""
    generator = torch.Generator().manual_seed(seed)
    scale = window.abs().mean()
    shape = (window.shape[0], frames - window.shape[1], window.shape[2])
    return torch.cat([scale * torch.randn(shape, generator=generator), window], dim=1)


def random_port(**keys) -> STSGCN:
    case = FIXTURE["random"]
    config = case["config"]
    model = STSGCN(
        3 * config["joints"],
        observed_frames=config["observed_frames"],
        output_frames=config["output_frames"],
        extrapolator_layers=config["extrapolator_layers"],
        dropout=0.0,
        **keys,
    )
    model.load_state_dict(STSGCN.adapt_state_dict(case["state_dict"]))
    return model


@pytest.mark.parametrize("mode", ["eval", "train"])
def test_the_port_computes_what_the_authors_model_computes(mode: str) -> None:
    """Random weights (every parameter and batch-norm statistic), so that each layer moves
    the output; in training mode the batch norms use the batch's statistics."""
    case = FIXTURE["random"]
    model = random_port().train(mode == "train")
    with torch.no_grad():
        predicted = model(with_history(case["observed"]), case["config"]["output_frames"])
    expected = case[f"predicted_{mode}"]
    assert predicted.shape == expected.shape == (3, 6, 15)
    assert expected.abs().mean() > 0.1
    # float32 through every layer: another CPU's kernels move an output by up to ~2e-5
    # (1.7e-5 on an AVX2-only EPYC); a wrong index or layer moves it by the output's own
    # size (~0.5)
    torch.testing.assert_close(predicted, expected, atol=1e-4, rtol=1e-4)


def test_the_3d_release_forecasts_what_the_authors_code_forecasts() -> None:
    case = FIXTURE["released_3d"]
    model = preset("stsgcn", weights=str(released("h36_3d_25frames_ckpt")))
    observed = with_history(case["observed_mm"])
    with torch.no_grad():
        predicted = model(observed, future_frames=25)
    expected = case["predicted_mm"]
    assert predicted.shape == expected.shape == (4, 25, 66)
    # a forecast, not a copy of the last frame: the weights move every joint
    assert (expected - case["observed_mm"][:, -1:]).abs().mean() > 10
    torch.testing.assert_close(predicted, expected, atol=1e-3, rtol=1e-5)  # 0.001 mm


def test_the_angle_release_forecasts_its_48_columns_and_holds_the_rest() -> None:
    case = FIXTURE["released_angles"]
    model = preset("stsgcn_angles", weights=str(released("h36_ang_25frames_ckpt")))
    observed = with_history(case["observed_expmap"])
    with torch.no_grad():
        predicted = model(observed, future_frames=25)
    assert predicted.shape == (4, 25, 99)
    columns = list(ANGLE_COLUMNS)
    torch.testing.assert_close(
        predicted[..., columns], case["predicted_columns"], atol=1e-5, rtol=1e-5
    )
    held = [c for c in range(99) if c not in ANGLE_COLUMNS]
    last = observed[:, -1:, held].expand(-1, 25, -1)
    assert torch.equal(predicted[..., held], last)
    # those columns change within the observed frames: only the last frame gives this
    assert (observed[:, -1, held] - observed[:, -2, held]).abs().min() > 0


def test_only_the_last_observed_frames_are_read() -> None:
    model = random_port().eval()
    observed = with_history(FIXTURE["random"]["observed"])
    changed = observed.clone()
    changed[:, : 50 - model.observed_frames] = 1e3 * torch.randn_like(
        changed[:, : 50 - model.observed_frames]
    )
    with torch.no_grad():
        assert torch.equal(model(observed, 6), model(changed, 6))
        changed[:, -1] += 1.0  # the last frame is read
        assert not torch.allclose(model(observed, 6), model(changed, 6))


def test_longer_forecasts_feed_the_passes_back() -> None:
    model = random_port().eval()
    observed = with_history(FIXTURE["random"]["observed"])
    with torch.no_grad():
        long = model(observed, 15)
        first = model(observed, 6)
        second = model(torch.cat([observed, first], dim=1), 6)
        third = model(torch.cat([observed, first, second], dim=1), 3)
        short = model(observed, 4)
    assert long.shape == (3, 15, 15)
    torch.testing.assert_close(long, torch.cat([first, second, third], dim=1))
    torch.testing.assert_close(short, first[:, :4])


def test_the_training_loss_is_one_pass_on_the_windows_last_frames() -> None:
    model = random_port().eval()
    window = torch.randn(3, 20, 15)
    needed = model.observed_frames + model.output_frames
    with torch.no_grad():
        predicted = model(window[:, -needed : -model.output_frames], model.output_frames)
        targets = window[:, -model.output_frames :]
        distance = torch.linalg.vector_norm((predicted - targets).view(3, -1, 5, 3), dim=-1)
        assert model.training_loss(window) == pytest.approx(float(distance.mean()))
        assert model.training_loss(window) == model.training_loss(window[:, -needed:])
    with pytest.raises(ConfigError, match="window_frames=9"):
        model.training_loss(window[:, :9])


def test_the_angle_loss_counts_the_predicted_columns_only() -> None:
    model = STSGCNAngles(99).eval()
    predicted, targets = torch.zeros(2, 3, 99), torch.zeros(2, 3, 99)
    targets[..., 0:6] = 5.0  # global columns: not the model's
    targets[..., ANGLE_COLUMNS[0]] = 2.0
    assert model.loss(predicted, targets) == pytest.approx(2.0)


def test_the_3d_preset_has_the_releases_size() -> None:
    model = preset("stsgcn")
    assert model.space == "xyz" and model.name == "STS-GCN"
    assert sum(p.numel() for p in model.parameters()) == 57_531  # learnt
    assert sum(t.numel() for t in model.state_dict().values()) == 58_395  # + batch-norm stats
    angles = preset("stsgcn_angles")
    assert angles.space == "expmap" and sum(p.numel() for p in angles.parameters()) == 46_011


def test_own_names_pass_through_and_wrong_sizes_are_config_errors() -> None:
    state = random_port().state_dict()
    assert STSGCN.adapt_state_dict(state).keys() == state.keys()
    with pytest.raises(ConfigError, match="joints x 3"):
        STSGCN(65)
    with pytest.raises(ConfigError, match="99 exp-map columns"):
        STSGCNAngles(66)
    with pytest.raises(ConfigError, match="extrapolator_kernel"):
        STSGCN(66, extrapolator_kernel=2)
