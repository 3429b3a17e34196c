"""Forecasters that predict the next frame from each frame, as the prior-work models (ERD,
LSTM-3LR, S-RNN) do: they read the observed frames one at a time, each step predicting the
following frame, then continue on their own predictions.

A subclass gives ``initial_state`` and ``step``; ``forward`` is the contract's forecast.
Training (``training_loss``) is the authors': every frame of a window predicts the next,
with Gaussian noise on a random half of the input frames (the schedule of its standard
deviation is set from outside, :class:`motionlab.training.callbacks.InputNoiseSchedule`), the loss
summed over frames and columns and averaged over the batch.

Truncated back-propagation follows Theano's ``truncate_gradient``, which the authors'
LSTMs were built with: the loss counts every step, but gradients pass through the
recurrent layers only in the last ``truncate`` steps and flow back no further. In the
steps before, each LSTM runs without gradient, so its output is a constant to the layers
above (which still learn from those steps' errors) and nothing reaches the layers below
through it.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

import torch

from motionlab.models.contract import Forecaster
from motionlab.models.prior_work.lstm import PeepholeLSTMCell, over_sequence


class NextFrameForecaster(Forecaster):
    """``step(frame, state) -> (next frame, state)`` run over the observed frames, then on
    its own output for ``future_frames`` steps."""

    space = "normalized"
    #: std of the training input noise (normalised units); 0: none
    input_noise_std: float = 0.0
    #: probability that a (frame, sequence) input gets noise
    noise_rate: float = 0.5
    #: the generator the noise is drawn from (None: torch's global one)
    noise_generator: torch.Generator | None = None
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
        draw = {"device": frames.device, "generator": self.noise_generator}
        chosen = torch.rand(frames.shape[:2], **draw) < self.noise_rate
        noise = torch.randn(frames.shape, dtype=frames.dtype, **draw) * self.input_noise_std
        return frames + noise * chosen[..., None]

    def training_loss(self, window: torch.Tensor) -> torch.Tensor:
        """(B, T + 1, C) window: frames 0..T-1 (noisy) predict frames 1..T."""
        return self.next_frame_loss(self.noisy(window[:, :-1]), window[:, 1:])

    def next_frame_loss(self, inputs: torch.Tensor, targets: torch.Tensor) -> torch.Tensor:
        """Squared error of the next-frame predictions from ``inputs`` (B, T, C), summed
        over frames and columns, averaged over the batch."""
        return squared_error(self.teacher_forced(inputs), targets)

    def teacher_forced(self, inputs: torch.Tensor) -> torch.Tensor:
        """(B, T, C) inputs -> (B, T, C) predictions, each step reading its input frame;
        the recurrent layers frozen in the steps before the last ``truncate``."""
        return torch.stack(self.unroll(inputs, self.step), dim=1)

    def unroll(self, inputs: torch.Tensor, step: Callable[[torch.Tensor, Any], Any]) -> list:
        """What ``step(frame, state) -> (output, state)`` gives at each input frame,
        truncated as ``teacher_forced``."""
        steps = inputs.shape[1]
        frozen = 0 if self.truncate is None else max(steps - self.truncate, 0)
        state = self.initial_state(len(inputs), inputs)
        outputs = []
        with over_sequence(self.deferrable_cells(), steps, inputs):
            for first, last, freeze in ((0, frozen, True), (frozen, steps, False)):
                with self.recurrence_frozen(freeze):
                    for t in range(first, last):
                        output, state = step(inputs[:, t], state)
                        outputs.append(output)
        return outputs

    def lstm_cells(self) -> list[PeepholeLSTMCell]:
        return [m for m in self.modules() if isinstance(m, PeepholeLSTMCell)]

    def deferrable_cells(self) -> list[PeepholeLSTMCell]:
        """The cells whose weight gradients may be deferred over a sequence
        (:func:`motionlab.models.prior_work.lstm.over_sequence`): those run once per step at one
        batch size."""
        return self.lstm_cells()

    @contextmanager
    def recurrence_frozen(self, frozen: bool = True) -> Iterator[None]:
        """Every LSTM of the model run without gradient inside the block (when
        ``frozen``)."""
        cells = self.lstm_cells() if frozen else []
        for cell in cells:
            cell.frozen = True
        try:
            yield
        finally:
            for cell in cells:
                cell.frozen = False


def squared_error(predicted: torch.Tensor, targets: torch.Tensor) -> torch.Tensor:
    """Their loss: summed over frames and columns, averaged over the batch."""
    return ((predicted - targets) ** 2).sum(dim=(1, 2)).mean()
