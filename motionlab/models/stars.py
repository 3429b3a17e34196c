"""STARS' deterministic forecaster (Xu, Wang & Gui, ECCV 2022) of 3D joint positions.

The paper's predictor, an "interaction-enhanced" space-time graph network (IE-STGCN), is
what its authors release for deterministic Human3.6M forecasting, without the anchors and
noise of their diverse (sampling) model. It reads the last ``observed_frames`` (10) of the
22 moving joints' positions, in millimetres as the contract gives them and as the authors'
model works, and forecasts ``output_frames`` (25) in one pass:

- The observed frames are padded to ``observed_frames + output_frames`` frames with copies
  of the last one, and the first ``dct_coefficients`` coefficients of an orthonormal DCT
  along time are taken (all 35 in the release). The network works on (batch, channels,
  coefficients, joints) with x, y, z as the 3 input channels.
- Eight graph layers, channels 3 -> 64 -> 32 -> 64 -> 32 -> 64 -> 32 -> 64 -> 3. Each one
  mixes the coefficients of every joint by that joint's own (coefficients x coefficients)
  matrix, then the joints at every coefficient by that coefficient's own (joints x joints)
  matrix (the space-time-separable graph of STS-GCN), then applies a 3x1 convolution
  along the coefficients, a batch norm and dropout; a 1x1 convolution with a batch norm
  carries the input around it (every layer changes the channel count), and a PReLU (one
  slope) follows the sum.
- What makes it "interaction-enhanced": the six middle layers share two graphs, the
  64 -> 32 layers one and the 32 -> 64 layers the other (cross-layer sharing), and mask
  them with a prior: a joint meets only itself, its parent and child (when those move)
  and its left/right mirror joint; a coefficient meets only itself and its neighbours
  (``version="long"``; ``"short"`` leaves the coefficients unmasked). The first and last
  layers have their own unmasked graphs.
- The network's output plus its input (a residual over the whole stack) goes through the
  inverse DCT: the padded frames' reconstruction, whose last ``output_frames`` are the
  forecast.

Forecasts longer than ``output_frames`` feed the model its own output: each further pass
reads the latest ``observed_frames`` frames (predicted ones included) and adds
``output_frames`` more, as :mod:`motionlab.models.simlpe` does. The authors only ever
forecast their 25 frames (1 s, the protocol's horizon, which is one pass); longer
horizons (the visualiser's, up to 4 s) get the one extension that keeps the model's own
input distribution (real-looking poses, not a padded horizon it was never trained on),
instead of an error that would keep the model out of those tools.

Parameters: the released checkpoint (``h36_3d_10_25_2_35_long_ckpt_local``) stores 405,382
numbers, which are 228,386 distinct parameters (this module's count, and the one the
authors' training log prints), the shared graphs' four repeated copies (175,560 numbers:
their module tree holds each shared graph under every layer that uses it) and the batch
norms' statistics (1,436). Here each graph is held once (:attr:`STARS.graphs`, used by the
layers :data:`LAYER_GRAPHS` names), the masks are fixed buffers outside the state dict,
and :meth:`STARS.adapt_state_dict` maps the authors' names onto these, checking that each
shared graph's copies agree.

Training (:meth:`STARS.training_loss`) is the authors' objective: the mean per-joint
distance (mm) over the forecast frames plus half of the same over the whole
reconstruction (the observed frames too).

Shared with STS-GCN (Sofianos et al., ICCV 2021, whose code STARS builds on): the
space-time-separable graph product (:class:`SpaceTimeGraph`'s two mixings, unmasked) and
the layer around it (:class:`GraphLayer`). Specific to STARS: the DCT padding in and out
(STS-GCN works on frames and maps 10 frames to 25 with temporal convolutions), the masks,
the cross-layer sharing and the residual over the stack.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from typing import Literal

import torch
from torch import nn
from torch.nn import functional as F

from motionlab.data.skeleton import MOVING_JOINTS, PARENTS
from motionlab.errors import ConfigError
from motionlab.models.contract import Forecaster
from motionlab.models.dct import dct_matrix
from motionlab.models.space_time import separable_graph

Version = Literal["long", "short"]
VERSIONS: tuple[str, ...] = ("long", "short")
#: Channels between the layers (x, y, z in and out).
CHANNELS: tuple[int, ...] = (3, 64, 32, 64, 32, 64, 32, 64, 3)
#: The graph each layer uses: the first and last layers their own (unmasked), the 64 -> 32
#: layers graph 1 and the 32 -> 64 layers graph 2 (masked).
LAYER_GRAPHS: tuple[int, ...] = (0, 1, 2, 1, 2, 1, 2, 3)
#: The graphs the skeleton and time priors mask.
MASKED_GRAPHS: frozenset[int] = frozenset({1, 2})
#: Each left joint of the release's skeleton and its right mirror image (joint ids).
MIRRORED: tuple[tuple[int, int], ...] = (
    (6, 1), (7, 2), (8, 3), (9, 4), (10, 5),
    (16, 24), (17, 25), (18, 26), (19, 27), (20, 28), (21, 29), (22, 30), (23, 31),
)  # fmt: skip
#: Weight of the whole reconstruction's error in the authors' objective.
RECONSTRUCTION_WEIGHT = 0.5


def joint_mask(joints: Sequence[int] = MOVING_JOINTS) -> torch.Tensor:
    """(J, J) of 0/1 over ``joints`` (release ids, in the model's order): each joint with
    itself, with its parent and its mirror joint when they are among ``joints``, both
    ways."""
    index = {joint: i for i, joint in enumerate(joints)}
    mirror = dict(MIRRORED) | {right: left for left, right in MIRRORED}
    mask = torch.eye(len(joints))
    for joint, i in index.items():
        for other in (PARENTS[joint], mirror.get(joint)):
            if other in index:
                mask[i, index[other]] = mask[index[other], i] = 1.0
    return mask


def coefficient_mask(coefficients: int, version: Version) -> torch.Tensor:
    """(K, K) of 0/1: ``"long"`` joins each coefficient to itself and its neighbours,
    ``"short"`` to every coefficient."""
    if version == "short":
        return torch.ones(coefficients, coefficients)
    k = torch.arange(coefficients)
    return ((k[:, None] - k[None, :]).abs() <= 1).float()


class SpaceTimeGraph(nn.Module):
    """One space-time-separable graph (:func:`separable_graph`) over DCT coefficients: a
    (K x K) coefficient mixing per joint, then a (J x J) joint mixing per coefficient, each
    optionally masked by a fixed prior. STARS shares one between several layers."""

    def __init__(self, coefficients: int, joints: int, masks: bool, version: Version) -> None:
        super().__init__()
        # time_mix[j]: joint j's coefficients in (rows) -> out (columns); joint_mix[k]:
        # at coefficient k, joints in (rows) -> out (columns). The authors' initialisation.
        self.time_mix = nn.Parameter(torch.empty(joints, coefficients, coefficients))
        self.joint_mix = nn.Parameter(torch.empty(coefficients, joints, joints))
        nn.init.uniform_(self.time_mix, -1 / math.sqrt(coefficients), 1 / math.sqrt(coefficients))
        nn.init.uniform_(self.joint_mix, -1 / math.sqrt(joints), 1 / math.sqrt(joints))
        self.masked = masks
        if masks:
            self.register_buffer(
                "time_mask", coefficient_mask(coefficients, version), persistent=False
            )
            self.register_buffer("joint_mask", joint_mask(), persistent=False)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """(B, C, K, J) -> (B, C, K, J)."""
        time_mix, joint_mix = self.time_mix, self.joint_mix
        if self.masked:
            time_mix, joint_mix = time_mix * self.time_mask, joint_mix * self.joint_mask
        return separable_graph(x, time_mix, joint_mix)


class GraphLayer(nn.Module):
    """A graph layer's own weights, around the graph it is given: graph, 3x1 convolution
    along the coefficients, batch norm, dropout; plus a 1x1 convolution and batch norm on
    the skip path; a PReLU after the sum."""

    def __init__(self, in_channels: int, out_channels: int, dropout: float) -> None:
        super().__init__()
        self.conv = nn.Conv2d(in_channels, out_channels, kernel_size=(3, 1), padding=(1, 0))
        self.norm = nn.BatchNorm2d(out_channels)
        self.skip_conv = nn.Conv2d(in_channels, out_channels, kernel_size=1)
        self.skip_norm = nn.BatchNorm2d(out_channels)
        self.activation = nn.PReLU()
        self.dropout = dropout

    def forward(self, x: torch.Tensor, graph: SpaceTimeGraph) -> torch.Tensor:
        """(B, in, K, J) -> (B, out, K, J)."""
        skip = self.skip_norm(self.skip_conv(x))
        y = self.norm(self.conv(graph(x)))
        y = F.dropout(y, self.dropout, self.training)
        return self.activation(y + skip)


class STARS(Forecaster):
    """STARS' deterministic IE-STGCN on the 22 moving joints' positions (``space =
    "xyz"``, mm)."""

    space = "xyz"
    eval_batch = 16  # windows per forward pass when scored: its fastest (the contract)

    def __init__(
        self,
        input_size: int,
        observed_frames: int = 10,
        output_frames: int = 25,
        dct_coefficients: int = 35,
        version: Version = "long",
        dropout: float = 0.1,
    ) -> None:
        super().__init__()
        joints = len(MOVING_JOINTS)
        if input_size != 3 * joints:
            raise ConfigError(
                f"model=STARS reads the {joints} moving joints' xyz ({3 * joints} columns), "
                f"got input_size={input_size}"
            )
        if version not in VERSIONS:
            raise ConfigError(f"model.version={version}: choose one of {', '.join(VERSIONS)}")
        if not 0 < observed_frames <= 50:
            raise ConfigError(
                f"model.observed_frames={observed_frames}: needs 1..50 (the frames observed)"
            )
        if output_frames < 1:
            raise ConfigError(f"model.output_frames={output_frames}: needs at least 1")
        frames = observed_frames + output_frames
        if not 0 < dct_coefficients <= frames:
            raise ConfigError(
                f"model.dct_coefficients={dct_coefficients}: needs 1..{frames} "
                "(observed_frames + output_frames)"
            )
        self.joints, self.observed_frames, self.output_frames = (
            joints,
            observed_frames,
            output_frames,
        )
        self.coefficients, self.version = dct_coefficients, version
        self.graphs = nn.ModuleList(
            SpaceTimeGraph(dct_coefficients, joints, g in MASKED_GRAPHS, version)
            for g in range(max(LAYER_GRAPHS) + 1)
        )
        self.layers = nn.ModuleList(
            GraphLayer(c_in, c_out, dropout)
            for c_in, c_out in zip(CHANNELS[:-1], CHANNELS[1:], strict=True)
        )
        dct = dct_matrix(frames)
        self.register_buffer("dct", dct[:dct_coefficients].float(), persistent=False)
        self.register_buffer("idct", dct.T[:, :dct_coefficients].float(), persistent=False)
        # the observed frames, then the last one repeated over the output frames
        pad = [*range(observed_frames), *[observed_frames - 1] * output_frames]
        self.register_buffer("pad", torch.tensor(pad), persistent=False)

    @property
    def name(self) -> str:
        return "STARS"

    def forward(
        self, observed: torch.Tensor, future_frames: int, targets: torch.Tensor | None = None
    ) -> torch.Tensor:
        """(B, >= observed_frames, 66) mm -> (B, future_frames, 66) mm: the last
        ``observed_frames`` are read; ``output_frames`` per pass, fed back."""
        history = observed[:, -self.observed_frames :]
        passes = []
        for _ in range(math.ceil(future_frames / self.output_frames)):
            predicted = self.reconstruct(history)[:, self.observed_frames :]
            passes.append(predicted)
            history = torch.cat([history, predicted], dim=1)[:, -self.observed_frames :]
        return torch.cat(passes, dim=1)[:, :future_frames]

    def reconstruct(self, history: torch.Tensor) -> torch.Tensor:
        """(B, observed_frames, 66) -> (B, observed_frames + output_frames, 66): the
        model's whole padded sequence, observed frames included."""
        if history.shape[1] != self.observed_frames:
            raise ValueError(f"STARS reads {self.observed_frames} frames, got {history.shape[1]}")
        batch = history.shape[0]
        coefficients = torch.matmul(self.dct, history[:, self.pad])  # (B, K, 66)
        x = coefficients.view(batch, self.coefficients, self.joints, 3).permute(0, 3, 1, 2)
        residual = x
        for layer, graph in zip(self.layers, LAYER_GRAPHS, strict=True):
            x = layer(x, self.graphs[graph])
        x = (x + residual).permute(0, 2, 3, 1).reshape(batch, self.coefficients, -1)
        return torch.matmul(self.idct, x)

    def training_loss(self, window: torch.Tensor) -> torch.Tensor:
        """The authors' objective on a training window (B, 50 + future, 66) mm, whose
        future needs ``output_frames`` frames: the mean per-joint distance over the
        forecast plus half of it over the whole reconstruction."""
        start = 50 - self.observed_frames
        end = 50 + self.output_frames
        if window.shape[1] < end:
            raise ConfigError(
                f"model=STARS trains on {self.output_frames} future frames, the window "
                f"has {window.shape[1] - 50}: use horizon=1s"
            )
        truth = window[:, start:end]
        whole = self.reconstruct(truth[:, : self.observed_frames])
        forecast = whole[:, self.observed_frames :]
        return mean_joint_distance(
            forecast, truth[:, self.observed_frames :]
        ) + RECONSTRUCTION_WEIGHT * mean_joint_distance(whole, truth)

    @classmethod
    def adapt_state_dict(cls, state: Mapping[str, torch.Tensor]) -> dict[str, torch.Tensor]:
        """The authors' state dict (``st_gcnns.N.{gcn,tcn,residual,prelu}...``) in this
        module's names; each shared graph's copies must agree. Any other state dict is
        returned as it is."""
        key = re.compile(r"^st_gcnns\.(\d+)\.(.+)$")
        if not any(key.match(k) for k in state):
            return dict(state)
        own = {
            "tcn.0.": "conv.",
            "tcn.1.": "norm.",
            "residual.0.": "skip_conv.",
            "residual.1.": "skip_norm.",
            "prelu.": "activation.",
        }
        graph_names = {"gcn.T": "time_mix", "gcn.A": "joint_mix"}
        adapted: dict[str, torch.Tensor] = {}
        for name, value in state.items():
            match = key.match(name)
            if not match:
                adapted[name] = value  # left for load_state_dict to name
                continue
            layer, rest = int(match.group(1)), match.group(2)
            if rest in graph_names and layer < len(LAYER_GRAPHS):
                target = f"graphs.{LAYER_GRAPHS[layer]}.{graph_names[rest]}"
                if target in adapted and not torch.equal(adapted[target], value):
                    raise ConfigError(
                        f"{name} differs from the graph it shares with an earlier layer "
                        f"({target}): not a STARS checkpoint"
                    )
                adapted[target] = value
                continue
            prefix = next((p for p in own if rest.startswith(p)), None)
            if prefix is None:
                adapted[name] = value
            else:
                adapted[f"layers.{layer}.{own[prefix]}{rest[len(prefix) :]}"] = value
        return adapted


def mean_joint_distance(predicted: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    """The mean over frames and joints of the Euclidean distance: (..., 3J) x2 -> ()."""
    difference = (predicted - target).unflatten(-1, (-1, 3))
    return torch.linalg.vector_norm(difference, dim=-1).mean()
