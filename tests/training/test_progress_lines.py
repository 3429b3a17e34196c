"""A run in the background (no progress bar) prints a line every few minutes: the step of
the whole run, the speed of this process and the time left."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import pytest

from motionlab.training.progress import ProgressLines, progress_line

TINY = [
    "data=synthetic",
    "model.hidden_size=8",
    "trainer.val_check_interval=4",
    "trainer.log_every_n_steps=1",
    "eval_horizon_ms=400",
]


def test_the_line_counts_the_time_left_from_this_process_speed() -> None:
    # 700 steps in 231 s: 0.33 s/step; 65,800 steps left: 21,714 s, 361.9 minutes
    line = progress_line(34_200, 100_000, 700, 231.0, 0.6123)
    assert line == (
        "step 34,200 of 100,000 (34%), 0.33 s/step, about 6h02m left, train/loss 0.6123"
    )


def test_before_its_first_step_the_line_claims_no_speed() -> None:
    assert progress_line(500, 1000, 0, 0.0, None) == "step 500 of 1,000 (50%)"


class Clock:
    def __init__(self) -> None:
        self.now = 1000.0

    def __call__(self) -> float:
        return self.now


def fake_trainer(step: int, bar: object | None = None) -> SimpleNamespace:
    return SimpleNamespace(
        global_step=step,
        max_steps=10,
        is_global_zero=True,
        progress_bar_callback=bar,
        callback_metrics={},
    )


def steps(callback: ProgressLines, clock: Clock, trainer: SimpleNamespace, seconds: list[float]):
    """One batch end per entry of ``seconds``, each that long after the one before."""
    for elapsed in seconds:
        clock.now += elapsed
        trainer.global_step += 1
        callback.on_train_batch_end(trainer, None, None, None, 0)  # type: ignore[arg-type]


def test_a_line_every_interval_and_at_the_last_step(capsys: pytest.CaptureFixture[str]) -> None:
    clock = Clock()
    callback = ProgressLines(minutes=1, clock=clock)
    trainer = fake_trainer(step=4)  # resumed at step 4
    callback.on_train_start(trainer, None)  # type: ignore[arg-type]
    steps(callback, clock, trainer, [20.0, 20.0, 30.0, 5.0, 5.0, 5.0])  # steps 5..10
    lines = capsys.readouterr().out.splitlines()
    # 70 s after the start (step 7, 3 steps run) and the last step (10, 6 steps, 85 s)
    assert lines == [
        "step 7 of 10 (70%), 23.33 s/step, about 1m left",
        "step 10 of 10 (100%), 14.17 s/step, about 0m left",
    ]


def test_no_line_where_a_progress_bar_shows_the_run(capsys: pytest.CaptureFixture[str]) -> None:
    clock = Clock()
    callback = ProgressLines(minutes=0, clock=clock)
    trainer = fake_trainer(step=0, bar=object())
    callback.on_train_start(trainer, None)  # type: ignore[arg-type]
    steps(callback, clock, trainer, [1.0] * 10)
    assert capsys.readouterr().out == ""


def test_a_training_without_a_bar_prints_its_progress(tmp_path: Path, command) -> None:
    done = command(
        "motionlab.train",
        *TINY,
        "trainer.max_steps=4",
        "trainer.enable_progress_bar=false",
        "callbacks.progress_lines.minutes=0",
        f"hydra.run.dir={tmp_path / 'run'}",
        cwd=tmp_path,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    lines = [line for line in done.stdout.splitlines() if line.startswith("step ")]
    assert [line.split(" (")[0] for line in lines] == [f"step {n} of 4" for n in range(1, 5)]
    assert all("train/loss" in line for line in lines)
