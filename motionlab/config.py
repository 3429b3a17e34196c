"""Glue between Hydra configs and the library: building data and models from ``cfg``."""

from __future__ import annotations

import sys
from collections.abc import Callable
from functools import wraps
from typing import Any

from hydra.utils import to_absolute_path
from omegaconf import DictConfig

from motionlab.data import DataError, MotionData, Normalization, load_motion_data


def data_from_config(
    cfg: DictConfig, normalization: Normalization | None = None, with_train: bool = True
) -> MotionData:
    """Load the data a ``data=...`` config group describes."""
    return load_motion_data(
        path=to_absolute_path(str(cfg.path)),
        actions=list(cfg.actions) if not isinstance(cfg.actions, str) else cfg.actions,
        one_hot=bool(cfg.one_hot),
        allow_missing=bool(cfg.allow_missing),
        cache_dir=to_absolute_path(str(cfg.cache_dir)) if cfg.cache_dir else None,
        normalization=normalization,
        with_train=with_train,
    )


def friendly_errors(task: Callable[..., Any]) -> Callable[..., Any]:
    """Turn problems with the user's input into one clear line and exit status 2."""

    @wraps(task)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return task(*args, **kwargs)
        except (DataError, FileNotFoundError, ValueError) as err:
            print(f"error: {err}", file=sys.stderr)
            raise SystemExit(2) from None

    return wrapper
