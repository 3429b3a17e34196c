"""Which of the paper's rows a run is, read from its configuration, not from its spelling.

``python -m motionlab.train model=residual data=multi_action`` is the paper's "Residual
sup. (MA)" as much as ``experiment=residual_sup_ma`` is: a run carries a row when what it
trains (model, weights, loss, horizon, data, optimiser and schedule, batch, clipping) is
that row's preset (``conf/experiment/``, the one place the rows are defined). How long it
trains, on which device, in what precision, from which copy of the data or with which
seed does not change the row. A run on synthetic data is no row of the paper's.
"""

from __future__ import annotations

import logging
from collections.abc import Iterator
from contextlib import contextmanager
from functools import cache
from pathlib import Path
from typing import Any

from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from omegaconf import DictConfig, OmegaConf

CONF = Path(__file__).resolve().parents[2] / "conf"
log = logging.getLogger(__name__)
#: The data keys that change what is trained (not where the files are, nor the cache).
DATA_KEYS = (
    "actions",
    "one_hot",
    "horizon_ms",
    "windows",
    "window_frames",
    "window_stride",
    "both_phases",
    "train_subjects",
    "synthetic",
)


def signature(cfg: DictConfig) -> dict[str, Any]:
    """What a run trains, as plain values: equal signatures train the same model."""

    def plain(node: Any) -> Any:
        return OmegaConf.to_container(node, resolve=True) if OmegaConf.is_config(node) else node

    model = {k: v for k, v in plain(cfg.model).items() if k != "impl"}  # same numbers
    return {
        "model": model,
        "data": {key: plain(cfg.data.get(key)) for key in DATA_KEYS},
        "optim": plain(cfg.optim),
        "batch_size": cfg.batch_size,
        "clip": (cfg.trainer.gradient_clip_val, cfg.trainer.gradient_clip_algorithm),
        "callbacks": sorted(str(c.get("_target_")) for c in cfg.callbacks.values()),
    }


def presets() -> list[str]:
    return sorted(p.stem for p in (CONF / "experiment").glob("*.yaml"))


@contextmanager
def _composing() -> Iterator[None]:
    """Compose inside the running Hydra app (its search path included), or from
    ``conf/`` when there is none (a library call)."""
    if GlobalHydra.instance().is_initialized():
        yield
        return
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        yield


def paper_row(cfg: DictConfig) -> str | None:
    """The paper row whose preset trains what ``cfg`` trains; None if there is none."""
    if cfg.data.get("synthetic"):
        return None
    mine = signature(cfg)
    action = cfg.data.get("action")
    for preset in presets():
        found = _preset_signature(preset, action)
        if found is not None and found[1] == mine:
            return found[0]
    return None


@cache
def _preset_signature(preset: str, action: str | None) -> tuple[str, dict[str, Any]] | None:
    """(row, signature) of a preset, for single-action presets on ``action``; None for a
    preset without a row, or a single-action one when the run has no single action.
    Composed once per process (a sweep's jobs share it)."""
    with _composing():
        candidate = compose("train", overrides=[f"experiment={preset}"])
        if candidate.row is None or ("action" in candidate.data) != (action is not None):
            return None
        if action is not None:
            overrides = [f"experiment={preset}", f"data.action={action}"]
            candidate = compose("train", overrides=overrides)
        return str(candidate.row), signature(candidate)


def paper_rows() -> set[str]:
    """The rows the presets define (each preset of a paper row names its own; later work's,
    such as ``simlpe``, names none)."""
    rows = (OmegaConf.load(CONF / "experiment" / f"{p}.yaml").get("row") for p in presets())
    return {str(row) for row in rows if row}


def row_of(cfg: DictConfig) -> str | None:
    """The row a run is reported under: the paper row its configuration is; else a label
    of the user's own (``row="..."``, a study) that is not a paper row's name; else None
    (a preset changed so that it trains something else is no longer its row). On
    synthetic data: the preset's row marked "(synthetic data)"."""
    if cfg.data.get("synthetic"):  # marked, so that no report sets it beside the paper
        return f"{cfg.row} (synthetic data)" if cfg.row else None
    matched = paper_row(cfg)
    if matched is not None:
        if cfg.row and cfg.row != matched:  # a study label on what is the paper's row
            log.warning(
                'row="%s" ignored: this configuration trains the paper\'s row "%s" and is '
                "reported as it (a study changes what it trains)",
                cfg.row,
                matched,
            )
        return matched
    return cfg.row if cfg.row and cfg.row not in paper_rows() else None
