"""A run killed without warning (SIGKILL: no handler runs) between its kept checkpoints
still leaves a last.ckpt to resume from: the resume point is written on wall time
(``callbacks.resume_point``), not only with the checkpoints every N steps."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import torch

#: A run whose kept checkpoints never come (every 100,000 steps), its resume point every
#: half second of training.
RUN = [
    "data=synthetic",
    "model.hidden_size=8",
    "optim=adam",
    "trainer.enable_progress_bar=false",
    "eval_horizon_ms=400",
    "early_eval_step=null",
    "trainer.max_steps=100000",
    "trainer.val_check_interval=100000",
    "callbacks.resume_point.train_time_interval.minutes=0",
    "+callbacks.resume_point.train_time_interval.seconds=0.5",
]


def test_a_killed_run_leaves_a_resume_point_between_its_checkpoints(tmp_path: Path) -> None:
    run_dir = tmp_path / "run"
    process = subprocess.Popen(
        [sys.executable, "-m", "motionlab.train", *RUN, f"paths.run_dir={run_dir}"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "PYTHONWARNINGS": "ignore", "OMP_NUM_THREADS": "1"},
    )
    last = run_dir / "checkpoints" / "last.ckpt"
    deadline = time.time() + 300
    try:
        while not last.exists():
            assert process.poll() is None, process.communicate()[1][-3000:]
            assert time.time() < deadline, "no resume point appeared"
            time.sleep(0.05)
        time.sleep(1.5)  # a few more resume points, then no warning at all
    finally:
        os.kill(process.pid, signal.SIGKILL)
        process.communicate(timeout=60)
    saved = torch.load(last, weights_only=False)  # whole: written atomically
    assert saved["global_step"] > 0
    assert saved["optimizer_states"][0]["state"]
    assert not list(last.parent.glob("step*.ckpt"))  # no kept checkpoint was due
