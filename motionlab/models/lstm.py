"""The LSTM of the prior-work models (ERD, LSTM-3LR, S-RNN): diagonal peephole connections.

The S-RNN authors' code (which trains all three) uses LSTMs whose input, forget and output
gates also read the cell state through a per-unit weight (a "peephole"); PyTorch's fused
``nn.LSTM`` has none, so the cell is written here:

    i = sigmoid(W_i x + U_i h + p_i * c + b_i)
    f = sigmoid(W_f x + U_f h + p_f * c + b_f)
    g = tanh(W_g x + U_g h + b_g)
    c' = f * c + i * g
    o = sigmoid(W_o x + U_o h + p_o * c' + b_o)
    h' = o * tanh(c')

Initialisation as theirs: every weight uniform in [-0.05, 0.05], biases 0 (the forget
gate's too). ``state_grad_clip`` clips, elementwise, the gradient flowing back into the
previous hidden and cell state, as their training did (to [-25, 25]).

``frozen`` (set by truncated back-propagation, :mod:`motionlab.models.next_frame`) runs a
step without gradient: its output is a constant to the layers above, as the steps before
the truncation window were in the authors' Theano code.
"""

from __future__ import annotations

import torch
from torch import nn

#: Their initialisation range for every weight.
INIT_RANGE = 0.05


class PeepholeLSTMCell(nn.Module):
    """One step of a peephole LSTM: (B, in) input, (h, c) each (B, H) -> new (h, c)."""

    def __init__(
        self, input_size: int, hidden_size: int, state_grad_clip: float | None = None
    ) -> None:
        super().__init__()
        self.input_size, self.hidden_size = input_size, hidden_size
        self.state_grad_clip = state_grad_clip
        #: run without gradient (the steps before the truncation window)
        self.frozen = False
        self.input_weight = nn.Parameter(torch.empty(4 * hidden_size, input_size))  # i f g o
        self.state_weight = nn.Parameter(torch.empty(4 * hidden_size, hidden_size))
        self.peephole = nn.Parameter(torch.empty(3, hidden_size))  # i, f (from c), o (from c')
        self.bias = nn.Parameter(torch.zeros(4 * hidden_size))
        self.reset_parameters()

    @torch.no_grad()
    def reset_parameters(self) -> None:
        for weight in (self.input_weight, self.state_weight, self.peephole):
            weight.uniform_(-INIT_RANGE, INIT_RANGE)
        self.bias.zero_()

    def zero_state(self, batch: int, like: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        zeros = like.new_zeros(batch, self.hidden_size)
        return zeros, zeros.clone()

    def forward(
        self, x: torch.Tensor, state: tuple[torch.Tensor, torch.Tensor]
    ) -> tuple[torch.Tensor, torch.Tensor]:
        if self.frozen and torch.is_grad_enabled():
            with torch.no_grad():
                return self(x, state)
        h, c = state
        if self.state_grad_clip is not None and torch.is_grad_enabled():
            limit = self.state_grad_clip
            h = _clip_gradient(h, limit)
            c = _clip_gradient(c, limit)
        pre = x @ self.input_weight.T + h @ self.state_weight.T + self.bias
        i, f, g, o = pre.chunk(4, dim=-1)
        i = torch.sigmoid(i + self.peephole[0] * c)
        f = torch.sigmoid(f + self.peephole[1] * c)
        c = f * c + i * torch.tanh(g)
        o = torch.sigmoid(o + self.peephole[2] * c)
        return o * torch.tanh(c), c


def uniform_linear(inputs: int, outputs: int) -> nn.Linear:
    """A linear layer initialised as the prior-work code's: weights uniform in ±0.05,
    bias 0."""
    layer = nn.Linear(inputs, outputs)
    nn.init.uniform_(layer.weight, -INIT_RANGE, INIT_RANGE)
    nn.init.zeros_(layer.bias)
    return layer


def _clip_gradient(tensor: torch.Tensor, limit: float) -> torch.Tensor:
    """``tensor`` unchanged forward; its gradient clipped to [-limit, limit] backward."""
    if not tensor.requires_grad:
        return tensor
    tensor = tensor.view_as(tensor)
    tensor.register_hook(lambda grad: grad.clamp(-limit, limit))
    return tensor
