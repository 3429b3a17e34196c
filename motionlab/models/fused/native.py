"""The GRU step's C++ twin (``csrc/tf_gru.cpp``), built on first use.

At batch 16 the arithmetic of a GRU step outside its two products is small, but done as
separate ATen operations it is a dozen passes over (1024, 16) tensors whose inputs the
products have just pushed out of the cache, each with the interpreter around it: on the
project's 2-core CPU that, not the matrix products, was most of the bf16 training step.
The C++ file keeps the products as ATen calls and does everything between two products
in one vectorised pass, split over the threads, and runs the encoder's steps in one call.
It computes what :mod:`motionlab.models.fused.step`'s Python reference computes, to float
rounding (its sigmoid and tanh are its own polynomials; ``tests/models/test_native.py``), and
adds a tiled transposed copy of the weights, which ATen does at a fraction of the memory
bandwidth.

Built with PyTorch's own JIT extension builder (about 10 s, once: cached in
``TORCH_EXTENSIONS_DIR``, by default ``~/.cache/torch_extensions``, and rebuilt when the
source changes). Without a C++ compiler the Python reference runs instead, with a
warning saying why; ``MOTIONLAB_NATIVE=0`` chooses it silently.
"""

from __future__ import annotations

import functools
import os
import sys
import warnings
from pathlib import Path
from typing import Any

import torch

SOURCE = Path(__file__).with_name("csrc") / "tf_gru.cpp"
ENV = "MOTIONLAB_NATIVE"


def _openmp_link_flags() -> list[str]:
    """Link the OpenMP runtime torch itself loaded (its wheel may ship one under a hashed
    name): two runtimes in one process would each keep their own spinning threads."""
    root = Path(torch.__file__).parent
    for folder in (root / "lib", root.parent / "torch.libs"):
        for runtime in sorted(folder.glob("libgomp*.so*")):
            return [str(runtime), "-pthread"]
    return ["-fopenmp"]


# (name, compile flags, link flags): OpenMP splits each fused pass over the threads torch
# uses (ATen's parallel_for runs serially in code compiled without it); the second build
# is for compilers without OpenMP.
def _builds() -> list[tuple[str, list[str], list[str]]]:
    common = ["-O3", "-fno-trapping-math"]
    return [
        ("motionlab_tf_gru", [*common, "-fopenmp"], _openmp_link_flags()),
        ("motionlab_tf_gru_serial", common, []),
    ]


@functools.cache
def ops() -> Any | None:
    """``torch.ops.motionlab`` once built and loaded, else None (Python fallback)."""
    if os.environ.get(ENV, "1").strip().lower() in ("0", "false", "no", "off"):
        return None
    if _loaded():  # registering the ops twice would abort the process
        return torch.ops.motionlab
    from torch.utils.cpp_extension import load

    if not _built():  # a silent pause of ~10 s would look like a hang
        print(
            f"motionlab: building the C++ GRU step ({SOURCE.name}) once, about 10 s",
            file=sys.stderr,
            flush=True,
        )
    errors = []
    for name, cflags, ldflags in _builds():
        try:
            load(
                name=name,
                sources=[str(SOURCE)],
                extra_cflags=cflags,
                extra_ldflags=ldflags,
                is_python_module=False,
                verbose=False,
            )
            return torch.ops.motionlab
        except Exception as error:  # no compiler, no ninja, no OpenMP, a read-only cache...
            errors.append(f"{type(error).__name__}: {error}")
    warnings.warn(
        f"motionlab: could not build the C++ GRU step {SOURCE} ({'; '.join(errors)}); training "
        f"runs the slower Python step with the same numbers. Install a C++ compiler and "
        f"ninja, or set {ENV}=0 to silence this.",
        RuntimeWarning,
        stacklevel=2,
    )
    return None


def _built() -> bool:
    """Whether a build of the current source is in torch's extension cache already (then
    loading it takes a fraction of a second)."""
    from torch.utils.cpp_extension import get_default_build_root

    root = Path(os.environ.get("TORCH_EXTENSIONS_DIR") or get_default_build_root())
    newest = SOURCE.stat().st_mtime
    return any(
        library.stat().st_mtime >= newest
        for name, _, _ in _builds()
        for library in root.glob(f"**/{name}/{name}.so")
    )


def _loaded() -> bool:
    try:
        torch.ops.motionlab.tf_gru_forward  # noqa: B018 (raises when not registered)
    except (AttributeError, RuntimeError):
        return False
    return True


def supports(tensor: torch.Tensor, compute_dtype: torch.dtype) -> bool:
    """Whether the C++ step takes this fp32 CPU state/weight with products in ``compute_dtype``."""
    return (
        tensor.device.type == "cpu"
        and tensor.dtype == torch.float32
        and compute_dtype in (torch.float32, torch.bfloat16)
    )
