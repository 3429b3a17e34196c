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

Training in bf16 on a CPU, the gate products of one sequence go through
:class:`motionlab.models.fused.deferred.DeferredWeight` (``over_sequence``): the weights
cast once, and each weight's gradient one product over all steps instead of a full-size
bf16 outer product per step, cast to fp32 and added, which was most of a bf16 iteration
(``benchmarks/prior_models.py``). In fp32, and on a GPU, the plain products are as fast.

``frozen`` (set by truncated back-propagation, :mod:`motionlab.models.prior_work.next_frame`) runs a
step without gradient: its output is a constant to the layers above, as the steps before
the truncation window were in the authors' Theano code.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from typing import TYPE_CHECKING

import torch
from torch import nn

if TYPE_CHECKING:  # imported when used: the fused code loads only where it runs
    from motionlab.models.fused.deferred import DeferredWeight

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
        self._deferred: DeferredWeight | None = None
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
        if self._deferred is not None:  # (in + H, B) feature-major through one product
            from motionlab.models.fused.deferred import deferred_linear

            both = torch.cat([x, h], dim=-1).to(self._deferred.dtype)
            pre = deferred_linear(both.T, self._deferred, self.bias).T
        else:
            pre = x @ self.input_weight.T + h @ self.state_weight.T + self.bias
        i, f, g, o = pre.chunk(4, dim=-1)
        i = torch.sigmoid(i + self.peephole[0] * c)
        f = torch.sigmoid(f + self.peephole[1] * c)
        c = f * c + i * torch.tanh(g)
        o = torch.sigmoid(o + self.peephole[2] * c)
        return o * torch.tanh(c), c


def wants_deferred_weights(like: torch.Tensor) -> bool:
    """Whether the gate products should defer their weight gradients: training in bf16
    on a CPU."""
    device = like.device.type
    return (
        device == "cpu"
        and torch.is_grad_enabled()
        and torch.is_autocast_enabled(device)
        and torch.get_autocast_dtype(device) == torch.bfloat16
    )


@contextmanager
def over_sequence(cells: list[PeepholeLSTMCell], steps: int, like: torch.Tensor) -> Iterator[None]:
    """Inside the block each cell runs its gate products through one deferred weight
    (``[input_weight, state_weight]``, used at ``steps`` steps), when
    :func:`wants_deferred_weights`; otherwise the plain products."""
    if not wants_deferred_weights(like):
        yield
        return
    from motionlab.models.fused.deferred import DeferredWeight

    for cell in cells:
        weight = torch.cat([cell.input_weight, cell.state_weight], dim=1)
        cell._deferred = DeferredWeight(weight, steps)
    try:
        yield
    finally:
        for cell in cells:
            cell._deferred = None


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
