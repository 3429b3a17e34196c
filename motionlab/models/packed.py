"""``x @ weight.T`` for many ``x`` and one weight, the weight packed once for the CPU GEMM.

A GEMM library repacks its right operand into its own blocked layout on every call; with
the 16-row products of a batch-16 GRU that repacking is most of the work (measured on
the project's CPU, 59 steps of a 2048 x 1024 and a 1024 x 1024 weight: fp32 61 -> 41 ms
with MKL's packed GEMM, bf16 30 -> 16 ms with oneDNN's reordered weight). The recurrent
weights stay fixed over a sequence, so they are packed once per forward pass (and their
transposes once per backward). Same kernels, same sums: results agree with ``x @ w.T``
to float rounding (bf16: bitwise here). Elsewhere (CUDA, float64, builds without MKL or
oneDNN) the product is a plain one.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

import torch

_enabled = True


@contextmanager
def weight_packing(enabled: bool) -> Iterator[None]:
    """Switch packing on or off (the benchmark times both; results do not depend on it)."""
    global _enabled
    before, _enabled = _enabled, enabled
    try:
        yield
    finally:
        _enabled = before


def _backend(weight: torch.Tensor) -> str | None:
    if not _enabled or weight.device.type != "cpu":
        return None
    if weight.dtype == torch.float32 and torch.backends.mkl.is_available():
        return "mkl"
    if weight.dtype == torch.bfloat16 and torch.backends.mkldnn.is_available():
        return "mkldnn"
    return None


class PackedWeight:
    """The right operand of ``x @ weight.T`` for an (out, in) weight that will not change
    while this object lives (packing happens at the first product, for its row count)."""

    def __init__(self, weight: torch.Tensor) -> None:
        self.weight = weight.detach()
        self.backend = _backend(self.weight)
        self._packed: torch.Tensor | None = None

    def __call__(self, x: torch.Tensor) -> torch.Tensor:
        if self.backend is None:
            return x @ self.weight.T
        if self._packed is None:
            self._packed = self._pack(len(x))
        if self.backend == "mkl":
            return torch.ops.mkl._mkl_linear(x, self._packed, self.weight, None, len(x))
        return torch.ops.mkldnn._linear_pointwise(x, self._packed, None, "none", [], "")

    def _pack(self, rows: int) -> torch.Tensor:
        if self.backend == "mkl":
            return torch.ops.mkl._mkl_reorder_linear_weight(self.weight, rows)
        return torch.ops.mkldnn._reorder_linear_weight(self.weight, rows)
