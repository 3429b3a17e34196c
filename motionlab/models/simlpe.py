"""siMLPe (Guo et al., WACV 2023): an all-MLP forecaster of 3D joint positions.

The architecture, as its authors' code builds it: the 50 observed frames (22 joints x xyz,
in metres inside the model) go through a full orthonormal DCT along time, a spatial
``Linear(66, 66)``, ``blocks`` residual blocks ``x + LN(TemporalFC_50->50(x))`` (the layer
norm over the 66 features at each of the 50 coefficients, with a per-feature scale and
shift; no activation anywhere), a spatial ``Linear(66, 66)``, and the inverse DCT. The first
``output_frames`` frames, plus the last observed frame, are the forecast; longer forecasts
slide the input window over the model's own output, ``output_frames`` at a time.

Two implementations compute the same numbers from the same parameters:

- ``"reference"``: the authors' layout, (batch, features, time), the layer norm written out
  elementwise over the middle axis, as their modules compute it; the plain baseline.
- ``"fast"``: the activations kept as (time, batch x features), so that each temporal FC
  is one matrix product over every window and feature at once, each layer norm runs over
  contiguous rows in PyTorch's native kernel, and only the output frames of the inverse
  DCT are computed. The block stack is one autograd function (:class:`BlockStack`) with
  its backward written out: the residual's gradient is accumulated inside the product that
  carries the gradient through the FC, and the FC bias is left out (the layer norm takes
  out any constant added to every feature of a coefficient, so the bias changes no output
  and its gradient is zero). ``benchmarks/simlpe_step.py`` measures the two.

The block stack is stored stacked (one tensor per kind of weight, ``blocks`` long), which
both implementations index; :meth:`SiMLPe.adapt_state_dict` maps the authors' released
state dict (its block stack named ``motion_transformer.transformer.N``, or the model
code's ``motion_mlp.mlps.N``) onto it.

TCL (Tang et al., NeurIPS 2023: temporal continual learning with prior compensation)
trains this same forecaster on 10 observed frames (``model=tcl_simlpe``: a DCT of 10,
passes of 10 frames). Its release wraps the forecaster as ``pred_model.`` beside what only
its training uses: a prior-compensation head (``cal_alpha.*``), the stage averages of that
factor (``al_total_mean_stage_N`` scalars), and one more output of ``motion_fc_out``
(67 x 66: the factor of each output frame). The forecast reads the first 66 outputs only,
so the adapter keeps the forecaster's weights and those 66 rows.

``stack_residual=True`` (``model=simlpe_2023``) adds the input of the block stack to its
output once more, a skip around the whole stack as the authors' code had it until
2022-07-14 (their commit eb99a29 took it out); their first released weights (2023,
``h36m_model_2023.pth``) were trained so, and forecast as printed only with it.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from typing import Any, Literal

import torch
from torch import nn
from torch.nn import functional as F

from motionlab.errors import ConfigError
from motionlab.models.contract import Forecaster
from motionlab.models.dct import dct_matrix

Impl = Literal["fast", "reference"]
IMPLS: tuple[str, ...] = ("fast", "reference")
#: Positions come in and go out in millimetres (the contract's xyz unit); the authors'
#: model and loss work in metres.
MM_PER_M = 1000.0
#: The layer norm's epsilon, as the authors' modules.
EPS = 1e-5


class SiMLPe(Forecaster):
    """siMLPe on the 22 moving joints' positions (``space = "xyz"``, mm)."""

    space = "xyz"
    eval_batch = 64  # windows per forward pass when scored: its fastest (the contract)

    def __init__(
        self,
        input_size: int,
        observed_frames: int = 50,
        output_frames: int = 10,
        blocks: int = 48,
        impl: Impl = "fast",
        stack_residual: bool = False,
        name: str = "siMLPe",
    ) -> None:
        super().__init__()
        if impl not in IMPLS:
            raise ConfigError(f"model.impl={impl}: choose one of {', '.join(IMPLS)}")
        if not 0 < output_frames <= observed_frames:
            raise ConfigError(
                f"model.output_frames={output_frames}: needs 1..{observed_frames} "
                "(the inverse DCT gives at most the observed frames)"
            )
        self.features, self.frames, self.output_frames = input_size, observed_frames, output_frames
        self.impl = impl
        self._name = name  # how results and reports call it (TCL's release: "TCL + siMLPe")
        self.stack_residual = bool(stack_residual)  # a skip around the whole block stack
        self.fc_in = nn.Linear(input_size, input_size)
        self.fc_out = nn.Linear(input_size, input_size)
        # the block stack, stacked: temporal FC weight/bias, layer-norm scale/shift
        self.temporal_weight = nn.Parameter(torch.empty(blocks, observed_frames, observed_frames))
        self.temporal_bias = nn.Parameter(torch.zeros(blocks, observed_frames))
        self.norm_scale = nn.Parameter(torch.ones(blocks, input_size))
        self.norm_shift = nn.Parameter(torch.zeros(blocks, input_size))
        # the authors' initialisation: Xavier-uniform with gain 1e-8 for the blocks' FCs and
        # the output FC (each block and the whole net start near the identity), bias zero
        for block in self.temporal_weight:
            nn.init.xavier_uniform_(block, gain=1e-8)
        nn.init.xavier_uniform_(self.fc_out.weight, gain=1e-8)
        nn.init.zeros_(self.fc_out.bias)
        self.register_buffer("dct", dct_matrix(observed_frames).float(), persistent=False)

    @property
    def name(self) -> str:
        return self._name

    @property
    def blocks(self) -> int:
        return self.temporal_weight.shape[0]

    def forward(
        self, observed: torch.Tensor, future_frames: int, targets: torch.Tensor | None = None
    ) -> torch.Tensor:
        """(B, observed_frames, 66) mm -> (B, future_frames, 66) mm, ``output_frames`` per
        pass, each pass reading the latest ``observed_frames`` frames (its own included)."""
        window = observed[:, -self.frames :] / MM_PER_M
        passes = []
        for _ in range(math.ceil(future_frames / self.output_frames)):
            predicted = self.one_pass(window)
            passes.append(predicted)
            window = torch.cat([window[:, self.output_frames :], predicted], dim=1)
        return torch.cat(passes, dim=1)[:, :future_frames] * MM_PER_M

    def one_pass(self, window: torch.Tensor) -> torch.Tensor:
        """(B, observed_frames, 66) metres -> the next ``output_frames`` frames, metres."""
        offsets = self._fast(window) if self.impl == "fast" else self._reference(window)
        return offsets + window[:, -1:]

    def _reference(self, window: torch.Tensor) -> torch.Tensor:
        """The authors' layout: (B, features, time) through the blocks."""
        coefficients = torch.matmul(self.dct, window)  # (B, T, D)
        x = stack_input = self.fc_in(coefficients).transpose(1, 2)  # (B, D, T)
        for block in range(self.blocks):
            y = F.linear(x, self.temporal_weight[block], self.temporal_bias[block])
            mean = y.mean(dim=1, keepdim=True)
            variance = ((y - mean) ** 2).mean(dim=1, keepdim=True)
            y = (y - mean) / (variance + EPS).sqrt()
            scale, shift = self.norm_scale[block][:, None], self.norm_shift[block][:, None]
            x = x + y * scale + shift
        if self.stack_residual:
            x = x + stack_input
        y = self.fc_out(x.transpose(1, 2))  # (B, T, D)
        return torch.matmul(self.dct.T, y)[:, : self.output_frames]

    def _fast(self, window: torch.Tensor) -> torch.Tensor:
        """(time, batch x features) through the blocks: one product per temporal FC."""
        batch, frames, features = window.shape
        columns = batch * features
        time_major = window.transpose(0, 1).reshape(frames, columns)
        stack_input = self.fc_in((self.dct @ time_major).view(frames, batch, features))
        stack = (self.temporal_weight, self.temporal_bias, self.norm_scale, self.norm_shift)
        # without a backward to come nothing is kept: each block's activations are freed
        if torch.is_grad_enabled() and any(t.requires_grad for t in (stack_input, *stack)):
            x = BlockStack.apply(stack_input, *stack)
        else:
            x = run_blocks(stack_input, self.temporal_weight, self.norm_scale, self.norm_shift)
        if self.stack_residual:
            x = x + stack_input
        y = self.fc_out(x).view(frames, columns)
        out = self.dct.T[: self.output_frames] @ y
        return out.view(self.output_frames, batch, features).transpose(0, 1)

    def loss(self, predicted: torch.Tensor, targets: torch.Tensor) -> torch.Tensor:
        """The authors' objective, in metres: the mean per-joint L2 distance over the output
        frames plus the same of the frame-to-frame differences (weight 1)."""
        predicted = predicted.unflatten(-1, (-1, 3)) / MM_PER_M
        targets = targets.unflatten(-1, (-1, 3)) / MM_PER_M
        position = torch.linalg.vector_norm(predicted - targets, dim=-1).mean()
        velocity = torch.linalg.vector_norm(
            predicted.diff(dim=1) - targets.diff(dim=1), dim=-1
        ).mean()
        return position + velocity

    @classmethod
    def adapt_state_dict(cls, state: Mapping[str, torch.Tensor]) -> dict[str, torch.Tensor]:
        """The authors' state dict (``motion_fc_in``, ``motion_fc_out`` and the block stack,
        ``motion_transformer.transformer.N.*``, ``motion_mlp.mlps.N.*`` or, in their code
        before 2022-07-14, ``motion_transformer.mlps.N.*``), or TCL's
        (the same below ``pred_model.``, see :func:`tcl_forecaster`), in this module's
        names; any other state dict is returned as it is."""
        state = tcl_forecaster(state)
        block_key = re.compile(
            r"^motion_(?:transformer\.transformer|transformer\.mlps|mlp\.mlps)\.(\d+)\.(.+)$"
        )
        if not any(block_key.match(k) for k in state):
            return dict(state)
        parts: dict[str, dict[int, torch.Tensor]] = {}
        adapted: dict[str, torch.Tensor] = {}
        own = {
            "fc0.fc.weight": "temporal_weight",
            "fc0.fc.bias": "temporal_bias",
            "norm0.alpha": "norm_scale",
            "norm0.beta": "norm_shift",
        }
        for key, value in state.items():
            match = block_key.match(key)
            name = own.get(match.group(2)) if match else None
            if match and name:
                # the FC weight is (T, T); the rest are vectors, the norm's stored (1, D, 1)
                vector = value if name == "temporal_weight" else value.reshape(-1)
                parts.setdefault(name, {})[int(match.group(1))] = vector
            elif key.startswith("motion_fc_"):
                adapted[key.replace("motion_fc_", "fc_", 1)] = value
            else:
                adapted[key] = value  # left for load_state_dict to name
        for name, by_index in parts.items():
            adapted[name] = torch.stack([by_index[i] for i in sorted(by_index)])
        return adapted


