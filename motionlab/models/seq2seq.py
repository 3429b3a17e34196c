"""The paper's sequence-to-sequence GRU (Martinez et al. 2017, section 4).

An encoder GRU reads the observed frames; a decoder GRU, started from the encoder's state
and the last observed frame, emits one frame per step through a linear layer. Options:
a residual connection (the network then models velocities), tied or untied encoder and
decoder weights, and sampling-based (feed back own predictions, gradients flowing through
them) or supervised (feed ground truth) decoding.

The cell is the TensorFlow 1.x GRU the official code used: the reset gate multiplies the
state *before* the candidate's matrix product, and gates use one Glorot-uniform kernel
over the concatenated [input; state]. Its initialisation decides which numbers come out
(DESIGN.md 1.7), so it is the default; ``init="pytorch"`` gives PyTorch's defaults.
"""

from __future__ import annotations

import math
from typing import Literal

import torch
from torch import nn
from torch.autograd import Function

from motionlab.errors import ConfigError
from motionlab.models.deferred import DeferredWeight, deferred_linear
from motionlab.models.gru_step import tf_gru_sequence, tf_gru_step

Init = Literal["tensorflow", "pytorch"]
Decoding = Literal["sampling", "supervised"]

#: Output layer weights and bias are uniform in this +- range in the official code.
OUTPUT_INIT_RANGE = 0.04


class TFGRUCell(nn.Module):
    """GRU cell in the TensorFlow formulation: h' = u*h + (1-u)*tanh(W[x; r*h] + b).

    The TF kernels are stored split into their input and state rows, so the input part of
    many steps can be computed in one matrix product (see :meth:`project_inputs`). The
    state parts are stored transposed, (out, in) as in ``nn.Linear``, so that the step's
    forward products are ``W @ x`` with the weight as it is stored
    (:mod:`motionlab.models.deferred` says why).
    """

    def __init__(self, input_size: int, hidden_size: int, init: Init = "tensorflow") -> None:
        super().__init__()
        self.input_size, self.hidden_size = input_size, hidden_size
        # [reset | update | candidate] columns for the input rows
        self.input_kernel = nn.Parameter(torch.empty(input_size, 3 * hidden_size))
        # [reset | update] and candidate rows for the state columns, (out, in)
        self.gate_state_weight = nn.Parameter(torch.empty(2 * hidden_size, hidden_size))
        self.candidate_state_weight = nn.Parameter(torch.empty(hidden_size, hidden_size))
        self.bias = nn.Parameter(torch.empty(3 * hidden_size))
        self.reset_parameters(init)
        self._register_load_state_dict_pre_hook(_upgrade_state_kernels)

    @torch.no_grad()
    def reset_parameters(self, init: Init = "tensorflow") -> None:
        h = self.hidden_size
        if init == "tensorflow":
            # Glorot-uniform over the full [in + H, 2H] gate and [in + H, H] candidate kernels
            fan_in = self.input_size + h
            gate_bound = math.sqrt(6.0 / (fan_in + 2 * h))
            candidate_bound = math.sqrt(6.0 / (fan_in + h))
            # drawn in the TF (in, out) layout, so a seed gives the same weights as before
            # the state parts were stored transposed
            self.input_kernel[:, : 2 * h].uniform_(-gate_bound, gate_bound)
            self.gate_state_weight.copy_(torch.empty(h, 2 * h).uniform_(-gate_bound, gate_bound).T)
            self.input_kernel[:, 2 * h :].uniform_(-candidate_bound, candidate_bound)
            self.candidate_state_weight.copy_(
                torch.empty(h, h).uniform_(-candidate_bound, candidate_bound).T
            )
            self.bias[: 2 * h].fill_(1.0)
            self.bias[2 * h :].zero_()
        elif init == "pytorch":
            bound = 1.0 / math.sqrt(h)
            for p in self.parameters():
                p.uniform_(-bound, bound)
        else:
            raise ConfigError(f"model.init must be 'tensorflow' or 'pytorch', got {init!r}")

    def project_inputs(self, inputs: torch.Tensor) -> torch.Tensor:
        """Feature-major (in, B) -> (3H, B), or (in, T, B) -> (3H, T, B): the input part
        of every gate, biases included, for all steps in one product."""
        columns = inputs.reshape(self.input_size, -1)
        projected = _KernelTimesColumns.apply(columns, self.input_kernel, self.bias)
        return projected.view(3 * self.hidden_size, *inputs.shape[1:])

    def step(
        self,
        projected: torch.Tensor,
        state: torch.Tensor,
        products: CellProducts | None = None,
    ) -> torch.Tensor:
        """One step from pre-projected inputs (3H, B) and the state (B, H)."""
        products = products or CellProducts(self, uses=1)
        return tf_gru_step(projected, state, products.gates, products.candidate)

    def forward(self, inputs: torch.Tensor, state: torch.Tensor) -> torch.Tensor:
        """(B, in) inputs and (B, H) state -> the next state (B, H)."""
        return self.step(self.project_inputs(inputs.T), state)


