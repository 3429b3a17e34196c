"""A resumed run's curves go on where its checkpoint left them: the first step it logs is
the one after the checkpoint's, in the same TensorBoard run."""

from __future__ import annotations

from pathlib import Path

import pytest
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

TINY = [
    "data=synthetic",
    "model.hidden_size=8",
    "trainer.val_check_interval=3",
    "trainer.log_every_n_steps=1",
    "trainer.enable_progress_bar=false",
    "eval_horizon_ms=400",
]


def logged_steps(events: Path) -> list[int]:
    """The steps at which one TensorBoard events file has the training loss."""
    accumulator = EventAccumulator(str(events))
    accumulator.Reload()
    return [event.step for event in accumulator.Scalars("train/loss")]


@pytest.mark.slow  # two training commands (the other resume runs are slow tests too)
def test_the_resumed_run_logs_from_the_step_after_its_checkpoint(tmp_path: Path, cli) -> None:
    run = tmp_path / "run"
    first = cli(
        "motionlab.train", *TINY, "trainer.max_steps=3", f"hydra.run.dir={run}", cwd=tmp_path
    )
    assert first.returncode == 0, first.stderr[-2000:]
    again = cli("motionlab.train", f"ckpt_path={run}", "trainer.max_steps=6", cwd=tmp_path)
    assert again.returncode == 0, again.stderr[-2000:]
    files = sorted((run / "tensorboard").rglob("events.*"), key=lambda p: p.stat().st_mtime)
    assert len(files) == 2  # one run, two sessions
    before, after = (logged_steps(f) for f in files)
    assert before == [0, 1, 2]  # Lightning's step index of steps 1..3
    assert after == [3, 4, 5]  # on from the checkpoint's step 3, none repeated or skipped
