"""Hydra's run state: each reader's answer outside a Hydra app, and inside one."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import open_dict

from motionlab import run_state

CONF = Path(__file__).resolve().parents[1] / "conf"


@pytest.fixture
def hydra_app(tmp_path: Path) -> Iterator[None]:
    """Hydra's run state as ``python -m motionlab.train experiment=residual_sup_ma seed=3
    --multirun`` leaves it, for the length of a test."""
    saved = HydraConfig.instance().cfg
    overrides = ["experiment=residual_sup_ma", "seed=3"]
    with initialize_config_dir(str(CONF), version_base="1.3"):
        cfg = compose("train", overrides, return_hydra_config=True)
    with open_dict(cfg):
        cfg.hydra.runtime.output_dir = str(tmp_path)
        cfg.hydra.overrides.task = overrides
        cfg.hydra.mode = RunMode.MULTIRUN
        cfg.hydra.sweep.subdir = "residual_sup_ma/seed3"
    HydraConfig.instance().set_config(cfg)
    try:
        yield
    finally:
        HydraConfig.instance().cfg = saved


def test_outside_a_hydra_app_each_reader_says_nothing_was_given() -> None:
    assert not HydraConfig.initialized()
    assert run_state.task_overrides() == []
    assert run_state.output_dir() is None
    assert run_state.is_multirun() is False
    assert run_state.sweep_subdir() is None
    assert run_state.choice("experiment") is None


def test_inside_a_hydra_app_each_reader_gives_the_runs_state(
    hydra_app: None, tmp_path: Path
) -> None:
    assert run_state.task_overrides() == ["experiment=residual_sup_ma", "seed=3"]
    assert run_state.output_dir() == tmp_path
    assert run_state.is_multirun() is True
    assert run_state.sweep_subdir() == "residual_sup_ma/seed3"
    assert run_state.choice("experiment") == "residual_sup_ma"
    assert run_state.choice("no_such_group") is None
