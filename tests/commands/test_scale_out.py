"""Sweeps at scale: the joblib and submitit launchers run a table sweep, and a sweep killed
part-way and run again ends with the results of an uninterrupted one. Slow (-m slow)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow


def sweep(table: list[str], sweep_dir: Path, *extra: str) -> list[str]:
    return [
        *table,
        f"hydra.sweep.dir={sweep_dir}",
        "data.synthetic=true",
        "model.hidden_size=8",
        "trainer.enable_progress_bar=false",
        "eval_horizon_ms=400",
        *extra,
    ]


def results_of(sweep_dir: Path) -> dict[str, dict]:
    return {
        str(f.parent.relative_to(sweep_dir)): json.loads(f.read_text())["actions"]
        for f in sweep_dir.rglob("results.json")
    }


@pytest.mark.parametrize(
    "launcher",
    [["hydra/launcher=joblib", "hydra.launcher.n_jobs=2"], ["hydra/launcher=submitit_local"]],
    ids=["joblib", "submitit_local"],
)
def test_a_table_sweep_completes_with_a_launcher(
    tmp_path: Path, cli, tiny_table, launcher: list[str]
) -> None:
    pytest.importorskip("hydra_plugins.hydra_joblib_launcher")
    pytest.importorskip("hydra_plugins.hydra_submitit_launcher")
    folder = tmp_path / "sweep"
    table = tiny_table("{residual_sa: [walking, eating]}")
    done = cli("motionlab.train", *sweep(table, folder, "trainer.max_steps=3", *launcher))
    assert done.returncode == 0, done.stderr[-3000:]
    assert set(results_of(folder)) == {"residual_sa/walking/seed0", "residual_sa/eating/seed0"}


def test_a_killed_sweep_run_again_ends_as_an_uninterrupted_one(
    tmp_path: Path, cli, tiny_table
) -> None:
    steps = ["trainer.max_steps=60", "trainer.val_check_interval=20"]
    table = tiny_table("{residual_sa: [walking, eating]}")
    straight = tmp_path / "straight"
    done = cli("motionlab.train", *sweep(table, straight, *steps))
    assert done.returncode == 0, done.stderr[-3000:]

    killed = tmp_path / "killed"
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    process = subprocess.Popen(
        [sys.executable, "-m", "motionlab.train", *sweep(table, killed, *steps)],
        env=env,
        start_new_session=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    # kill it in the second job, once that job has written a checkpoint to resume from
    second = killed / "residual_sa" / "eating" / "seed0" / "checkpoints" / "last.ckpt"
    deadline = time.monotonic() + 600
    while not second.exists() and time.monotonic() < deadline and process.poll() is None:
        time.sleep(0.05)
    os.killpg(process.pid, signal.SIGKILL)
    process.wait()
    assert second.exists(), "the sweep ended before the second job checkpointed"
    assert not (second.parent.parent / "results.json").exists()

    again = cli("motionlab.train", *sweep(table, killed, *steps))
    assert again.returncode == 0, again.stderr[-3000:]
    assert "resuming from" in again.stdout and "nothing to do" in again.stdout
    assert results_of(killed) == results_of(straight)
