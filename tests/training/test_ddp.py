"""Data-parallel training computes what one process computes on the global batch: the same
loss curve and final weights (to float rounding), one set of files. Slow (-m slow)."""

from __future__ import annotations

import glob
import os
import subprocess
import sys
from pathlib import Path

import pytest
import torch

pytestmark = pytest.mark.slow

COMMAND = [
    sys.executable,
    "-m",
    "motionlab.train",
    "data=synthetic",
    "model.hidden_size=16",
    "trainer.max_steps=20",
    "trainer.val_check_interval=10",
    "trainer.enable_progress_bar=false",
    "trainer.accelerator=cpu",
    "trainer.log_every_n_steps=1",
    "eval_horizon_ms=400",
]


def train(run_dir: Path, *extra: str) -> str:
    env = {**os.environ, "PYTHONWARNINGS": "ignore", "OMP_NUM_THREADS": "1"}
    done = subprocess.run(
        [*COMMAND, f"paths.run_dir={run_dir}", *extra],
        capture_output=True,
        text=True,
        timeout=900,
        env=env,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    assert done.stdout.count("wrote ") == 1  # results written once
    return done.stdout + done.stderr


def loss_curve(run_dir: Path) -> list[tuple[int, float]]:
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    [events] = glob.glob(str(run_dir / "tensorboard" / "events*"))
    accumulator = EventAccumulator(events)
    accumulator.Reload()
    return [(e.step, e.value) for e in accumulator.Scalars("train/loss")]


@pytest.mark.parametrize("strategy", ["ddp_spawn", "ddp"])
def test_two_processes_train_what_one_process_trains(tmp_path: Path, strategy: str) -> None:
    train(tmp_path / "one")
    said = train(tmp_path / "two", f"trainer.strategy={strategy}", "trainer.devices=2")
    # both ranks really ran (Lightning's line from each process of the group)
    assert "GLOBAL_RANK: 0, MEMBER: 1/2" in said and "GLOBAL_RANK: 1, MEMBER: 2/2" in said
    one, two = loss_curve(tmp_path / "one"), loss_curve(tmp_path / "two")
    assert [s for s, _ in one] == [s for s, _ in two] == list(range(20))
    assert all(abs(a - b) <= 1e-5 * abs(a) for (_, a), (_, b) in zip(one, two, strict=True))
    weights = [
        torch.load(tmp_path / run / "checkpoints" / "last.ckpt", weights_only=False)["state_dict"]
        for run in ("one", "two")
    ]
    for name, value in weights[0].items():
        assert torch.allclose(value, weights[1][name], rtol=1e-4, atol=1e-6), name
    assert not list((tmp_path / "two").glob("*/results.json"))  # no second results anywhere
