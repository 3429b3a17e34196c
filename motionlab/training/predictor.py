"""A trained forecaster as a function: the release's exp-map frames in, exp-map frames out.

from motionlab.predict import Predictor   # or motionlab.training.predictor
predictor = Predictor.from_checkpoint("outputs/train/<date>/<time>/checkpoints/last.ckpt")
forecast = predictor(observed, frames=25, action="walking")  # (25, 99) at 25 fps
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from motionlab.data.h36m import NUM_COLUMNS, SOURCE_FPS
from motionlab.data.normalization import Normalization
from motionlab.data.reader import parse_sequence
from motionlab.data.windows import SOURCE_FRAMES
from motionlab.errors import ConfigError
from motionlab.evaluation.spaces import to_model_space
from motionlab.models.contract import device_of, space_of
from motionlab.training.checkpoints import load_checkpoint


class Predictor:
    """A trained forecaster with the statistics and labels it was trained with."""

    def __init__(
        self,
        model: torch.nn.Module,
        normalization: Normalization,
        actions: list[str],
        one_hot: bool,
    ) -> None:
        self.model = model.eval()
        self.normalization, self.actions, self.one_hot = normalization, actions, one_hot
        self.space = space_of(model)
        if self.space == "euler":
            raise ConfigError("a model in Euler space has no exp-map forecast to give")

    @classmethod
    def from_checkpoint(cls, path: str | Path, device: str = "cpu") -> Predictor:
        module = load_checkpoint(str(path), device)
        return cls(
            module.model,
            module.normalization,
            list(module.hparams.actions),
            bool(module.hparams.one_hot),
        )

    @property
    def device(self) -> torch.device:
        return device_of(self.model)

    @torch.no_grad()
    def __call__(
        self, observed: np.ndarray | torch.Tensor, frames: int = 25, action: str | None = None
    ) -> np.ndarray:
        """(frames_in, 99) or (batch, frames_in, 99) exp-map frames at 25 fps -> the next
        ``frames`` frames, same layout; the last 50 observed frames (2 s) are read."""
        raw = np.asarray(observed, dtype=np.float64)
        single = raw.ndim == 2
        raw = raw[None] if single else raw
        if raw.ndim != 3 or raw.shape[-1] != NUM_COLUMNS:
            raise ConfigError(
                f"observed frames must be (frames, {NUM_COLUMNS}) or (batch, frames, "
                f"{NUM_COLUMNS}) exp-map values; got shape {tuple(np.shape(observed))}"
            )
        if raw.shape[1] < SOURCE_FRAMES:
            raise ConfigError(
                f"{raw.shape[1]} observed frames: the model reads {SOURCE_FRAMES} "
                f"(2 s at 25 fps); give at least that many"
            )
        if frames < 1:
            raise ConfigError(f"frames={frames}: ask for at least one forecast frame")
        normalized = self.normalization.normalize(raw[:, -SOURCE_FRAMES:])
        normalized = np.concatenate([normalized, self._label(action, normalized.shape[:2])], -1)
        inputs = torch.from_numpy(normalized).to(self.device)
        weight = next(iter(self.model.parameters()), None)
        dtype = weight.dtype if weight is not None else torch.float32
        model_input = to_model_space(inputs, self.space, self.normalization).to(dtype)
        predicted = self.model(model_input, frames)
        if self.space == "normalized":
            predicted = self.normalization.denormalize(predicted[..., : self.normalization.width])
        forecast = predicted.double().cpu().numpy()
        return forecast[0] if single else forecast

    def _label(self, action: str | None, shape: tuple[int, int]) -> np.ndarray:
        """The one-hot columns a supervised model was trained with (none otherwise)."""
        if not self.one_hot:
            return np.zeros((*shape, 0), dtype=np.float32)
        if action is None and len(self.actions) == 1:
            action = self.actions[0]
        if action not in self.actions:
            raise ConfigError(
                f"action={action}: this model was trained with the action label; give one "
                f"of {', '.join(self.actions)}"
            )
        label = np.zeros((*shape, len(self.actions)), dtype=np.float32)
        label[..., self.actions.index(action)] = 1.0
        return label


def read_recording(path: Path, fps: int) -> np.ndarray:
    """A recording in the release's text format, at 25 fps (every second 50 Hz frame)."""
    if not path.is_file():
        raise ConfigError(f"input={path}: no such file")
    frames = parse_sequence(path.read_bytes(), str(path)).astype(np.float64)
    if fps == SOURCE_FPS:
        return frames[::2]
    if fps == SOURCE_FPS // 2:
        return frames
    raise ConfigError(f"input_fps={fps}: the release's 50 or the model's 25")
