"""Forecasters that predict one frame from the next, as the prior-work models (ERD,
LSTM-3LR, S-RNN) do: they read the observed frames one at a time, each step predicting the
following frame, then continue on their own predictions.

A subclass gives ``initial_state`` and ``step``; ``forward`` is the contract's forecast.
Training (``training_loss``) is the authors': every frame of a window predicts the next,
with Gaussian noise on a random half of the input frames (the schedule of its standard
deviation is set from outside, :class:`motionlab.callbacks.InputNoiseSchedule`), the loss
summed over frames and columns and averaged over the batch, and back-propagation through
the recurrence truncated to the last ``truncate`` steps.
"""

from __future__ import annotations

from typing import Any

import torch

from motionlab.models.contract import Forecaster


class NextFrameForecaster(Forecaster):
    """``step(frame, state) -> (next frame, state)`` run over the observed frames, then on
    its own output for ``future_frames`` steps."""

    space = "normalized"
    #: std of the training input noise (normalised units); 0: none
    input_noise_std: float = 0.0
    #: probability that a (frame, sequence) input gets noise
    noise_rate: float = 0.5
    #: steps of the recurrence gradients flow back through (None: all)
    truncate: int | None = 100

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

    def noisy(self, frames: torch.Tensor) -> torch.Tensor:
        """``frames`` with N(0, input_noise_std^2) noise on each (sequence, frame) input
        chosen with probability ``noise_rate``, every column of it."""
        if self.input_noise_std <= 0:
            return frames
        chosen = torch.rand(frames.shape[:2], device=frames.device) < self.noise_rate
        noise = torch.randn_like(frames) * self.input_noise_std
        return frames + noise * chosen[..., None]

    def training_loss(self, window: torch.Tensor) -> torch.Tensor:
        """(B, T + 1, C) window: frames 0..T-1 (noisy) predict frames 1..T. The first
        ``T - truncate`` steps run without gradient through the recurrence (their state
        is carried forward detached), as truncated back-propagation does."""
        inputs, targets = self.noisy(window[:, :-1]), window[:, 1:]
        steps = inputs.shape[1]
        free = 0 if self.truncate is None else max(steps - self.truncate, 0)
        state = self.initial_state(len(window), window)
        with torch.no_grad():
            for t in range(free):
                _, state = self.step(inputs[:, t], state)
        predictions = []
        for t in range(free, steps):
            prediction, state = self.step(inputs[:, t], state)
            predictions.append(prediction)
        predicted = torch.stack(predictions, dim=1)
        return ((predicted - targets[:, free:]) ** 2).sum(dim=(1, 2)).mean()
