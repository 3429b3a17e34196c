"""A resume takes the run's saved configuration; only keys typed on its command line change."""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import compose_config
from omegaconf import OmegaConf

from motionlab.config import resume


def saved_run(tmp_path: Path) -> Path:
    """A run folder whose saved configuration differs from the defaults in resumable keys."""
    run = tmp_path / "run"
    (run / ".hydra").mkdir(parents=True)
    (run / "checkpoints").mkdir()
    saved = compose_config(
        "train",
        "data.allow_missing=true",
        "trainer.log_every_n_steps=7",
        "trainer.max_steps=50",
        run_dir=run,
    )
    OmegaConf.save(saved, run / ".hydra" / "config.yaml")
    return run


def test_resumable_keys_not_typed_keep_the_runs_values(tmp_path: Path, monkeypatch) -> None:
    """The command line's defaults (allow_missing false, ...) never replace the run's."""
    run = saved_run(tmp_path)
    monkeypatch.setattr(resume, "task_overrides", lambda: [f"ckpt_path={run}"])
    cfg = resume.resumed(compose_config("train", f"ckpt_path={run}"))
    assert cfg.data.allow_missing is True
    assert cfg.trainer.log_every_n_steps == 7 and cfg.trainer.max_steps == 50
    assert cfg.ckpt_path == str(run / "checkpoints" / "last.ckpt")


@pytest.mark.parametrize("typed", ["trainer.max_steps=90", "data.allow_missing=false"])
def test_a_typed_resumable_key_changes(tmp_path: Path, monkeypatch, typed: str) -> None:
    run = saved_run(tmp_path)
    monkeypatch.setattr(resume, "task_overrides", lambda: [f"ckpt_path={run}", typed])
    cfg = resume.resumed(compose_config("train", f"ckpt_path={run}", typed))
    key, value = typed.split("=")
    assert str(OmegaConf.select(cfg, key)).lower() == value
    assert cfg.trainer.log_every_n_steps == 7
