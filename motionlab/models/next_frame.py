"""Forecasters that predict one frame from the next, as the prior-work models (ERD,
LSTM-3LR, S-RNN) do: they read the observed frames one at a time, each step predicting the
following frame, then continue on their own predictions.

A subclass gives ``initial_state`` and ``step``; ``forward`` is the contract's forecast.
"""

from __future__ import annotations

from typing import Any

import torch

from motionlab.models.contract import Forecaster


class NextFrameForecaster(Forecaster):
    """``step(frame, state) -> (next frame, state)`` run over the observed frames, then on
    its own output for ``future_frames`` steps."""

    space = "normalized"

    def initial_state(self, batch: int, like: torch.Tensor) -> Any:
        raise NotImplementedError

    def step(self, frame: torch.Tensor, state: Any) -> tuple[torch.Tensor, Any]:
        raise NotImplementedError

    def forward(
        self, observed: torch.Tensor, future_frames: int, targets: torch.Tensor | None = None
    ) -> torch.Tensor:
        """(B, S, C) observed -> (B, future_frames, C): the prediction after the last
        observed frame, then each step reading the one before."""
        state = self.initial_state(len(observed), observed)
        for t in range(observed.shape[1]):
            prediction, state = self.step(observed[:, t], state)
        predictions = [prediction]
        for _ in range(future_frames - 1):
            prediction, state = self.step(prediction, state)
            predictions.append(prediction)
        return torch.stack(predictions, dim=1)