#: TCL's release: the forecaster's prefix, and what only its training uses.
TCL_PREFIX = "pred_model."
TCL_TRAINING_ONLY = re.compile(r"^(?:cal_alpha\..+|al_total_mean_stage_\d+)$")


def tcl_forecaster(state: Mapping[str, torch.Tensor]) -> Mapping[str, torch.Tensor]:
    """The siMLPe forecaster's own weights inside TCL's release (keys ``pred_model.*``):
    the prefix taken off, the prior-compensation head and the stage scalars dropped, and
    the output FC's extra last row (the compensation factor, which no forecast reads)
    left out. A state dict without the prefix is returned as it is."""
    if not any(key.startswith(TCL_PREFIX) for key in state):
        return state
    forecaster: dict[str, torch.Tensor] = {}
    for key, value in state.items():
        if key.startswith(TCL_PREFIX):
            forecaster[key[len(TCL_PREFIX) :]] = value
        elif not TCL_TRAINING_ONLY.match(key):
            forecaster[key] = value  # left for load_state_dict to name
    features = forecaster.get("motion_fc_in.bias")
    if features is not None:
        for name in ("motion_fc_out.weight", "motion_fc_out.bias"):
            value = forecaster.get(name)
            if value is not None and value.shape[0] == features.shape[0] + 1:
                forecaster[name] = value[:-1]
    return forecaster


