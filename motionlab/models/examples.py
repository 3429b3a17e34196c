"""A worked example of the forecaster contract: a small MLP on recent velocities.

It is what a researcher's own model looks like to motionlab: an ``nn.Module`` whose
constructor takes ``input_size`` (given by the framework) and its own options (from its
config, ``conf/model/velocity_mlp.yaml``), and whose ``forward`` maps observed frames to
future frames in the space it declares. Train, evaluate and report it like the paper's:

    python -m motionlab.train model=velocity_mlp optim=adam data=multi_action
    python -m motionlab.evaluate ckpt=outputs/train/<date>/<time>/checkpoints/last.ckpt
    python -m motionlab.report outputs/train
"""

from __future__ import annotations

import torch
from torch import nn

from motionlab.models.contract import Forecaster


class VelocityMLP(Forecaster):
    """The last ``context`` frame-to-frame velocities -> the next ``max_frames`` offsets.

    All future frames come out of one pass: an MLP reads the recent velocities and gives
    each future frame's displacement from the last observed frame (zero at
    initialisation of the last layer, so it starts as the zero-velocity baseline).
    """

    space = "normalized"

    def __init__(
        self, input_size: int, context: int = 10, hidden_size: int = 256, max_frames: int = 25
    ) -> None:
        super().__init__()
        self.context, self.max_frames = context, max_frames
        self.net = nn.Sequential(
            nn.Linear(context * input_size, hidden_size),
            nn.GELU(),
            nn.Linear(hidden_size, max_frames * input_size),
        )
        nn.init.zeros_(self.net[-1].weight)
        nn.init.zeros_(self.net[-1].bias)

    @property
    def name(self) -> str:
        return f"velocity_mlp_{self.context}"

    def forward(
        self, observed: torch.Tensor, future_frames: int, targets: torch.Tensor | None = None
    ) -> torch.Tensor:
        if future_frames > self.max_frames:
            raise ValueError(
                f"VelocityMLP predicts at most max_frames={self.max_frames} frames, "
                f"{future_frames} asked for: raise model.max_frames"
            )
        batch, _, columns = observed.shape
        velocities = observed[:, -self.context - 1 :].diff(dim=1)  # (B, context, C)
        offsets = self.net(velocities.reshape(batch, -1)).view(batch, self.max_frames, columns)
        return observed[:, -1:] + offsets[:, :future_frames]
