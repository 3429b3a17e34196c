"""Glue between Hydra configs and the library: building data and models from ``cfg``."""

from __future__ import annotations

import sys
from collections.abc import Callable
from functools import wraps
from pathlib import Path
from typing import Any

from hydra.utils import to_absolute_path
from omegaconf import DictConfig

from motionlab.data import DataError, MotionData, Normalization, load_motion_data
from motionlab.data.cache import default_cache_dir
from motionlab.data.synthetic import ensure_synthetic_release
from motionlab.errors import ConfigError

#: Bump when the generator changes, so cached synthetic releases are regenerated.
SYNTHETIC_VERSION = "v1"


def data_path(cfg: DictConfig) -> str:
    """The release a ``data=...`` group points at; ``data=synthetic`` generates one once."""
    if cfg.get("synthetic"):
        cache = to_absolute_path(str(cfg.cache_dir)) if cfg.cache_dir else default_cache_dir()
        return str(ensure_synthetic_release(Path(cache) / f"synthetic-{SYNTHETIC_VERSION}"))
    return to_absolute_path(str(cfg.path))


def actions_of(cfg: DictConfig) -> str | list[str]:
    """``data.actions`` as the loader takes it: ``"all"``, one name, or a list of names."""
    return cfg.actions if isinstance(cfg.actions, str) else [str(a) for a in cfg.actions]


def data_from_config(
    cfg: DictConfig,
    normalization: Normalization | None = None,
    with_train: bool = True,
    actions: str | list[str] | None = None,
    one_hot: bool | None = None,
) -> MotionData:
    """Load the data a ``data=...`` config group describes (``actions``/``one_hot`` win)."""
    return load_motion_data(
        path=data_path(cfg),
        actions=actions if actions is not None else actions_of(cfg),
        one_hot=bool(cfg.one_hot if one_hot is None else one_hot),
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
        except (DataError, ConfigError) as err:
            print(f"error: {err}", file=sys.stderr)
            raise SystemExit(2) from None

    return wrapper
