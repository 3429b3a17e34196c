"""ERD, the encoder-recurrent-decoder of Fragkiadaki et al. (ICCV 2015), as the S-RNN
authors' code builds it for Human3.6M (Table 1's "ERD" row):

    frame (54) -> FC 500, ReLU -> FC 500 (linear)                    encoder
    -> LSTM 1000 -> LSTM 1000 reading [LSTM 1 output; encoder output] (1500)
    -> [both LSTMs' outputs] (2000) -> FC 500, ReLU -> FC 100, ReLU -> FC 54 (linear)

LSTMs with peepholes (:mod:`motionlab.models.prior_work.lstm`); all weights uniform in ±0.05,
biases 0. It predicts the next frame from each frame
(:mod:`motionlab.models.prior_work.next_frame`).

Its authors' training regime is ``experiment=erd`` (150-frame next-frame windows of both
25 fps phases, scheduled input noise, momentum 0.99 in their form, truncated
back-propagation: ``conf/experiment/erd.yaml``); ``model=erd`` alone trains it with the
seq2seq loop's windows and optimiser.
"""

from __future__ import annotations

import torch
from torch import nn

from motionlab.models.prior_work.lstm import PeepholeLSTMCell, uniform_linear
from motionlab.models.prior_work.next_frame import NextFrameForecaster


class ERD(NextFrameForecaster):
    """Encoder, two peephole LSTMs, decoder; sizes default to the authors'."""

    def __init__(
        self,
        input_size: int,
        encoder_size: int = 500,
        hidden_size: int = 1000,
        decoder_sizes: tuple[int, int] = (500, 100),
        state_grad_clip: float | None = 25.0,
    ) -> None:
        super().__init__()
        self.encoder = nn.Sequential(
            uniform_linear(input_size, encoder_size),
            nn.ReLU(),
            uniform_linear(encoder_size, encoder_size),
        )
        self.lstm1 = PeepholeLSTMCell(encoder_size, hidden_size, state_grad_clip)
        self.lstm2 = PeepholeLSTMCell(hidden_size + encoder_size, hidden_size, state_grad_clip)
        first, second = decoder_sizes
        self.decoder = nn.Sequential(
            uniform_linear(2 * hidden_size, first),
            nn.ReLU(),
            uniform_linear(first, second),
            nn.ReLU(),
            uniform_linear(second, input_size),
        )

    name = "erd"

    def initial_state(self, batch: int, like: torch.Tensor):
        return self.lstm1.zero_state(batch, like), self.lstm2.zero_state(batch, like)

    def step(self, frame: torch.Tensor, state):
        first, second = state
        encoded = self.encoder(frame)
        first = self.lstm1(encoded, first)
        second = self.lstm2(torch.cat([first[0], encoded], dim=-1), second)
        prediction = self.decoder(torch.cat([first[0], second[0]], dim=-1))
        return prediction, (first, second)
