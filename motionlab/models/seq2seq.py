"""The paper's model: a sequence-to-sequence GRU (Martinez et al. 2017, section 4).

An encoder GRU reads the observed frames; a decoder GRU, started from the encoder's state
and the last observed frame, emits one frame per step through a linear output layer. The
paper's switches:

- ``residual``: the output layer's result is *added* to the decoder's input frame, so
  the network models velocities (section 4.3);
- ``tied``: encoder and decoder are one GRU (the official code's default) or two;
- ``decoding``: ``"sampling"`` feeds each prediction back as the next input, gradients
  flowing through it (the sampling-based loss, section 4.1); ``"supervised"`` feeds the
  ground-truth previous frame while training (the paper's "zero noise" rows);
- the one-hot action label of supervised multi-action training is part of the frames
  (label columns appended by the data), so it is read, predicted and fed back like any
  other column, as in the official code.

The GRU is the official TF 1.x cell with its initialisation (:mod:`motionlab.models.gru`,
which also says how ``impl`` chooses between the readable and the fused implementation).
"""

from __future__ import annotations

from typing import Literal

import torch
from torch import nn

from motionlab.errors import ConfigError
from motionlab.models.contract import Forecaster
from motionlab.models.gru import GRUStack, Impl, Init

Decoding = Literal["sampling", "supervised"]

#: Output layer weights and bias are uniform in this +- range in the official code.
OUTPUT_INIT_RANGE = 0.04


class Seq2SeqGRU(Forecaster):
    """Encoder-decoder GRU on standardised exp-map frames (label columns included)."""

    space = "normalized"

    def __init__(
        self,
        input_size: int,
        hidden_size: int = 1024,
        num_layers: int = 1,
        residual: bool = True,
        tied: bool = True,
        decoding: Decoding = "sampling",
        init: Init = "tensorflow",
        impl: Impl = "auto",
    ) -> None:
        super().__init__()
        if decoding not in ("sampling", "supervised"):
            raise ConfigError(
                f"model.decoding must be 'sampling' or 'supervised', got {decoding!r}"
            )
        for key, value in (("hidden_size", hidden_size), ("num_layers", num_layers)):
            if value < 1:
                raise ConfigError(f"model.{key} must be a positive integer, got {value}")
        self.residual, self.tied, self.decoding = residual, tied, decoding
        self.decoder = GRUStack(input_size, hidden_size, num_layers, init, impl)
        self.encoder = (
            self.decoder if tied else GRUStack(input_size, hidden_size, num_layers, init, impl)
        )
        self.output = nn.Linear(hidden_size, input_size)
        if init == "tensorflow":
            nn.init.uniform_(self.output.weight, -OUTPUT_INIT_RANGE, OUTPUT_INIT_RANGE)
            nn.init.uniform_(self.output.bias, -OUTPUT_INIT_RANGE, OUTPUT_INIT_RANGE)

    @property
    def name(self) -> str:
        kind = "residual" if self.residual else "seq2seq"
        return f"{kind}_{'tied' if self.tied else 'untied'}_{self.decoding}"

    def forward(
        self,
        observed: torch.Tensor,
        future_frames: int,
        targets: torch.Tensor | None = None,
    ) -> torch.Tensor:
        """(B, S, C) observed frames -> (B, future_frames, C) predicted frames.

        The encoder reads frames 0..S-2; the decoder starts from frame S-1. Supervised
        decoding with ``targets`` given (training) reads the ground-truth previous frame
        at each step after the first; otherwise the decoder reads its own previous
        prediction, not detached.
        """
        batch, encoder_steps = len(observed), observed.shape[1] - 1
        if self.tied:  # one GRU: one pass over encoder and decoder steps together
            encoder = decoder = self.decoder.unroll(encoder_steps + future_frames, batch)
        else:
            encoder = self.encoder.unroll(encoder_steps, batch)
            decoder = self.decoder.unroll(future_frames, batch)

        states = encoder.sequence(observed[:, :-1], self.encoder.zero_states(batch, observed))

        teacher = targets if self.decoding == "supervised" and targets is not None else None
        frame = observed[:, -1]
        predictions = []
        for t in range(future_frames):
            states = decoder.step(frame, states)
            prediction = self.output(states[-1])
            if self.residual:
                prediction = prediction + frame
            predictions.append(prediction)
            frame = teacher[:, t] if teacher is not None else prediction
        return torch.stack(predictions, dim=1)
