"""What Hydra knows of the running command, read in one place.

Hydra keeps its run state (the overrides typed, the run folder, whether this is a job of
a multirun, the groups chosen) in a process-wide singleton that exists only inside a
``@hydra.main`` app. Every reader of it goes through these functions, each of which gives
the answer for "no Hydra app" (a library call, a test, a plain script) instead of raising,
so that code using them runs the same inside and outside a command.

This module imports nothing of ``motionlab``: any layer may read the run state.
"""

from __future__ import annotations

from pathlib import Path

from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig


def _hydra() -> DictConfig | None:
    """The running app's ``hydra`` node, or None outside a Hydra app."""
    if not HydraConfig.initialized():
        return None
    return HydraConfig.get()


def task_overrides() -> list[str]:
    """The overrides the command was given (a sweep job's own included); [] outside a
    Hydra app, where nothing was typed on a command line."""
    hydra_cfg = _hydra()
    return [] if hydra_cfg is None else [str(o) for o in hydra_cfg.overrides.task]


def output_dir() -> Path | None:
    """The folder Hydra made for this run (None outside a Hydra app)."""
    hydra_cfg = _hydra()
    return None if hydra_cfg is None else Path(str(hydra_cfg.runtime.output_dir))


def is_multirun() -> bool:
    """Whether this process runs a job of a multirun (``--multirun``/``-m``)."""
    hydra_cfg = _hydra()
    mode = None if hydra_cfg is None else hydra_cfg.mode
    return mode is not None and mode.name == "MULTIRUN"


def sweep_subdir() -> str | None:
    """A multirun job's folder inside its sweep (its name there); None for a single run."""
    hydra_cfg = _hydra()
    return str(hydra_cfg.sweep.subdir) if hydra_cfg is not None and is_multirun() else None


def choice(group: str) -> str | None:
    """The option chosen for config group ``group`` (``experiment``, ``model``, ...): None
    when none was, or outside a Hydra app."""
    hydra_cfg = _hydra()
    if hydra_cfg is None:
        return None
    chosen = hydra_cfg.runtime.choices.get(group)
    return None if chosen is None else str(chosen)
