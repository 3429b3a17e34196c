"""STARS' port against its authors' model code (``benchmarks/reference/
stars_authors_forward.py`` ran it once and wrote ``data/stars_authors_forward.pt``):

- ``random``: their model made small, on random weights stored in the fixture (as int8
  codes on a power-of-two grid, exact in float32), in both versions (the time mask on and
  off): the port loads the same weights by the authors' names and forecasts and
  reconstructs the same frames;
- ``released``: the released weights (read from the shared folder; skipped without them)
  on seeded walks: the same forecast, reconstruction and training objective, and the
  checkpoint's numbers accounted for.

Plus what the authors' code does not show: the port reads only the last 10 of the 50
frames it is given, and longer forecasts feed its own output back.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest
import torch

from motionlab.errors import ConfigError
from motionlab.models.stars import STARS
from motionlab.training.forecaster_config import build_forecaster

FIXTURE = torch.load(Path(__file__).parent / "data" / "stars_authors_forward.pt", weights_only=True)
#: Released weights: below MOTIONLAB_CHECKPOINTS, else the shared folder beside the checkout.
CHECKPOINTS = Path(
    os.environ.get("MOTIONLAB_CHECKPOINTS")
    or Path(__file__).parents[2].parent / "shared" / "checkpoints"
)
WEIGHTS = CHECKPOINTS / "stars" / "h36_3d_10_25_2_35_long_ckpt_local"
#: The authors' training log's parameter count, and the numbers their state dict holds.
PARAMETERS, CHECKPOINT_NUMBERS = 228_386, 405_382


def random_state() -> dict[str, torch.Tensor]:
    """The fixture's random weights, under the authors' names (every shared copy too)."""
    random = FIXTURE["random"]
    return {
        name: random["offsets"][name] + code.float() * random["scales"][name]
        for name, code in random["codes"].items()
    }


def released_weights() -> Path:
    if not WEIGHTS.exists():
        message = f"STARS' released weights not found at {WEIGHTS} (MOTIONLAB_CHECKPOINTS)"
        if os.environ.get("MOTIONLAB_CHECKPOINTS"):
            pytest.fail(message)  # the weights' folder is configured: a missing file is an error
        pytest.skip(message)
    return WEIGHTS


@pytest.fixture(scope="module")
def released() -> STARS:
    model, _ = build_forecaster(
        {"_target_": "motionlab.models.stars.STARS", "weights": str(released_weights())}, 54
    )
    return model.eval()


@pytest.mark.parametrize("version", ["long", "short"])
def test_the_port_forecasts_what_the_authors_code_forecasts(version: str) -> None:
    random = FIXTURE["random"]
    model = STARS(66, **random["config"], version=version).eval()
    # every parameter comes from the file: none is left at its initialisation
    model.load_state_dict(STARS.adapt_state_dict(random_state()), strict=True)
    suffix = "" if version == "long" else "_short"
    observed = random["observed_mm"]
    with torch.no_grad():
        predicted = model(observed, future_frames=random["config"]["output_frames"])
        reconstructed = model.reconstruct(observed)
    expected = random[f"predicted{suffix}_mm"]
    # far from a copy of the last frame, and the time mask matters: every part counts
    assert (expected - observed[:, -1:]).abs().mean() > 10
    assert (random["predicted_mm"] - random["predicted_short_mm"]).abs().mean() > 1
    torch.testing.assert_close(predicted, expected, atol=1e-3, rtol=1e-5)
    torch.testing.assert_close(
        reconstructed, random[f"reconstructed{suffix}_mm"], atol=1e-3, rtol=1e-5
    )


def test_the_shared_graphs_are_held_once_and_must_agree() -> None:
    state = random_state()
    adapted = STARS.adapt_state_dict(state)
    # 8 layers' two graph tensors in the file, 4 graphs here
    assert sum(".gcn." in k for k in state) == 16
    assert sum(k.startswith("graphs.") for k in adapted) == 8
    state["st_gcnns.5.gcn.A"] = state["st_gcnns.5.gcn.A"] + 1  # layer 5 shares layer 1's
    with pytest.raises(ConfigError, match="st_gcnns.5.gcn.A differs"):
        STARS.adapt_state_dict(state)
    own = STARS(66).state_dict()
    assert STARS.adapt_state_dict(own).keys() == own.keys()  # the port's own names pass


def test_the_port_has_the_authors_parameters() -> None:
    model = STARS(66)
    assert sum(p.numel() for p in model.parameters()) == PARAMETERS


def test_the_released_checkpoint_is_every_number_accounted_for(released: STARS) -> None:
    state = torch.load(WEIGHTS, map_location="cpu", weights_only=True)
    assert sum(v.numel() for v in state.values()) == CHECKPOINT_NUMBERS
    # the shared graphs' 4 repeated copies (2 tensors of 35x22x22 and 22x35x35 each), the
    # batch norms' statistics, and the distinct parameters
    repeated = 4 * (35 * 22 * 22 + 22 * 35 * 35)
    statistics = sum(v.numel() for k, v in released.state_dict().items() if "norm." in k) - sum(
        p.numel() for k, p in released.named_parameters() if "norm." in k
    )
    assert (repeated, statistics) == (175_560, 1_436)
    assert PARAMETERS + repeated + statistics == CHECKPOINT_NUMBERS
    assert sum(p.numel() for p in released.parameters()) == PARAMETERS


def test_the_released_weights_forecast_what_the_authors_code_forecasts(released: STARS) -> None:
    data = FIXTURE["released"]
    walk = data["window_mm"]  # (2, 35, 66) mm: 10 observed, 25 future
    assert data["parameters"] == PARAMETERS
    assert data["state_dict_numbers"] == CHECKPOINT_NUMBERS
    # the contract's 50 observed frames: the walk's 10 last, after 40 the model must not read
    observed = torch.cat([torch.zeros(2, 40, 66), walk[:, :10]], dim=1)
    with torch.no_grad():
        predicted = released(observed, future_frames=25)
        reconstructed = released.reconstruct(walk[:, :10])
        window = torch.cat([torch.zeros(2, 40, 66), walk], dim=1)  # 50 observed + 25 future
        loss = released.training_loss(window)
    # mm, as the authors' model works: their forecast moves tens of mm off the last frame
    assert (data["predicted_mm"] - walk[:, 9:10]).abs().mean() > 10
    torch.testing.assert_close(predicted, data["predicted_mm"], atol=1e-3, rtol=1e-5)
    torch.testing.assert_close(reconstructed, data["reconstructed_mm"], atol=1e-3, rtol=1e-5)
    torch.testing.assert_close(loss, data["loss_mm"], atol=1e-4, rtol=1e-5)


def test_only_the_last_observed_frames_are_read() -> None:
    torch.manual_seed(0)
    model = STARS(66).eval()
    observed = torch.cumsum(10 * torch.randn(2, 50, 66), dim=1)
    changed = observed.clone()
    changed[:, :40] = torch.randn(2, 40, 66) * 1000  # frames 0..39: nothing
    with torch.no_grad():
        predicted = model(observed, 25)
        torch.testing.assert_close(model(changed, 25), predicted, atol=0, rtol=0)
        for frame in (40, 49):  # any of frames 40..49 changes the forecast
            moved = observed.clone()
            moved[:, frame] += 50
            assert (model(moved, 25) - predicted).abs().max() > 1e-3


def test_longer_forecasts_feed_the_output_back() -> None:
    torch.manual_seed(0)
    model = STARS(66).eval()
    observed = torch.cumsum(10 * torch.randn(2, 50, 66), dim=1)
    with torch.no_grad():
        long = model(observed, 60)
        first = model(observed, 25)
        second = model(torch.cat([observed, first], dim=1), 25)
        short = model(observed, 10)
    assert long.shape == (2, 60, 66)
    torch.testing.assert_close(long[:, :25], first)
    torch.testing.assert_close(long[:, 25:50], second)
    torch.testing.assert_close(short, first[:, :10])


def test_configs_it_cannot_run_are_one_line_errors() -> None:
    with pytest.raises(ConfigError, match="dct_coefficients=36"):
        STARS(66, dct_coefficients=36)
    with pytest.raises(ConfigError, match="version=medium"):
        STARS(66, version="medium")
    with pytest.raises(ConfigError, match="input_size=54"):
        STARS(54)
    with pytest.raises(ConfigError, match="horizon=1s"):
        STARS(66).training_loss(torch.zeros(1, 60, 66))