def run_blocks(
    x: torch.Tensor,
    weight: torch.Tensor,
    scale: torch.Tensor,
    shift: torch.Tensor,
    kept: list[list[torch.Tensor]] | None = None,
) -> torch.Tensor:
    """The residual blocks ``x + LN(W x)`` on (time, batch, features) activations, without
    the FC bias (see :class:`BlockStack`). The FC products run in the activations' dtype
    (bf16 under autocast); the residual stream and the layer norm in the parameters'
    (fp32), as autocast itself treats a norm: a norm scale rounded to bf16 cannot take
    Adam's steps, far below bf16's resolution near 1 (``benchmarks/README.md`` has the
    shortened bf16 runs). Autocast is off inside, as its rules differ by device; the
    dtypes are set here.
    Returns the stream, in the parameters' dtype. ``kept``: four lists that receive each
    block's product input, FC output and the norm's mean and reciprocal deviation, for
    the backward."""
    frames, batch, features = x.shape
    low, stream = x.dtype, scale.dtype
    weight = weight.to(low)
    x = x.to(stream)
    with torch.autocast(x.device.type, enabled=False):
        for block in range(weight.shape[0]):
            x_low = x.to(low)
            y = torch.mm(weight[block], x_low.view(frames, -1))
            y = y.view(frames, batch, features).to(stream)
            z, mean, rstd = torch.ops.aten.native_layer_norm(
                y, [features], scale[block], shift[block], EPS
            )
            if kept is not None:
                for part, tensor in zip(kept, (x_low, y, mean, rstd), strict=True):
                    part.append(tensor)
            x = z.add_(x)
    return x


