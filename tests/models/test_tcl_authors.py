"""TCL + siMLPe's port against its authors' forward pass: their model code (the whole
TCL model, prior-compensation head and stage scalars included) and test loop, run once on
fixed weights and one input (``benchmarks/reference/tcl_authors_forward.py``), gave
``data/tcl_authors_forward.pt``; ``model=tcl_simlpe`` (siMLPe on 10 frames), in both
layouts, loads that state dict as it is and forecasts the same 25 frames."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch
from omegaconf import OmegaConf

from motionlab.models.simlpe import SiMLPe, tcl_forecaster
from motionlab.training.forecaster_config import build_forecaster

FIXTURE = torch.load(Path(__file__).parent / "data" / "tcl_authors_forward.pt", weights_only=True)
PRESET = Path(__file__).parents[2] / "conf" / "model" / "tcl_simlpe.yaml"


def tcl_model(impl: str, tmp_path: Path) -> torch.nn.Module:
    """The preset, with the fixture's block count, loading the fixture's file as it is."""
    weights = tmp_path / "model.pth"
    torch.save(FIXTURE["state_dict"], weights)
    config = OmegaConf.to_container(OmegaConf.load(PRESET))
    config.update(blocks=FIXTURE["blocks"], impl=impl, weights=str(weights))
    model, input_size = build_forecaster(config, normalized_width=0)
    assert input_size == 66
    return model.eval()


def test_the_preset_is_siMLPe_on_the_authors_frames() -> None:
    config = OmegaConf.load(PRESET)
    assert config._target_ == "motionlab.models.simlpe.SiMLPe"
    assert (
        (config.observed_frames, config.output_frames)
        == (
            FIXTURE["observed_frames"],
            FIXTURE["output_frames"],
        )
        == (10, 10)
    )


@pytest.mark.parametrize("impl", ["fast", "reference"])
def test_the_port_forecasts_what_the_authors_code_forecasts(impl: str, tmp_path: Path) -> None:
    model = tcl_model(impl, tmp_path)
    with torch.no_grad():
        predicted_mm = model(FIXTURE["observed_m"] * 1000, future_frames=25)
    expected_mm = FIXTURE["predicted_m"] * 1000
    assert predicted_mm.shape == expected_mm.shape == (1, 25, 66)
    # far from a copy of the last frame: the fixture's weights move every joint
    assert (expected_mm - FIXTURE["observed_m"][:, -1:] * 1000).abs().mean() > 10
    torch.testing.assert_close(predicted_mm, expected_mm, atol=1e-2, rtol=1e-5)  # 0.01 mm


@pytest.mark.parametrize("impl", ["fast", "reference"])
def test_the_first_40_of_the_50_observed_frames_change_nothing(impl: str, tmp_path: Path) -> None:
    model = tcl_model(impl, tmp_path)
    observed = FIXTURE["observed_m"] * 1000
    other = observed.clone()
    other[:, :40] = 1000 * torch.randn_like(other[:, :40])
    changed_last = observed.clone()
    changed_last[:, 40] += 10.0  # the first frame the model reads
    with torch.no_grad():
        forecast = model(observed, future_frames=25)
        assert torch.equal(model(other, future_frames=25), forecast)
        assert not torch.allclose(model(changed_last, future_frames=25), forecast)


def test_the_adapter_keeps_the_forecaster_and_the_motion_rows_of_its_output() -> None:
    state = FIXTURE["state_dict"]
    forecaster = tcl_forecaster(state)
    assert not any(k.startswith(("pred_model.", "cal_alpha.", "al_total")) for k in forecaster)
    assert forecaster["motion_fc_out.weight"].shape == (66, 66)
    assert torch.equal(
        forecaster["motion_fc_out.weight"], state["pred_model.motion_fc_out.weight"][:66]
    )
    assert torch.equal(
        forecaster["motion_fc_out.bias"], state["pred_model.motion_fc_out.bias"][:66]
    )
    adapted = SiMLPe.adapt_state_dict(state)
    own = SiMLPe(66, observed_frames=10, blocks=FIXTURE["blocks"]).state_dict()
    assert set(adapted) == set(own)
    # a state dict of another kind goes through untouched
    plain = {"fc_in.weight": torch.zeros(66, 66)}
    assert tcl_forecaster(plain) is plain
