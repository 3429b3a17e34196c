"""Glue between Hydra configs and the library: building data and models from ``cfg``."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from hydra.utils import to_absolute_path
from omegaconf import DictConfig

from motionlab.data import MotionData, load_motion_data
from motionlab.data.cache import default_cache_dir
from motionlab.data.h36m import TRAIN_SUBJECTS
from motionlab.data.synthetic import ensure_synthetic_release
from motionlab.evaluation.intervals import Bootstrap

#: Bump when the generator changes, so cached synthetic releases are regenerated.
SYNTHETIC_VERSION = "v2"


def data_path(cfg: DictConfig) -> str:
    """The release a ``data=...`` group points at; ``data=synthetic`` generates one once."""
    if cfg.get("synthetic"):
        cache = to_absolute_path(str(cfg.cache_dir)) if cfg.cache_dir else default_cache_dir()
        return str(ensure_synthetic_release(Path(cache) / f"synthetic-{SYNTHETIC_VERSION}"))
    return to_absolute_path(str(cfg.path))


def actions_of(cfg: DictConfig) -> str | list[str]:
    """``data.actions`` as the loader takes it: ``"all"``, one name, or a list of names."""
    return cfg.actions if isinstance(cfg.actions, str) else [str(a) for a in cfg.actions]


def data_arguments(cfg: DictConfig) -> dict[str, Any]:
    """What a ``data=...`` group tells the loader (and the data module)."""
    return {
        "path": data_path(cfg),
        "actions": actions_of(cfg),
        "one_hot": bool(cfg.one_hot),
        "allow_missing": bool(cfg.allow_missing),
        "cache_dir": to_absolute_path(str(cfg.cache_dir)) if cfg.cache_dir else None,
        "both_phases": bool(cfg.get("both_phases", False)),
        "train_subjects": tuple(int(s) for s in cfg.get("train_subjects", TRAIN_SUBJECTS)),
    }


def window_arguments(cfg: DictConfig) -> dict[str, Any]:
    """How a ``data=...`` group cuts training windows (the data module's other options)."""
    frames = cfg.get("window_frames")
    return {
        "windows": str(cfg.get("windows", "random")),
        "window_frames": None if frames is None else int(frames),
        "window_stride": int(cfg.get("window_stride", 100)),
    }


def data_from_config(cfg: DictConfig, **overrides: Any) -> MotionData:
    """Load the data a ``data=...`` group describes; ``overrides`` (e.g. a checkpoint's
    actions, one_hot, normalization, with_train=False) win over the group."""
    return load_motion_data(**{**data_arguments(cfg), **overrides})


def eval_arguments(cfg: DictConfig) -> dict[str, Any]:
    """What an ``eval`` group tells :func:`motionlab.evaluation.runner.evaluate_model`."""
    protocol = cfg.protocol
    protocols = [protocol] if isinstance(protocol, str) else [str(p) for p in protocol]
    return {
        "protocols": protocols,
        "stride": int(cfg.stride),
        "bootstrap": Bootstrap(
            resamples=int(cfg.bootstrap.resamples),
            seed=int(cfg.bootstrap.seed),
            level=float(cfg.bootstrap.level),
        ),
    }
