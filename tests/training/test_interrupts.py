"""Ctrl-C and SIGTERM keep the work: last.ckpt at the step in progress, a resume command,
a non-zero exit status, and a resumed run that reaches the uninterrupted run's weights."""

from __future__ import annotations

import io
import json
import os
import shlex
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import lightning as L
import pytest
import torch
from conftest import compose_config
from omegaconf import open_dict

from motionlab.config.training_run import train
from motionlab.training import interrupts
from motionlab.training.checkpoints import AtomicCheckpointIO
from motionlab.training.interrupts import (
    CheckpointOnInterrupt,
    TrainingInterrupted,
    resume_command,
)

#: A tiny model whose resume can go wrong: Adam's moments and a rate that changes every
#: 7 steps are in the checkpoint, and a resume that lost either ends on other weights.
TINY = [
    "data=synthetic",
    "model.hidden_size=8",
    "trainer.enable_progress_bar=false",
    "optim=adam",
    "optim.scheduler.step_size=7",
    "eval_horizon_ms=400",
]
INTERVAL, FINAL = 25, 50
RUN = [*TINY, f"trainer.val_check_interval={INTERVAL}", f"trainer.max_steps={FINAL}"]
STATUS = {signal.SIGINT: 130, signal.SIGTERM: 143}


def checkpoint(run_dir: Path) -> dict[str, Any]:
    return torch.load(run_dir / "checkpoints" / "last.ckpt", weights_only=False)


class SignalAt(L.Callback):
    """Sends ``signum`` to this process at the end of training step ``step``, ``times``
    times; the interrupt callback must have its handler in place by then."""

    def __init__(self, step: int, signum: int, times: int = 1) -> None:
        self.step, self.signum, self.times = step, signum, times

    def on_train_batch_end(self, trainer, pl_module, outputs, batch, batch_idx) -> None:
        if trainer.global_step != self.step:
            return
        handler = signal.getsignal(self.signum)
        assert isinstance(getattr(handler, "__self__", None), CheckpointOnInterrupt)
        for _ in range(self.times):
            os.kill(os.getpid(), self.signum)


def train_signalled(run_dir: Path, signum: int, times: int = 1) -> SystemExit:
    """An in-process run sent ``signum`` after step 3; the exception that ended it."""
    cfg = compose_config("train", *TINY, "trainer.max_steps=10", run_dir=run_dir)
    with open_dict(cfg):
        cfg.callbacks.signal = {
            "_target_": f"{__name__}.SignalAt",
            "step": 3,
            "signum": int(signum),
            "times": times,
        }
    with pytest.raises(SystemExit) as stopped:
        train(cfg)
    return stopped.value


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=lambda s: s.name)
def test_a_signal_saves_the_next_step_and_exits_with_the_shells_status(
    tmp_path: Path, signum: signal.Signals, capsys: pytest.CaptureFixture[str]
) -> None:
    before = {s: signal.getsignal(s) for s in interrupts.SIGNALS}
    stopped = train_signalled(tmp_path, signum)
    assert isinstance(stopped, TrainingInterrupted)
    assert stopped.code == STATUS[signum]
    # the step in progress when the signal came (3's end) and the next one, whole
    assert checkpoint(tmp_path)["global_step"] == 4
    last = tmp_path / "checkpoints" / "last.ckpt"
    said = f"{signum.name} at step 4: saved {last}; resume with: python -m motionlab.train "
    lines = capsys.readouterr().err.splitlines()
    assert any(line.startswith(f"{said}ckpt_path={last}") for line in lines), lines
    assert {s: signal.getsignal(s) for s in interrupts.SIGNALS} == before


def test_a_second_signal_stops_at_once_without_a_checkpoint(tmp_path: Path) -> None:
    stopped = train_signalled(tmp_path, signal.SIGINT, times=2)
    assert isinstance(stopped, TrainingInterrupted) and stopped.code == 130
    assert not (tmp_path / "checkpoints" / "last.ckpt").exists()


