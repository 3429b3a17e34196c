"""Ctrl-C, SIGTERM and a cluster's preemption notice stop a training run with its work kept.

Without this, an interrupt loses every step since the last periodic checkpoint, and
Lightning turns SIGTERM (what a scheduler sends) into a clean exit with status 0, so a
``&&`` chain or a scheduler takes the run for finished. Here the signal handler only
notes the signal; at the end of the training step in progress, after its optimiser
step, the callback writes ``last.ckpt`` (through the trainer's atomic checkpoint IO),
prints the command that resumes the run and ends the process with the shell's status
for the signal (130 for SIGINT, 143 for SIGTERM). A second signal before that point
stops at once, without the checkpoint.

SIGUSR1 and SIGUSR2 are the notices a cluster sends before it stops a job (SLURM's
``--signal``: submitit asks for SIGUSR2, Lightning's SLURM requeue for SIGUSR1). The same
``last.ckpt`` is written at the end of the step, then the signal goes on to the handler
that was there before (the launcher's requeue), and the run stops. A requeued job starts
again in the same folder, where ``motionlab.train`` resumes from that ``last.ckpt``.
"""

from __future__ import annotations

import shlex
import signal
import sys
import threading
from pathlib import Path
from types import FrameType
from typing import Any

import lightning as L
import torch

from motionlab.run_state import task_overrides

#: A cluster's notices that a job is about to be stopped (absent on Windows).
PREEMPTION: tuple[signal.Signals, ...] = tuple(
    getattr(signal, name) for name in ("SIGUSR1", "SIGUSR2") if hasattr(signal, name)
)
#: The signals that stop a run with a checkpoint.
SIGNALS: tuple[signal.Signals, ...] = (signal.SIGINT, signal.SIGTERM, *PREEMPTION)


class TrainingInterrupted(SystemExit):
    """A run stopped by a signal, with the exit status the shell gives one (128 + signal).

    A ``SystemExit``, not a ``KeyboardInterrupt``: Lightning turns the latter into exit
    status 1, and Hydra and ``except Exception`` blocks let this one through, so nothing
    runs after the fit (no final evaluation, no results.json)."""

    def __init__(self, signum: int) -> None:
        super().__init__(128 + signum)
        self.signum = signum


class CheckpointOnInterrupt(L.Callback):
    """On SIGINT or SIGTERM during training: ``dirpath/last.ckpt`` at the current step,
    one line with the resume command, exit status 130 or 143; on a preemption notice the
    same checkpoint, then the notice passed on to the handler it replaced.

    The handlers are in place from ``on_train_start`` to ``on_train_end`` (or the end of
    a failed fit), replacing Lightning's SIGTERM handler, whose exception would end the
    run with status 0. In a data-parallel run every process takes part in the decision
    and the save (the trainer writes on rank 0 only), so all stop after the same step.
    """

    def __init__(self, dirpath: str) -> None:
        self.dirpath = Path(dirpath)
        self._pending: int | None = None
        self._previous: dict[int, Any] = {}

    # -- the handlers' lifetime ------------------------------------------------------

    def on_train_start(self, trainer: L.Trainer, pl_module: L.LightningModule) -> None:
        self._pending = signal.SIGTERM if trainer.received_sigterm else None
        if threading.current_thread() is not threading.main_thread():
            return  # signal.signal works in the main thread only
        for signum in SIGNALS:
            self._previous[signum] = signal.getsignal(signum)
            signal.signal(signum, self._on_signal)

    def on_train_end(self, trainer: L.Trainer, pl_module: L.LightningModule) -> None:
        self._restore()

    def on_exception(
        self, trainer: L.Trainer, pl_module: L.LightningModule, exception: BaseException
    ) -> None:
        self._restore()

    def teardown(self, trainer: L.Trainer, pl_module: L.LightningModule, stage: str) -> None:
        self._restore()

    def _restore(self) -> None:
        """Put back the handlers found at ``on_train_start``: after training a signal
        does what it did before (the final evaluation is not a training step)."""
        for signum, handler in self._previous.items():
            signal.signal(signum, handler)
        self._previous = {}

    def _on_signal(self, signum: int, frame: FrameType | None) -> None:
        """Note the signal; the work happens at a step boundary, where the state is one
        a resumed run can continue from exactly. Asked twice, stop now."""
        if self._pending is not None:
            self._restore()
            raise TrainingInterrupted(signum)
        self._pending = signum

    # -- acting on it ----------------------------------------------------------------

    def on_train_batch_end(
        self,
        trainer: L.Trainer,
        pl_module: L.LightningModule,
        outputs: Any,
        batch: Any,
        batch_idx: int,
    ) -> None:
        signum = _agreed_signal(trainer, self._pending)
        if not signum:
            return
        path = (self.dirpath / "last.ckpt").absolute()
        trainer.save_checkpoint(path, weights_only=False)  # the full state: a resume needs it
        if trainer.is_global_zero:
            name = signal.Signals(signum).name
            print(
                f"{name} at step {trainer.global_step}: saved {path}; resume with: "
                f"{resume_command(path)}",
                file=sys.stderr,
                flush=True,
            )
        if signum in PREEMPTION:  # the launcher requeues the job (it may exit right here)
            previous = self._previous.get(signum)
            self._restore()
            if callable(previous):
                previous(signum, None)
        raise TrainingInterrupted(signum)


def _agreed_signal(trainer: L.Trainer, pending: int | None) -> int:
    """The signal to act on now (0 for none): this process's, or in a data-parallel run
    the one any process received, so that all save together and stop together."""
    if trainer.world_size == 1:
        return pending or 0
    mine = torch.tensor(pending or 0, device=trainer.strategy.root_device)
    return int(trainer.strategy.all_gather(mine).max().item())


def resume_command(checkpoint: Path) -> str:
    """``python -m motionlab.train ckpt_path=<checkpoint>`` and this run's own
    command-line overrides (but an earlier ``ckpt_path``), quoted for a POSIX shell."""
    overrides = [o for o in task_overrides() if _key(o) != "ckpt_path"]
    words = ["python", "-m", "motionlab.train", f"ckpt_path={checkpoint.absolute()}", *overrides]
    return shlex.join(words)


def _key(override: str) -> str:
    """``ckpt_path`` of ``ckpt_path=...``, ``+ckpt_path=...``, ``~ckpt_path``."""
    return override.split("=", 1)[0].lstrip("+~")
