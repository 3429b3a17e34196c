"""Draw a forecast on the skeleton: a PNG strip and a GIF, prediction over ground truth.

    python -m motionlab.visualize model=zero_velocity action=walking
    python -m motionlab.visualize ckpt=outputs/train/.../last.ckpt action=eating window=3

Files go to the run folder (outputs/visualize/<date>/<time>/): strip_<action>_<window>.png
and animation_<action>_<window>.gif. Global translation and rotation are removed, as for
the errors.
"""

from __future__ import annotations

from pathlib import Path

import hydra
import torch
from omegaconf import DictConfig

from motionlab.config import eval_arguments, friendly_errors
from motionlab.data.dataset import MotionData
from motionlab.data.h36m import FRAME_MS
from motionlab.data.windows import ALL_STRIDE, SOURCE_FRAMES
from motionlab.errors import ConfigError
from motionlab.evaluate import load_forecaster
from motionlab.evaluation.kinematics import euler_positions
from motionlab.evaluation.protocol import to_euler
from motionlab.evaluation.runner import euler_forecaster
from motionlab.models.contract import device_of, model_name
from motionlab.plots import save_animation, save_strip
from motionlab.validate import EVALUATE_RULES, check


@torch.no_grad()
def forecast_positions(
    model,
    data: MotionData,
    action: str,
    window: int,
    horizon_ms: int,
    protocol: str = "srnn8",
    stride: int = ALL_STRIDE,
):
    """(observed, ground truth, predicted) joint positions in mm of one test window of
    ``protocol``."""
    if action not in data.evaluable_actions:
        raise ConfigError(
            f"action={action}: no test recordings for it here; "
            f"choose one of {', '.join(data.evaluable_actions)}"
        )
    frames = horizon_ms // FRAME_MS
    count = len(data.test_window_starts(action, frames, protocol, stride))
    if not 0 <= window < count:
        raise ConfigError(f"window={window}: {protocol} has windows 0..{count - 1} of {action}")
    windows = torch.from_numpy(data.test_windows(action, frames, protocol, stride))
    windows = windows[window : window + 1].to(device_of(model))
    window = 0
    observed = windows[:, :SOURCE_FRAMES]
    predicted = euler_forecaster(model.eval(), data.normalization)(observed, frames)
    truth = to_euler(windows, data.normalization)
    positions = euler_positions(truth[window]).cpu()
    return (
        positions[:SOURCE_FRAMES],
        positions[SOURCE_FRAMES:],
        euler_positions(predicted[window]).cpu(),
    )


@hydra.main(version_base="1.3", config_path="../conf", config_name="visualize")
@friendly_errors
def main(cfg: DictConfig) -> None:
    check(cfg, EVALUATE_RULES)
    forecaster = load_forecaster(cfg)
    protocols = eval_arguments(cfg.eval)["protocols"]
    observed, truth, predicted = forecast_positions(
        forecaster.model,
        forecaster.data,
        str(cfg.action),
        int(cfg.window),
        int(cfg.horizon_ms),
        protocols[0],
        int(cfg.eval.stride),
    )
    name = forecaster.name or model_name(forecaster.model)
    title = f"{name} — {cfg.action}, window {cfg.window}"
    folder = Path(cfg.paths.run_dir)
    stem = f"{cfg.action}_{cfg.window}"
    strip = save_strip(folder / f"strip_{stem}.png", observed, truth, predicted, title=title)
    gif = save_animation(folder / f"animation_{stem}.gif", observed, truth, predicted, title=title)
    print(f"wrote {strip}\nwrote {gif}")


if __name__ == "__main__":
    main()
