"""STS-GCN (Sofianos, Sampieri, Franco and Galasso, ICCV 2021): a space-time-separable
graph convolutional forecaster, in 3D positions and in exponential maps.

The architecture, as its authors' code builds it. A window of ``observed_frames`` frames
(10) of ``V`` "joints" with 3 coordinates is a (B, 3, T, V) tensor. The encoder is four
graph layers (channels 3 -> 64 -> 32 -> 64 -> 3 by default); each

- mixes every feature over time, joint by joint, with a learnt T x T matrix per joint
  (the time affinity), then over joints, frame by frame, with a learnt V x V matrix per
  frame (the joint affinity): the space-time adjacency factored into the two, which keeps
  full joint-joint and time-time connectivity at a fraction of the parameters of a full
  (T V) x (T V) one, and lets both be learnt rather than given by the kinematic tree;
- then mixes the channels (a 1 x 1 convolution), batch-normalises them and applies
  dropout; a 1 x 1 convolution and batch norm of the layer's input (every layer changes
  the channel count) is added, and a PReLU (one slope) follows.

The time extrapolator then reads the frames as the channels of a (T, 3, V) image: a 3 x 3
convolution takes the ``observed_frames`` frames to ``output_frames`` (batch norm, PReLU),
and ``extrapolator_layers - 1`` more 3 x 3 convolutions (each with batch norm and PReLU)
add their output to their input. What comes out are the future frames themselves, not
offsets from the last observed one. The 3D release has 57,531 learnt parameters, plus 864
batch-norm statistics: 58,395 numbers in its state dict.

Two forecasters share that network:

- :class:`STSGCN` (``space = "xyz"``): the 22 moving joints in millimetres, the unit the
  authors' model reads and writes too (their forward kinematics' offsets are in mm), in
  ``MOVING_JOINTS`` order, which is their column order.
- :class:`STSGCNAngles` (``space = "expmap"``): the release's raw 99 columns, of which it
  predicts only :data:`ANGLE_COLUMNS`, 48 columns grouped in consecutive threes as 16
  "joints" (the grouping of the authors' code, which is not the skeleton's: the triple
  (9, 12, 13) holds one column of joint 2 and two of joint 3; the released weights need
  it). Every other output column is the last observed frame's value, repeated: never the
  truth, which a forecaster does not have (the authors' test code writes the predicted
  columns into a copy of the true future instead; the columns it leaves out are constant
  but for the global translation and root rotation, which the protocol zeroes).

Both read only the last ``observed_frames`` of the 50 frames the contract gives. A model
predicts ``output_frames`` frames, as each of the authors' was trained for one length; a
longer forecast feeds the passes back (the latest ``observed_frames`` frames, its own
included, go in again), as the siMLPe port does: the model writes the very quantity it
reads, so the chain is well defined, the framework's horizons beyond one second (up to
100 frames) and its ``all`` protocol stay open to it, and the first pass, which is all a
forecast of up to ``output_frames`` frames uses, is exactly the authors' forecast. A
shorter forecast is the first frames of one pass.

Training (:meth:`STSGCN.training_loss`): the authors' objective on the last
``observed_frames + output_frames`` frames of each training window, whatever the loss
horizon: windows of exactly that length (``data.window_frames=35``) train on their windows.
:meth:`STSGCN.adapt_state_dict` maps the authors' parameter names onto this module's.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from typing import Any

import torch
from torch import nn

from motionlab.data.h36m import NUM_COLUMNS
from motionlab.errors import ConfigError
from motionlab.models.contract import Forecaster
from motionlab.models.space_time import separable_graph

#: Coordinates per "joint": xyz, or three exp-map columns.
COORDINATES = 3
#: The 48 raw exp-map columns the angle model predicts, in its order: the release's
#: varying columns less the global translation and root rotation (columns 0..5).
ANGLE_COLUMNS: tuple[int, ...] = (
    6, 7, 8, 9, 12, 13, 14, 15, 21, 22, 23, 24, 27, 28, 29, 30, 36, 37, 38, 39, 40, 41,
    42, 43, 44, 45, 46, 47, 51, 52, 53, 54, 55, 56, 57, 60, 61, 62, 75, 76, 77, 78, 79,
    80, 81, 84, 85, 86,
)  # fmt: skip


class GraphLayer(nn.Module):
    """One space-time-separable graph layer on (B, in_channels, frames, joints) features."""

    def __init__(
        self, in_channels: int, out_channels: int, frames: int, joints: int, dropout: float
    ) -> None:
        super().__init__()
        #: time_affinity[v, t, s]: how much frame t of joint v feeds frame s of joint v
        self.time_affinity = nn.Parameter(torch.empty(joints, frames, frames))
        #: joint_affinity[t, v, w]: how much joint v feeds joint w at frame t
        self.joint_affinity = nn.Parameter(torch.empty(frames, joints, joints))
        # the authors' initialisation: uniform in +-1/sqrt(n), n the matrices' row count
        bound = 1.0 / math.sqrt(frames)
        nn.init.uniform_(self.time_affinity, -bound, bound)
        bound = 1.0 / math.sqrt(joints)
        nn.init.uniform_(self.joint_affinity, -bound, bound)
        self.mix = nn.Conv2d(in_channels, out_channels, kernel_size=1)
        self.norm = nn.BatchNorm2d(out_channels)
        self.dropout = nn.Dropout(dropout)
        self.skip: nn.Module = (
            nn.Sequential(
                nn.Conv2d(in_channels, out_channels, kernel_size=1), nn.BatchNorm2d(out_channels)
            )
            if in_channels != out_channels
            else nn.Identity()
        )
        self.activation = nn.PReLU()

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        skip = self.skip(x)
        x = separable_graph(x, self.time_affinity, self.joint_affinity)
        x = self.dropout(self.norm(self.mix(x)))
        return self.activation(x + skip)


class ExtrapolatorLayer(nn.Module):
    """A 3 x 3 (``kernel``) convolution over (coordinates, joints), frames as channels,
    batch norm, dropout and PReLU; (B, in_frames, C, V) -> (B, out_frames, C, V)."""

    def __init__(self, in_frames: int, out_frames: int, kernel: int, dropout: float) -> None:
        super().__init__()
        self.conv = nn.Conv2d(in_frames, out_frames, kernel_size=kernel, padding=kernel // 2)
        self.norm = nn.BatchNorm2d(out_frames)
        self.dropout = nn.Dropout(dropout)
        self.activation = nn.PReLU()

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.activation(self.dropout(self.norm(self.conv(x))))


class STSGCN(Forecaster):
    """STS-GCN on the 22 moving joints' positions (``space = "xyz"``, mm)."""

    space = "xyz"
    eval_batch = 64  # windows per forward pass when scored: its fastest (the contract)

    def __init__(
        self,
        input_size: int,
        observed_frames: int = 10,
        output_frames: int = 25,
        hidden_channels: Sequence[int] = (64, 32, 64),
        extrapolator_layers: int = 4,
        extrapolator_kernel: int = 3,
        dropout: float = 0.1,
        extrapolator_dropout: float = 0.0,
    ) -> None:
        super().__init__()
        if input_size % COORDINATES:
            raise ConfigError(f"{type(self).__name__}: {input_size} columns are not joints x 3")
        for key, value in (("observed_frames", observed_frames), ("output_frames", output_frames)):
            if value < 1:
                raise ConfigError(f"model.{key}={value}: needs at least one frame")
        if extrapolator_layers < 1:
            raise ConfigError(f"model.extrapolator_layers={extrapolator_layers}: needs >= 1")
        if extrapolator_kernel < 1 or extrapolator_kernel % 2 == 0:
            raise ConfigError(
                f"model.extrapolator_kernel={extrapolator_kernel}: an odd size keeps the shape"
            )
        self.observed_frames, self.output_frames = observed_frames, output_frames
        self.joints = self.predicted_columns(input_size) // COORDINATES
        channels = [COORDINATES, *(int(c) for c in hidden_channels), COORDINATES]
        self.graph = nn.ModuleList(
            GraphLayer(a, b, observed_frames, self.joints, dropout)
            for a, b in zip(channels[:-1], channels[1:], strict=True)
        )
        self.extrapolator = nn.ModuleList(
            ExtrapolatorLayer(
                observed_frames if i == 0 else output_frames,
                output_frames,
                extrapolator_kernel,
                extrapolator_dropout,
            )
            for i in range(extrapolator_layers)
        )

    @property
    def name(self) -> str:
        return "STS-GCN"

    def predicted_columns(self, input_size: int) -> int:
        """How many of a frame's ``input_size`` columns the network reads and writes."""
        return input_size

    def network(self, frames: torch.Tensor) -> torch.Tensor:
        """(B, observed_frames, V x 3) -> (B, output_frames, V x 3): the authors' model."""
        batch = frames.shape[0]
        x = frames.reshape(batch, self.observed_frames, self.joints, COORDINATES)
        x = x.permute(0, 3, 1, 2)  # (B, 3, T, V)
        for layer in self.graph:
            x = layer(x)
        x = x.permute(0, 2, 1, 3)  # (B, T, 3, V): the frames become channels
        for i, layer in enumerate(self.extrapolator):
            x = layer(x) if i == 0 else layer(x) + x
        return x.permute(0, 1, 3, 2).reshape(batch, self.output_frames, -1)

    def one_pass(self, window: torch.Tensor) -> torch.Tensor:
        """(B, observed_frames, input_size) -> the next ``output_frames`` frames."""
        return self.network(window)

    def forward(
        self, observed: torch.Tensor, future_frames: int, targets: torch.Tensor | None = None
    ) -> torch.Tensor:
        """(B, >= observed_frames, input_size) -> (B, future_frames, input_size), reading the
        last ``observed_frames`` frames; passes of ``output_frames`` fed back beyond that."""
        if observed.shape[1] < self.observed_frames:
            raise ValueError(
                f"{self.name} reads {self.observed_frames} frames; got {observed.shape[1]}"
            )
        window = observed[:, -self.observed_frames :]
        passes, produced = [], 0
        while produced < future_frames:
            predicted = self.one_pass(window)
            passes.append(predicted)
            produced += self.output_frames
            if produced < future_frames:
                window = torch.cat([window, predicted], dim=1)[:, -self.observed_frames :]
        return torch.cat(passes, dim=1)[:, :future_frames]

    def loss(self, predicted: torch.Tensor, targets: torch.Tensor) -> torch.Tensor:
        """The authors' 3D objective: the mean per-joint position error (mm)."""
        difference = (predicted - targets).unflatten(-1, (-1, COORDINATES))
        return torch.linalg.vector_norm(difference, dim=-1).mean()

    def training_loss(self, window: torch.Tensor) -> torch.Tensor:
        """The loss of one pass on each training window's last ``observed_frames +
        output_frames`` frames (the authors' windows, when the data serves that length)."""
        needed = self.observed_frames + self.output_frames
        if window.shape[1] < needed:
            raise ConfigError(
                f"data.window_frames={window.shape[1]}: {self.name} trains on "
                f"{self.observed_frames} + {self.output_frames} frames"
            )
        window = window[:, -needed:]
        observed, targets = window[:, : self.observed_frames], window[:, self.observed_frames :]
        return self.loss(self.one_pass(observed), targets)

    @classmethod
    def adapt_state_dict(cls, state: Mapping[str, torch.Tensor]) -> dict[str, torch.Tensor]:
        """The authors' state dict (``st_gcnns.N.*``, ``txcnns.N.block.*``, ``prelus.N``) in
        this module's names; any other state dict is returned as it is."""
        renames = [
            (r"^st_gcnns\.(\d+)\.gcn\.A$", r"graph.\1.joint_affinity"),
            (r"^st_gcnns\.(\d+)\.gcn\.T$", r"graph.\1.time_affinity"),
            (r"^st_gcnns\.(\d+)\.tcn\.0\.", r"graph.\1.mix."),
            (r"^st_gcnns\.(\d+)\.tcn\.1\.", r"graph.\1.norm."),
            (r"^st_gcnns\.(\d+)\.residual\.", r"graph.\1.skip."),
            (r"^st_gcnns\.(\d+)\.prelu\.", r"graph.\1.activation."),
            (r"^txcnns\.(\d+)\.block\.0\.", r"extrapolator.\1.conv."),
            (r"^txcnns\.(\d+)\.block\.1\.", r"extrapolator.\1.norm."),
            (r"^prelus\.(\d+)\.", r"extrapolator.\1.activation."),
        ]
        if not any(k.startswith(("st_gcnns.", "txcnns.")) for k in state):
            return dict(state)
        adapted = {}
        for key, value in state.items():
            for pattern, replacement in renames:
                key, done = re.subn(pattern, replacement, key)
                if done:
                    break
            adapted[key] = value  # an unknown name is left for load_state_dict to report
        return adapted