class _KernelTimesColumns(Function):
    """``kernel.T @ x + bias`` for an (in, out) kernel and (in, N) columns. Autograd's
    own backward of that product builds the kernel's gradient as (out, in) from a
    transposed copy of the (out, N) output gradient; here it is ``x @ d.T``, in the
    kernel's own layout."""

    @staticmethod
    def forward(ctx, x: torch.Tensor, kernel: torch.Tensor, bias: torch.Tensor) -> torch.Tensor:  # type: ignore[override]
        ctx.save_for_backward(x, kernel)
        return torch.addmm(bias[:, None], kernel.T, x)

    @staticmethod
    def backward(ctx, d_out: torch.Tensor):  # type: ignore[override]
        x, kernel = ctx.saved_tensors
        d_x = kernel @ d_out if ctx.needs_input_grad[0] else None
        d_kernel = x @ d_out.T if ctx.needs_input_grad[1] else None
        d_bias = d_out.sum(1) if ctx.needs_input_grad[2] else None
        return d_x, d_kernel, d_bias


def _upgrade_state_kernels(state_dict: dict, prefix: str, *_args) -> None:
    """Checkpoints written before the state kernels were stored (out, in) still load."""
    for old, new in (
        ("gate_state_kernel", "gate_state_weight"),
        ("candidate_state_kernel", "candidate_state_weight"),
    ):
        if prefix + old in state_dict:
            state_dict[prefix + new] = state_dict.pop(prefix + old).T.contiguous()


class CellProducts:
    """A cell's products over the ``uses`` steps of one sequence, weight gradients
    deferred: the two state products and, for steps whose inputs arrive one at a time
    (the decoder's), the input projection, which stays fp32 under autocast."""

    def __init__(self, cell: TFGRUCell, uses: int) -> None:
        self.gates = DeferredWeight(cell.gate_state_weight, uses)
        self.candidate = DeferredWeight(cell.candidate_state_weight, uses)
        self.inputs = DeferredWeight(cell.input_kernel.T, uses, autocast=False)


