"""A cluster's preemption notice: last.ckpt at the current step, then the notice goes on
to the launcher's own handler (its requeue), and the run stops."""

from __future__ import annotations

import os
import signal
from pathlib import Path

import lightning as L
import pytest
import torch
from conftest import quiet_trainer, tiny_forecaster
from torch.utils.data import DataLoader

from motionlab.training.interrupts import CheckpointOnInterrupt, TrainingInterrupted

WIDTH = 6


class SignalAt(L.Callback):
    """Sends ``signum`` to this process as training step ``step`` starts."""

    def __init__(self, signum: int, step: int) -> None:
        self.signum, self.step = signum, step

    def on_train_batch_start(self, trainer, pl_module, batch, batch_idx) -> None:
        if trainer.global_step == self.step:
            os.kill(os.getpid(), self.signum)


@pytest.mark.skipif(not hasattr(signal, "SIGUSR2"), reason="no SIGUSR2 on this platform")
def test_a_preemption_notice_checkpoints_then_reaches_the_launchers_handler(
    tmp_path: Path,
) -> None:
    calls: list[tuple[int, int]] = []
    trainer_step: dict[str, int] = {}

    def launcher_requeue(signum, frame) -> None:  # what submitit's handler stands for
        calls.append((signum, trainer_step["at"]))

    before = signal.signal(signal.SIGUSR2, launcher_requeue)
    try:
        trainer = quiet_trainer(
            max_steps=20,
            callbacks=[CheckpointOnInterrupt(str(tmp_path)), SignalAt(signal.SIGUSR2, 4)],
        )

        class Track(L.Callback):
            def on_train_batch_end(self, trainer, *args) -> None:
                trainer_step["at"] = trainer.global_step

        trainer.callbacks.insert(0, Track())
        torch.manual_seed(0)
        batches = [torch.randn(4, 60, WIDTH) for _ in range(20)]
        with pytest.raises(TrainingInterrupted) as stopped:
            trainer.fit(tiny_forecaster(WIDTH), DataLoader(batches, batch_size=None))
        assert stopped.value.code == 128 + signal.SIGUSR2
        saved = torch.load(tmp_path / "last.ckpt", weights_only=False)
        assert saved["global_step"] == 5  # the step the notice came in, finished
        assert calls == [(signal.SIGUSR2, 5)]  # passed on once, after the checkpoint
        assert signal.getsignal(signal.SIGUSR2) is launcher_requeue  # put back
    finally:
        signal.signal(signal.SIGUSR2, before)


def test_last_ckpt_stays_the_latest_after_resuming_an_early_interrupt(tmp_path: Path) -> None:
    """An interrupt before the first periodic checkpoint leaves a last.ckpt the periodic
    checkpointing has not written; the resumed run must replace it, not write
    last-v1.ckpt beside it (a later resume would go back to the interrupt's step)."""
    from conftest import compose_config
    from hydra.utils import instantiate

    callbacks = compose_config(
        "train", f"paths.run_dir={tmp_path}", "trainer.val_check_interval=3"
    ).callbacks
    folder = tmp_path / "checkpoints"
    batches = [torch.randn(4, 60, WIDTH) for _ in range(6)]

    def fit(max_steps: int, *extra: L.Callback, ckpt_path: Path | None = None) -> None:
        trainer = quiet_trainer(
            max_steps=max_steps,
            enable_checkpointing=True,
            callbacks=[
                instantiate(callbacks.checkpoint),
                instantiate(callbacks.interrupts),
                *extra,
            ],
        )
        trainer.fit(
            tiny_forecaster(WIDTH), DataLoader(batches, batch_size=None), ckpt_path=ckpt_path
        )

    with pytest.raises(TrainingInterrupted):
        fit(6, SignalAt(signal.SIGINT, 1))
    assert torch.load(folder / "last.ckpt", weights_only=False)["global_step"] == 2
    fit(6, ckpt_path=folder / "last.ckpt")
    assert torch.load(folder / "last.ckpt", weights_only=False)["global_step"] == 6
    assert not list(folder.glob("last-v*.ckpt"))
