"""The space-time-separable graph product that STS-GCN and STARS are built on.

Features lie as (batch, channels, frames, joints). One learnt (frames x frames) matrix per
joint mixes each joint's frames; then one learnt (joints x joints) matrix per frame mixes
the joints at that frame. Separating time from space this way needs
``joints * frames**2 + frames * joints**2`` weights instead of ``(frames * joints)**2``.
STARS runs the same product over DCT coefficients in place of frames.

The product can be computed two ways with the same result: the two mixes one after the
other (:func:`separable_graph`'s ``form="separable"``: few multiply-adds, but each mix
batches over joints or frames, which on a CPU costs a layout copy of the features each
way), or the (frames x joints) x (frames x joints) operator the two weights compose,
applied as one matrix product on the features as they lie (``form="composed"``:
``T * W / (T + W)`` times the multiply-adds, no copies). ``form="auto"`` takes the
composed form up to :data:`COMPOSED_UP_TO` times the work:
``python benchmarks/graph_product.py`` times both at STS-GCN's and STARS's shapes.
"""

from __future__ import annotations

from typing import Literal

import torch

Form = Literal["auto", "composed", "separable"]

#: The most extra multiply-adds for which ``form="auto"`` composes the operator. STS-GCN's
#: layers (10 frames, 22 joints) need 6.9 times as many and run faster composed; STARS's
#: (35 DCT coefficients, 22 joints) need 13.5 times and run faster separable.
COMPOSED_UP_TO = 10.0


def composed_work(frames: int, joints: int) -> float:
    """How many times the separable product's multiply-adds the composed one takes, for a
    square product on ``frames`` x ``joints`` features: ``T * V / (T + V)``."""
    return frames * joints / (frames + joints)


def composed_operator(time_mix: torch.Tensor, joint_mix: torch.Tensor) -> torch.Tensor:
    """(T V, S W): entry ``[(t, v), (s, w)] = time_mix[v, t, s] * joint_mix[s, v, w]``,
    the whole product as one matrix on features flattened as (frames, joints)."""
    frames, joints = time_mix.shape[1], time_mix.shape[0]
    operator = time_mix.permute(1, 0, 2).unsqueeze(-1) * joint_mix.permute(1, 0, 2).unsqueeze(0)
    return operator.reshape(frames * joints, -1)


def separable_graph(
    x: torch.Tensor, time_mix: torch.Tensor, joint_mix: torch.Tensor, form: Form = "auto"
) -> torch.Tensor:
    """(B, C, T, V) -> (B, C, S, W): ``time_mix[v, t, s]`` carries frame t of joint v to
    frame s, then ``joint_mix[s, v, w]`` carries joint v to joint w at frame s."""
    batch, channels, frames, joints = x.shape
    if form == "auto":
        composed = composed_work(frames, joints) <= COMPOSED_UP_TO
        form = "composed" if composed else "separable"
    if form == "composed":
        flat = x.reshape(batch * channels, frames * joints)
        out = flat @ composed_operator(time_mix, joint_mix)
        return out.reshape(batch, channels, time_mix.shape[2], joint_mix.shape[2])
    x = torch.einsum("bctv,vts->bcsv", x, time_mix)
    return torch.einsum("bctv,tvw->bctw", x, joint_mix)
