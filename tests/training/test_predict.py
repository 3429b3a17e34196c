"""Using a trained model on new motion: the Python API and ``python -m motionlab.predict``."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch
from conftest import compose_config

from motionlab.config.training_run import train
from motionlab.data import load_motion_data
from motionlab.errors import ConfigError
from motionlab.evaluation.angles import poses_to_euler
from motionlab.evaluation.forecast import protocol_forecaster
from motionlab.predict import Predictor


def compose_train(*overrides: str):
    return compose_config("train", *overrides)


@pytest.fixture(scope="module")
def checkpoint(synthetic_folder: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    run = tmp_path_factory.mktemp("run")
    cfg = compose_train(
        f"data.path={synthetic_folder}",
        f"paths.run_dir={run}",
        "model.hidden_size=16",
        "trainer.max_steps=3",
        "trainer.val_check_interval=3",
        "trainer.enable_progress_bar=false",
    )
    train(cfg)
    return run / "checkpoints" / "last.ckpt"


def test_the_api_forecasts_what_the_evaluation_forecasts(checkpoint, synthetic_folder) -> None:
    predictor = Predictor.from_checkpoint(checkpoint)
    data = load_motion_data(synthetic_folder, actions="all", one_hot=True)
    windows = torch.from_numpy(data.test_windows("eating", 25))
    evaluated = protocol_forecaster(predictor.model, data.normalization)(windows[:, :50], 25)
    # the same windows as raw exp-maps, as a user would hand them over
    raw = data.normalization.denormalize(windows[:, :50, : data.normalization.width]).numpy()
    forecast = predictor(raw, frames=25, action="eating")
    assert forecast.shape == (8, 25, 99)
    assert torch.allclose(poses_to_euler(torch.from_numpy(forecast)), evaluated, atol=1e-5)
    single = predictor(raw[3], frames=25, action="eating")
    assert single.shape == (25, 99) and np.allclose(single, forecast[3], atol=1e-6)


@pytest.mark.parametrize(
    ("observed", "action", "message"),
    [
        (np.zeros((60, 54)), "eating", "must be \\(frames, 99\\)"),
        (np.zeros((20, 99)), "eating", "20 observed frames"),
        (np.zeros((60, 99)), "juggling", "action=juggling"),
        (np.zeros((60, 99)), None, "action=None"),
    ],
)
def test_clear_errors(checkpoint, observed, action, message) -> None:
    with pytest.raises(ConfigError, match=message):
        Predictor.from_checkpoint(checkpoint)(observed, 25, action)


def test_the_command_turns_a_recording_into_a_forecast(
    checkpoint, synthetic_folder, tmp_path, command
):
    recording = next(synthetic_folder.rglob("S5/walking_1.txt"))
    out = tmp_path / "forecast.txt"
    done = command(
        "motionlab.predict",
        f"ckpt={checkpoint}",
        f"input={recording}",
        "start=0",
        "frames=25",
        "action=walking",
        f"output={out}",
        "strip=true",
        f"paths.output_dir={tmp_path / 'outputs'}",
    )
    assert done.returncode == 0, done.stderr
    forecast = np.loadtxt(out, delimiter=",")
    assert forecast.shape == (25, 99) and out.with_suffix(".png").is_file()
    # the first 50 frames at 25 fps are the first 100 lines of the 50 Hz file
    observed = np.loadtxt(recording, delimiter=",")[:100:2]
    expected = Predictor.from_checkpoint(checkpoint)(observed, 25, "walking")
    assert np.allclose(forecast, expected, atol=1e-6)