class BlockStack(torch.autograd.Function):
    """siMLPe's residual blocks ``x + LN(W x)`` on (time, batch, features) activations, with
    the backward written out so that each block costs three matrix products and the layer
    norm's two native kernels, and nothing else: the gradient of the residual is the
    ``beta = 1`` term of the product that carries the gradient through the FC.

    ``bias`` is taken for its gradient only, which is exactly zero: adding it before the
    layer norm over features would add one constant to every feature of a coefficient,
    which the norm removes. Under autocast the products run in bf16 and the rest in fp32
    (:func:`run_blocks`); gradients come back in each parameter's own dtype. Not written
    for ``torch.func`` transforms (no vmap or forward-mode rule).
    """

    @staticmethod
    def forward(
        ctx: Any,
        x: torch.Tensor,
        weight: torch.Tensor,
        bias: torch.Tensor,
        scale: torch.Tensor,
        shift: torch.Tensor,
    ) -> torch.Tensor:
        kept: list[list[torch.Tensor]] = [[], [], [], []]
        x = run_blocks(x, weight, scale, shift, kept)
        ctx.save_for_backward(weight, bias, scale, shift, *(t for part in kept for t in part))
        return x

    @staticmethod
    @torch.autograd.function.once_differentiable
    def backward(ctx: Any, grad: torch.Tensor) -> tuple[torch.Tensor, ...]:
        weight, bias, scale, shift, *saved = ctx.saved_tensors
        blocks = weight.shape[0]
        inputs, outputs, means, rstds = (saved[i * blocks : (i + 1) * blocks] for i in range(4))
        frames, batch, features = grad.shape
        low, stream = inputs[0].dtype, scale.dtype  # the products', the stream's
        # accumulated in place, block by block
        grad = grad.to(stream, memory_format=torch.contiguous_format, copy=True)
        weight_ = weight.to(low)
        want_weight, _, want_scale, want_shift = ctx.needs_input_grad[1:]
        grad_weight = torch.empty_like(weight_) if want_weight else None
        grad_scale, grad_shift = [], []
        for block in reversed(range(blocks)):
            grad_y, grad_scale_, grad_shift_ = torch.ops.aten.native_layer_norm_backward(
                grad, outputs[block], [features], means[block], rstds[block],
                scale[block], shift[block], [True, want_scale, want_shift],
            )  # fmt: skip
            grad_y = grad_y.view(frames, -1).to(low)
            if grad_weight is not None:
                torch.mm(grad_y, inputs[block].view(frames, -1).T, out=grad_weight[block])
            if low == stream:
                grad.view(frames, -1).addmm_(weight_[block].T, grad_y)
            else:
                grad.view(frames, -1).add_(torch.mm(weight_[block].T, grad_y))
            grad_scale.append(grad_scale_)
            grad_shift.append(grad_shift_)
        return (
            grad.to(low),
            None if grad_weight is None else grad_weight.to(weight.dtype),
            torch.zeros_like(bias) if ctx.needs_input_grad[2] else None,
            torch.stack(grad_scale[::-1]) if want_scale else None,  # in the stream's dtype
            torch.stack(grad_shift[::-1]) if want_shift else None,
        )