class STSGCNAngles(STSGCN):
    """STS-GCN on exponential maps (``space = "expmap"``): the 48 :data:`ANGLE_COLUMNS`
    predicted, every other column held at the last observed frame's value."""

    space = "expmap"

    def __init__(self, input_size: int, **options: Any) -> None:
        """``options``: :class:`STSGCN`'s, with its defaults."""
        if input_size != NUM_COLUMNS:
            raise ConfigError(
                f"{type(self).__name__} reads the release's {NUM_COLUMNS} exp-map columns, "
                f"not {input_size}"
            )
        super().__init__(input_size, **options)
        self.register_buffer("columns", torch.tensor(ANGLE_COLUMNS), persistent=False)

    @property
    def name(self) -> str:
        return "STS-GCN (angles)"

    def predicted_columns(self, input_size: int) -> int:
        return len(ANGLE_COLUMNS)

    def one_pass(self, window: torch.Tensor) -> torch.Tensor:
        """(B, observed_frames, 99) -> (B, output_frames, 99): the 48 columns predicted,
        the others the last observed frame's."""
        predicted = self.network(window[..., self.columns])
        frames = window[:, -1:].repeat(1, self.output_frames, 1)
        return frames.index_copy(-1, self.columns, predicted.to(frames.dtype))

    def loss(self, predicted: torch.Tensor, targets: torch.Tensor) -> torch.Tensor:
        """The authors' angle objective: the absolute error summed over the 48 predicted
        columns, averaged over windows and frames."""
        difference = predicted[..., self.columns] - targets[..., self.columns]
        return difference.abs().sum(dim=-1).mean()