def test_the_resume_command_repeats_the_runs_overrides_but_its_checkpoint(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    given = ["data=synthetic", "ckpt_path=old.ckpt", "model.decoder_sizes=[8,6]", "seed=3"]
    monkeypatch.setattr(interrupts, "task_overrides", lambda: given)
    command = resume_command(tmp_path / "last.ckpt")
    assert shlex.split(command) == [
        "python",
        "-m",
        "motionlab.train",
        f"ckpt_path={tmp_path / 'last.ckpt'}",
        "data=synthetic",
        "model.decoder_sizes=[8,6]",
        "seed=3",
    ]


@pytest.mark.parametrize(
    "error", [OSError("No space left on device"), KeyboardInterrupt()], ids=["disk-full", "ctrl-c"]
)
def test_a_checkpoint_write_cut_off_midway_leaves_the_previous_one(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path, error: BaseException
) -> None:
    target = tmp_path / "last.ckpt"
    AtomicCheckpointIO().save_checkpoint({"global_step": 1, "weights": torch.ones(1000)}, target)
    previous = target.read_bytes()

    def torn_save(state: dict[str, Any], path: Any) -> None:
        whole = io.BytesIO()
        torch.save(state, whole)
        Path(path).write_bytes(whole.getvalue()[: len(whole.getvalue()) // 2])
        raise error

    monkeypatch.setattr("lightning.fabric.plugins.io.torch_io._atomic_save", torn_save)
    newer = {"global_step": 2, "weights": torch.zeros(1000)}
    with pytest.raises(type(error)):
        AtomicCheckpointIO().save_checkpoint(newer, target)
    assert target.read_bytes() == previous
    assert torch.load(target, weights_only=False)["global_step"] == 1
    partial = target.with_name("last.ckpt.partial")
    assert 0 < partial.stat().st_size < len(previous)  # the torn write happened, beside it


# -- a real command, signalled from outside ---------------------------------------------


@pytest.fixture(scope="module")
def straight(tmp_path_factory: pytest.TempPathFactory) -> dict[str, torch.Tensor]:
    """The weights of the run never interrupted."""
    run_dir = tmp_path_factory.mktemp("straight")
    train(compose_config("train", *RUN, run_dir=run_dir))
    return checkpoint(run_dir)["state_dict"]


def start(run_dir: Path) -> subprocess.Popen:
    return subprocess.Popen(
        [
            sys.executable,
            "-m",
            "motionlab.train",
            *RUN,
            f"paths.run_dir={run_dir}",
            f"paths.output_dir={run_dir.parent / 'hydra'}",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "PYTHONWARNINGS": "ignore"},
    )


def signal_after_first_checkpoint(process: subprocess.Popen, run_dir: Path, signum: int) -> None:
    """The signal lands while the first periodic checkpoint and evaluation are under way:
    mid-interval, with a last.ckpt of an earlier step already on disk."""
    first = run_dir / "checkpoints" / f"step{INTERVAL:06d}.ckpt"
    deadline = time.time() + 600
    while not first.exists():
        assert process.poll() is None, process.communicate()[1][-3000:]
        assert time.time() < deadline, "no checkpoint appeared"
        time.sleep(0.02)
    os.kill(process.pid, signum)


@pytest.mark.slow
@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=lambda s: s.name)
def test_a_signalled_command_resumes_to_the_uninterrupted_weights(
    tmp_path: Path, signum: signal.Signals, straight: dict[str, torch.Tensor]
) -> None:
    run_dir = tmp_path / "run"
    process = start(run_dir)
    signal_after_first_checkpoint(process, run_dir, signum)
    out, err = process.communicate(timeout=600)
    assert process.returncode == STATUS[signum], err[-3000:]
    assert not (run_dir / "results.json").exists()  # no final evaluation of a stopped run

    saved = checkpoint(run_dir)
    step = saved["global_step"]
    assert INTERVAL < step < FINAL and step % INTERVAL != 0, step
    assert saved["lr_schedulers"][0]["last_epoch"] == step
    assert saved["optimizer_states"][0]["state"]  # Adam's moments
    last = run_dir / "checkpoints" / "last.ckpt"
    [line] = [line for line in err.splitlines() if "resume with: " in line]
    assert line.startswith(f"{signum.name} at step {step}: saved {last}; ")
    assert "weights_only" not in err  # the full state is saved on purpose: nothing to warn of
    command = shlex.split(line.split("resume with: ", 1)[1])
    assert command[:4] == ["python", "-m", "motionlab.train", f"ckpt_path={last}"]

    resumed = subprocess.run(
        [sys.executable, *command[1:]],
        capture_output=True,
        text=True,
        timeout=600,
        env={**os.environ, "PYTHONWARNINGS": "ignore"},
    )
    assert resumed.returncode == 0, resumed.stderr[-3000:]
    again = checkpoint(run_dir)
    assert again["global_step"] == FINAL
    # the resumed run's second segment began at the signalled step, from that checkpoint
    made = json.loads((run_dir / "results.json").read_text())["provenance"]
    assert made["resumed_from"] == "<run>/checkpoints/last.ckpt"
    assert [(s["steps_from"], s["steps_to"]) for s in made["segments"]] == [
        (0, step),
        (step, FINAL),
    ]
    assert straight.keys() == again["state_dict"].keys()
    for key, value in straight.items():
        assert torch.equal(value, again["state_dict"][key]), key
    # and the interrupted state differs from the end, so the comparison can fail
    assert not all(torch.equal(saved["state_dict"][k], v) for k, v in straight.items())
