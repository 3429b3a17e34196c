"""siMLPe's port against its authors' forward pass: their model code and test loop, run
once on fixed weights and one input (``benchmarks/reference/simlpe_authors_forward.py``),
gave ``data/simlpe_authors_forward.pt``; the port, in both layouts, loads those weights
by the authors' parameter names and forecasts the same 25 frames."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch

from motionlab.models.simlpe import SiMLPe

FIXTURE = torch.load(
    Path(__file__).parent / "data" / "simlpe_authors_forward.pt", weights_only=True
)


@pytest.mark.parametrize("impl", ["fast", "reference"])
def test_the_port_forecasts_what_the_authors_code_forecasts(impl: str) -> None:
    model = SiMLPe(66, blocks=FIXTURE["blocks"], impl=impl).eval()
    model.load_state_dict(SiMLPe.adapt_state_dict(FIXTURE["state_dict"]))
    with torch.no_grad():
        predicted_mm = model(FIXTURE["observed_m"] * 1000, future_frames=25)
    expected_mm = FIXTURE["predicted_m"] * 1000
    assert predicted_mm.shape == expected_mm.shape == (1, 25, 66)
    # far from a copy of the last frame: the fixture's weights move every joint
    assert (expected_mm - FIXTURE["observed_m"][:, -1:] * 1000).abs().mean() > 10
    torch.testing.assert_close(predicted_mm, expected_mm, atol=1e-2, rtol=1e-5)  # 0.01 mm
