"""siMLPe's first released weights (2023, ``h36m_model_2023.pth``) score here as its
authors' own test procedure scores them, under either architecture.

The reference values (``data/simlpe_2023_released_random256.json``) come from running the
authors' test code on the same recordings at two commits
(``benchmarks/reference/simlpe_2023_authors_test.py``): the commit that released the
file (its model code today's: ``model=simlpe`` here), which gives what the release's users
measured, and the last commit whose model had the skip around the block stack that the
file was trained with (``model=simlpe_2023``), which gives the paper's level. Skipped,
with the reason, without the release or the weights; failed when the release is
configured (``MOTIONLAB_H36M``) or the weights' folder is (``MOTIONLAB_CHECKPOINTS``) and
the weights are not there.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import torch
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf
from released_weights import REPO, released_weights, s5_positions

from motionlab.evaluation.runner import evaluate_model
from motionlab.models.simlpe import SiMLPe
from motionlab.training.forecaster_config import build_forecaster

pytestmark = pytest.mark.real_data

REFERENCE = json.loads(
    (Path(__file__).parent / "data" / "simlpe_2023_released_random256.json").read_text()
)
#: Which reference each preset reproduces.
PRESETS = {"simlpe": "release_code", "simlpe_2023": "trained_code"}


@pytest.fixture(scope="module")
def weights() -> Path:
    return released_weights("simlpe/h36m_model_2023.pth", "siMLPe's 2023 weights")


def preset(name: str) -> dict:
    with initialize_config_dir(config_dir=str(REPO / "conf"), version_base="1.3"):
        cfg = compose("evaluate", overrides=[f"model={name}"])
    return OmegaConf.to_container(cfg.model, resolve=True)


@pytest.fixture(scope="module")
def data(real_data: Path):
    return s5_positions(real_data)


def test_the_file_loads_into_either_preset_through_the_adapter(weights: Path) -> None:
    state = torch.load(weights, map_location="cpu", weights_only=True)
    assert any(k.startswith("motion_transformer.transformer.") for k in state)
    for name in PRESETS:
        model, _ = build_forecaster({**preset(name), "weights": str(weights)}, 66)
        assert isinstance(model, SiMLPe) and model.blocks == 48
        assert model.stack_residual == (name == "simlpe_2023")
        torch.testing.assert_close(model.fc_in.weight, state["motion_fc_in.weight"])


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_each_preset_matches_the_authors_procedure_to_a_hundredth_of_a_mm(
    name: str, weights: Path, data
) -> None:
    model, _ = build_forecaster({**preset(name), "weights": str(weights)}, data.width)
    scored = evaluate_model(model, data, horizon_ms=1000, protocols=("random256",)).to_dict()
    reference = REFERENCE[PRESETS[name]]["actions"]
    assert set(scored["evaluated_actions"]) == set(reference)
    for action, theirs in reference.items():
        windows = scored["protocols"]["random256"]["per_window_mpjpe"][action]
        assert len(windows) == theirs["windows"] == 256
        ours = np.asarray(scored["per_frame_mpjpe"][action])
        np.testing.assert_allclose(ours, theirs["mpjpe"], atol=0.01, err_msg=action)
    average = scored["protocols"]["random256"]["average_mpjpe"]
    for ms in (80, 400, 1000):
        authors = np.mean([r["mpjpe"][ms // 40 - 1] for r in reference.values()])
        assert average[str(ms)] == pytest.approx(authors, abs=0.01)
