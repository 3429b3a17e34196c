"""The space-time graph product: its composed form is the separable form's result, and
``form="auto"`` composes it only for small products (STS-GCN's, not STARS's)."""

from __future__ import annotations

import pytest
import torch

from motionlab.models.space_time import composed_work, separable_graph


def one_by_one(x: torch.Tensor, time_mix: torch.Tensor, joint_mix: torch.Tensor) -> torch.Tensor:
    """The product written out as its definition, loop by loop (the reference)."""
    batch, channels, frames, joints = x.shape
    out_frames, out_joints = time_mix.shape[2], joint_mix.shape[2]
    mixed = torch.zeros(batch, channels, out_frames, joints, dtype=x.dtype)
    for v in range(joints):
        for s in range(out_frames):
            for t in range(frames):
                mixed[:, :, s, v] += x[:, :, t, v] * time_mix[v, t, s]
    out = torch.zeros(batch, channels, out_frames, out_joints, dtype=x.dtype)
    for s in range(out_frames):
        for w in range(out_joints):
            for v in range(joints):
                out[:, :, s, w] += mixed[:, :, s, v] * joint_mix[s, v, w]
    return out


@pytest.mark.parametrize("form", ["composed", "separable", "auto"])
@pytest.mark.parametrize("shape", [(4, 3, 5), (5, 5, 3), (3, 4, 6)])  # frames, out frames, joints
def test_every_form_computes_the_product_as_defined(form: str, shape: tuple) -> None:
    frames, out_frames, joints = shape
    generator = torch.Generator().manual_seed(0)
    x = torch.randn(2, 3, frames, joints, dtype=torch.float64, generator=generator)
    time_mix = torch.randn(joints, frames, out_frames, dtype=torch.float64, generator=generator)
    joint_mix = torch.randn(
        out_frames, joints, joints + 1, dtype=torch.float64, generator=generator
    )
    expected = one_by_one(x, time_mix, joint_mix)
    got = separable_graph(x, time_mix, joint_mix, form=form)  # type: ignore[arg-type]
    assert got.shape == expected.shape
    assert torch.allclose(got, expected, atol=1e-10)


def test_auto_composes_stsgcn_s_product_and_not_stars_s() -> None:
    for frames in (10, 35):  # STS-GCN's 10 frames, STARS's 35 DCT coefficients; 22 joints
        separable = 22 * frames * frames + frames * 22 * 22  # the two mixes' multiply-adds
        composed = (frames * 22) ** 2  # one (T V x T V) matrix on each feature map
        assert composed_work(frames, 22) == pytest.approx(composed / separable)

    def traced(frames: int) -> set[str]:
        x = torch.randn(1, 1, frames, 22)
        time_mix, joint_mix = torch.randn(22, frames, frames), torch.randn(frames, 22, 22)
        with torch.profiler.profile() as profile:
            separable_graph(x, time_mix, joint_mix)
        return {event.name for event in profile.events()}

    assert "aten::einsum" not in traced(10)
    assert "aten::einsum" in traced(35)
