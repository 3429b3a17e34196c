"""LSTM-3LR, the three-layer LSTM baseline of Fragkiadaki et al. (ICCV 2015), as the S-RNN
authors' code builds it for Human3.6M (Table 1's "LSTM-3LR" row):

    frame (54) -> LSTM 1000 -> LSTM 1000 -> LSTM 1000, the second and third reading
    [previous layer's output; the frame] (1054) -> [the three outputs] (3000) -> FC 54

LSTMs with peepholes (:mod:`motionlab.models.prior_work.lstm`); weights uniform in ±0.05, biases 0.
It predicts the next frame from each frame (:mod:`motionlab.models.prior_work.next_frame`).

Its authors' training regime is ``experiment=lstm3lr`` (150-frame next-frame windows of both
25 fps phases, scheduled input noise, momentum 0.99 in their form, truncated
back-propagation: ``conf/experiment/lstm3lr.yaml``); ``model=lstm3lr`` alone trains it with the
seq2seq loop's windows and optimiser.
"""

from __future__ import annotations

import torch
from torch import nn

from motionlab.models.prior_work.lstm import PeepholeLSTMCell, uniform_linear
from motionlab.models.prior_work.next_frame import NextFrameForecaster


class LSTM3LR(NextFrameForecaster):
    """Three stacked peephole LSTMs with skip inputs and a linear read-out of all three."""

    name = "lstm3lr"

    def __init__(
        self,
        input_size: int,
        hidden_size: int = 1000,
        layers: int = 3,
        state_grad_clip: float | None = 25.0,
    ) -> None:
        super().__init__()
        self.cells = nn.ModuleList(
            PeepholeLSTMCell(
                input_size if k == 0 else hidden_size + input_size, hidden_size, state_grad_clip
            )
            for k in range(layers)
        )
        self.output = uniform_linear(layers * hidden_size, input_size)

    def initial_state(self, batch: int, like: torch.Tensor):
        return [cell.zero_state(batch, like) for cell in self.cells]

    def step(self, frame: torch.Tensor, state):
        new, inputs = [], frame
        for cell, previous in zip(self.cells, state, strict=True):
            h, c = cell(inputs, previous)
            new.append((h, c))
            inputs = torch.cat([h, frame], dim=-1)
        prediction = self.output(torch.cat([h for h, _ in new], dim=-1))
        return prediction, new
