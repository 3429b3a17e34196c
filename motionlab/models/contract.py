"""The forecaster contract: the one thing training, evaluation and the report rely on.

Any ``torch.nn.Module`` that follows it trains with ``python -m motionlab.train
model._target_=your.module.Class``, is scored by the protocol and lands in the report
beside the paper's rows. Subclassing :class:`Forecaster` is optional: the framework reads
the attributes below with these defaults, so a plain ``nn.Module`` (or a factory function
returning one) works too.

Constructor
    Called with the model config's keys as keyword arguments plus ``input_size``: the
    number of columns of a frame in the model's ``space`` (below). A constructor with a
    ``raw_columns`` parameter also gets, for each of its input columns that carries pose,
    the index of the release's raw column it holds (the normalised space drops the
    constant columns, so a model that treats body parts apart needs this map; label
    columns come after these). Everything else comes from the model's own config keys.

``forward(observed, future_frames, targets=None) -> predicted``
    ``observed`` (B, 50, input_size): 2 s of frames at 25 fps, in the model's space.
    ``future_frames``: how many frames to predict (10 for the 400 ms loss, 25 for 1 s
    in training; 25 in evaluation). ``targets`` (B, future_frames, input_size): the true
    future, given in training only (teacher forcing may use it; evaluation never gives
    it). Returns (B, future_frames, input_size) in the same space.

``space`` (class attribute; default ``"normalized"``)
    Which frames the model reads and writes. The framework converts, in training and in
    evaluation alike:

    - ``"normalized"``: exp-map columns standardised with the training set's mean and
      std, constant columns (std < 1e-4) dropped, then the one-hot action label when the
      data has one (``data.one_hot``). Outputs include the label columns: they are
      counted in the loss, as in the paper's code, and ignored by the evaluation.
    - ``"expmap"``: the release's raw 99 columns (global translation, then 32 joints'
      exponential maps), no label.
    - ``"euler"``: the same 99 columns as Euler angles (the protocol's metric space),
      no label.
    - ``"xyz"``: 3D positions in millimetres of the 22 joints that move once global
      motion is removed (``motionlab.data.skeleton.MOVING_JOINTS``, in that order, x y z
      each: 66 columns), by forward kinematics of the release's skeleton with the global
      translation and root rotation zeroed, as later work (siMLPe, HisRepItself, ...)
      computes them. An xyz model is scored by the position errors (MPJPE) only: the
      Euler-angle error needs angles it does not give.

``trainable`` (default: whether the model has parameters that require gradients)
    ``False`` means nothing to learn: ``motionlab.train`` evaluates it straight away.

``name`` (default: the class name)
    How results files and the report's model column call it.

``loss(predicted, targets)`` (optional; default: mean squared error over every column
and frame, in the model's space)
    Training minimises it.

``training_loss(window)`` (optional)
    A model with its own training objective gets each whole training window, (B, frames,
    input_size) in its space, and returns the loss to minimise, instead of the
    forecast-the-last-frames loss above (the next-frame prior-work models use it).

``eval_batch`` (default: :data:`EVAL_BATCH`, 2048)
    How many windows one forward pass takes when the model is scored. Large batches suit
    the paper's GRU (its products grow with the batch); a model with large activations
    per window, convolutions over frames and joints, runs fastest in batches small
    enough to stay in the CPU's caches (STS-GCN and siMLPe take 64, STARS 16: 1.6 to 3.2
    times as fast as 1024 windows a pass on a CPU, ``benchmarks/eval_batch.py``). Only the speed
    depends on it: in eval mode each window is forecast on its own, so the forecasts
    agree to float rounding whatever the batch.

``weights`` (an optional config key: ``model.weights=path``)
    Weights trained elsewhere, loaded once the model is built
    (:mod:`motionlab.models.weights`: weights only, no pickled code); a model whose
    parameter names differ from the file's defines ``adapt_state_dict(state)`` to map them.

Checkpoints hold the model's config (``_target_`` and its keys) and the state dict,
together with the data's standardised width (from which ``input_size`` follows), the
normalisation statistics, actions and label setting; a checkpoint of a model defined
outside motionlab loads wherever its module is importable.

This module is the contract only, free of Hydra: the model a config names is built by
:func:`motionlab.training.forecaster_config.build_forecaster`.
"""

from __future__ import annotations

from typing import Any, ClassVar, Literal

import torch
from torch import nn
from torch.nn import functional as F

from motionlab.data.h36m import NUM_COLUMNS
from motionlab.data.skeleton import MOVING_JOINTS
from motionlab.errors import ConfigError

Space = Literal["normalized", "expmap", "euler", "xyz"]
SPACES: tuple[str, ...] = ("normalized", "expmap", "euler", "xyz")
#: Columns of an ``xyz`` frame: the 22 moving joints x (x, y, z).
XYZ_COLUMNS = 3 * len(MOVING_JOINTS)
#: Windows per forward pass in evaluation, for a model that does not set ``eval_batch``.
EVAL_BATCH = 2048


class Forecaster(nn.Module):
    """Base class of the project's models: the contract's defaults, written out."""

    space: ClassVar[Space] = "normalized"

    @property
    def trainable(self) -> bool:
        return any(p.requires_grad for p in self.parameters())

    @property
    def name(self) -> str:
        return type(self).__name__

    def forward(
        self, observed: torch.Tensor, future_frames: int, targets: torch.Tensor | None = None
    ) -> torch.Tensor:
        raise NotImplementedError

    def loss(self, predicted: torch.Tensor, targets: torch.Tensor) -> torch.Tensor:
        return F.mse_loss(predicted, targets)


def space_of(target: Any) -> Space:
    """A model's (or its class's, or factory's) declared space, checked."""
    space = getattr(target, "space", "normalized")
    if space not in SPACES:
        raise ConfigError(
            f"{getattr(target, '__name__', type(target).__name__)}.space is {space!r}; "
            f"a forecaster's space must be one of {', '.join(SPACES)}"
        )
    return space


def input_size_for(space: Space, normalized_width: int) -> int:
    """Columns of a frame in ``space``, given the standardised data's width."""
    if space == "normalized":
        return normalized_width
    return XYZ_COLUMNS if space == "xyz" else NUM_COLUMNS


def is_trainable(model: nn.Module) -> bool:
    trainable = getattr(model, "trainable", None)
    if trainable is None:
        return any(p.requires_grad for p in model.parameters())
    return bool(trainable)


def eval_batch_of(model: nn.Module) -> int:
    """Windows per forward pass when ``model`` is scored (its ``eval_batch``, checked)."""
    batch = getattr(model, "eval_batch", EVAL_BATCH)
    if not isinstance(batch, int) or isinstance(batch, bool) or batch < 1:
        raise ConfigError(f"{model_name(model)}.eval_batch is {batch!r}: a positive integer")
    return batch


def model_name(model: nn.Module) -> str:
    return str(getattr(model, "name", None) or type(model).__name__)


def device_of(model: nn.Module) -> torch.device:
    """Where a model's weights are (the CPU for a model without any)."""
    weight = next(iter(model.parameters()), None)
    return weight.device if weight is not None else torch.device("cpu")


def model_loss(model: nn.Module, predicted: torch.Tensor, targets: torch.Tensor) -> torch.Tensor:
    loss = getattr(model, "loss", None)
    return loss(predicted, targets) if callable(loss) else F.mse_loss(predicted, targets)