class StackedGRU(nn.Module):
    """``num_layers`` TF-style GRU cells, each reading the state of the one below."""

    def __init__(self, input_size: int, hidden_size: int, num_layers: int, init: Init) -> None:
        super().__init__()
        self.cells = nn.ModuleList(
            TFGRUCell(input_size if i == 0 else hidden_size, hidden_size, init)
            for i in range(num_layers)
        )

    def products(self, steps: int) -> list[CellProducts]:
        """State products for ``steps`` steps of one sequence; share them between all steps
        of a forward pass (more steps than announced still work, at the cost of a copy)."""
        return [CellProducts(cell, steps) for cell in self.cells]

    def run(
        self, inputs: torch.Tensor, states: list[torch.Tensor], products: list[CellProducts]
    ) -> list[torch.Tensor]:
        """Consume a (B, T, in) sequence, one layer at a time: each layer's inputs are
        projected in one product and its steps run as one node
        (:func:`~motionlab.models.gru_step.tf_gru_sequence`)."""
        layer_inputs = inputs.permute(2, 1, 0)  # feature-major (in, T, B)
        finals = []
        for cell, state, product in zip(self.cells, states, products, strict=True):
            # in the state's precision even under autocast (a small product; a bf16
            # result would only be cast back)
            with torch.autocast(inputs.device.type, enabled=False):
                projected = cell.project_inputs(layer_inputs.to(state))
            outputs, final = tf_gru_sequence(projected, state, product.gates, product.candidate)
            finals.append(final)
            layer_inputs = outputs.transpose(0, 1)  # (H, T, B) for the layer above
        return finals

    def forward(
        self, inputs: torch.Tensor, states: list[torch.Tensor], products: list[CellProducts]
    ) -> list[torch.Tensor]:
        """One step for (B, in) inputs."""
        new: list[torch.Tensor] = []
        for cell, state, product in zip(self.cells, states, products, strict=True):
            below = inputs if not new else new[-1]
            # fp32 even under autocast, as in :meth:`run`
            projected = deferred_linear(below.T.to(state), product.inputs, cell.bias)
            new.append(cell.step(projected, state, product))
        return new


class Seq2SeqGRU(nn.Module):
    """Encoder-decoder GRU forecasting standardised frames (label columns included)."""

    #: reads and writes standardised exp-map frames (see ``motionlab.evaluation.runner``)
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
    ) -> None:
        super().__init__()
        if decoding not in ("sampling", "supervised"):
            raise ConfigError(
                f"model.decoding must be 'sampling' or 'supervised', got {decoding!r}"
            )
        self.input_size, self.hidden_size, self.num_layers = input_size, hidden_size, num_layers
        self.residual, self.tied, self.decoding = residual, tied, decoding
        self.decoder = StackedGRU(input_size, hidden_size, num_layers, init)
        self.encoder = (
            self.decoder if tied else StackedGRU(input_size, hidden_size, num_layers, init)
        )
        self.output = nn.Linear(hidden_size, input_size)
        if init == "tensorflow":
            nn.init.uniform_(self.output.weight, -OUTPUT_INIT_RANGE, OUTPUT_INIT_RANGE)
            nn.init.uniform_(self.output.bias, -OUTPUT_INIT_RANGE, OUTPUT_INIT_RANGE)

    @property
    def name(self) -> str:
        return "residual" if self.residual else "seq2seq"

    def initial_states(self, batch: int, like: torch.Tensor) -> list[torch.Tensor]:
        return [like.new_zeros(batch, self.hidden_size) for _ in range(self.num_layers)]

    def forward(
        self,
        observed: torch.Tensor,
        future_frames: int,
        targets: torch.Tensor | None = None,
    ) -> torch.Tensor:
        """(B, S, C) observed frames -> (B, future_frames, C) predicted frames.

        The encoder reads frames 0..S-2; the decoder starts from frame S-1. With
        ``decoding="supervised"`` and ``targets`` given (training), each decoder step
        after the first reads the ground-truth previous frame; otherwise it reads its own
        previous prediction, without detaching it.
        """
        encoder_steps = observed.shape[1] - 1
        if self.tied:
            decoder_products = encoder_products = self.decoder.products(
                encoder_steps + future_frames
            )
        else:
            encoder_products = self.encoder.products(encoder_steps)
            decoder_products = self.decoder.products(future_frames)
        states = self.encoder.run(
            observed[:, :-1], self.initial_states(len(observed), observed), encoder_products
        )
        teacher = targets if self.decoding == "supervised" and targets is not None else None
        frame = observed[:, -1]
        outputs = []
        # nn.Linear's numbers (autocast included), its weight gradient deferred
        output = DeferredWeight(self.output.weight, future_frames)
        for t in range(future_frames):
            states = self.decoder(frame, states, decoder_products)
            prediction = deferred_linear(states[-1].T, output, self.output.bias).T
            if self.residual:
                prediction = prediction + frame
            outputs.append(prediction)
            frame = teacher[:, t] if teacher is not None else prediction
        return torch.stack(outputs, dim=1)
