"""Weights trained elsewhere: any forecaster's ``weights`` config key.

``model.weights=path`` loads a state dict into the model once it is built, before training
or scoring: a file saved with ``torch.save`` (read with ``weights_only=True``, so no pickled
code runs), a ``.safetensors`` file, or a motionlab checkpoint (its model's weights). A
model whose names differ from the file's (a released checkpoint of another codebase)
provides ``adapt_state_dict(state) -> state``, which maps them first. Whatever does not
load is one line naming the file.
"""

from __future__ import annotations

import pickle
from collections.abc import Mapping
from pathlib import Path

import torch
from torch import nn

from motionlab.errors import ConfigError

#: The prefix of the forecaster's weights inside a motionlab (Lightning) checkpoint.
CHECKPOINT_PREFIX = "model."


def read_state_dict(path: str | Path) -> dict[str, torch.Tensor]:
    """The tensors of a weights file, by name (weights only: nothing is executed)."""
    path = Path(path)
    where = f"model.weights={path}"
    if not path.is_file():
        raise ConfigError(f"{where}: no such file; give the path of a weights file")
    if path.suffix == ".safetensors":
        try:
            from safetensors.torch import load_file
        except ImportError:
            raise ConfigError(
                f"{where}: reading .safetensors needs `pip install safetensors`"
            ) from None
        return load_file(str(path))
    try:
        state = torch.load(path, map_location="cpu", weights_only=True)
    except (pickle.UnpicklingError, RuntimeError, EOFError, ValueError) as error:
        reason = str(error).strip().splitlines()[0] if str(error).strip() else type(error).__name__
        raise ConfigError(
            f"{where}: not a weights-only state dict ({reason[:160]}); "
            "save one with torch.save(model.state_dict(), path)"
        ) from None
    if isinstance(state, Mapping) and isinstance(state.get("state_dict"), Mapping):
        inner = state["state_dict"]  # a motionlab checkpoint: its forecaster's weights
        cut = len(CHECKPOINT_PREFIX)
        state = {k[cut:]: v for k, v in inner.items() if k.startswith(CHECKPOINT_PREFIX)}
    if not isinstance(state, Mapping) or not all(
        isinstance(v, torch.Tensor) for v in state.values()
    ):
        raise ConfigError(f"{where}: holds a {type(state).__name__}, not a state dict of tensors")
    return dict(state)


def load_weights(model: nn.Module, path: str | Path) -> None:
    """Load the file's weights into ``model`` (all of them, every one fitting), adapting
    foreign names first where the model says how."""
    state = read_state_dict(path)
    adapt = getattr(model, "adapt_state_dict", None)
    if callable(adapt):
        state = adapt(state)
    own = model.state_dict()
    missing = [k for k in own if k not in state]
    unexpected = [k for k in state if k not in own]
    misfit = [
        f"{k} {tuple(state[k].shape)} vs {tuple(v.shape)}"
        for k, v in own.items()
        if k in state and state[k].shape != v.shape
    ]
    if missing or unexpected or misfit:
        problems = [
            f"{label} {', '.join(keys[:3])}{' ...' if len(keys) > 3 else ''}"
            for label, keys in (("missing", missing), ("unexpected", unexpected), ("shape", misfit))
            if keys
        ]
        raise ConfigError(
            f"model.weights={path} does not fit {type(model).__name__}: {'; '.join(problems)}"
        )
    model.load_state_dict(state)
