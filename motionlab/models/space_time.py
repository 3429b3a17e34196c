"""The space-time-separable graph product that STS-GCN and STARS are built on.

Features lie as (batch, channels, frames, joints). One learnt (frames x frames) matrix per
joint mixes each joint's frames; then one learnt (joints x joints) matrix per frame mixes
the joints at that frame. Separating time from space this way needs
``joints * frames**2 + frames * joints**2`` weights instead of ``(frames * joints)**2``.
STARS runs the same product over DCT coefficients in place of frames.
"""

from __future__ import annotations

import torch


def separable_graph(
    x: torch.Tensor, time_mix: torch.Tensor, joint_mix: torch.Tensor
) -> torch.Tensor:
    """(B, C, T, V) -> (B, C, T, V): ``time_mix[v, t, s]`` carries frame t of joint v to
    frame s, then ``joint_mix[s, v, w]`` carries joint v to joint w at frame s."""
    x = torch.einsum("bctv,vts->bcsv", x, time_mix)
    return torch.einsum("bctv,tvw->bctw", x, joint_mix)
