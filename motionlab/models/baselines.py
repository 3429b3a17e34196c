"""The paper's simple baselines, which forecast directly in Euler-angle space.

They have no parameters; they are modules only so that every forecaster is built and
selected the same way (``model=zero_velocity``, ``model=running_average``).
"""

from __future__ import annotations

import torch

from motionlab.data.h36m import NUM_COLUMNS
from motionlab.errors import ConfigError
from motionlab.models.contract import Forecaster


class RunningAverage(Forecaster):
    """Repeat the mean of the last ``frames`` observed poses (Euler angles) forever.

    With ``frames=1`` this is the zero-velocity baseline. The average is taken over Euler
    angles, as in the official baseline code, not over exponential maps.
    """

    #: The official baselines average Euler-angle poses.
    space = "euler"
    #: Nothing to learn: ``motionlab.train`` evaluates it directly.
    trainable = False

    def __init__(self, frames: int = 2, input_size: int = NUM_COLUMNS) -> None:
        super().__init__()
        if not isinstance(frames, int) or frames < 1:
            raise ConfigError(f"model.frames must be at least 1, got {frames}")
        self.frames = frames

    @property
    def name(self) -> str:
        return "zero_velocity" if self.frames == 1 else f"running_average_{self.frames}"

    def forward(
        self, observed: torch.Tensor, future_frames: int, targets: torch.Tensor | None = None
    ) -> torch.Tensor:
        """(B, S, 99) observed Euler poses -> (B, future_frames, 99)."""
        if observed.shape[1] < self.frames:
            raise ValueError(f"need {self.frames} observed frames, got {observed.shape[1]}")
        mean = observed[:, -self.frames :].mean(dim=1, keepdim=True)
        return mean.expand(-1, future_frames, -1)


class ZeroVelocity(RunningAverage):
    """Repeat the last observed pose: the baseline the paper found hard to beat."""

    def __init__(self, input_size: int = NUM_COLUMNS) -> None:
        super().__init__(frames=1, input_size=input_size)
