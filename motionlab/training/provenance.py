"""Where a result came from: the code, the command, the machine and the time it took.

Every results file carries this, so a number in a committed record can be traced back to
the commit and the exact overrides that produced it, and rerun.
"""

from __future__ import annotations

import functools
import platform
import subprocess
import sys
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import torch

from motionlab.run_state import sweep_subdir, task_overrides
from motionlab.training.precision import cpu_model
from motionlab.training.segments import total_wall_s

REPO = Path(__file__).resolve().parents[2]


@functools.cache
def git_commit(folder: Path = REPO) -> dict[str, Any]:
    """The checkout's commit and whether tracked files differ from it (None outside git),
    as first read in this process: the code a process runs is the code it imported, so a
    campaign that trains one job after another names that commit for each, even when the
    checkout moves on meanwhile."""

    def git(*args: str) -> str | None:
        try:
            done = subprocess.run(
                ["git", "-C", str(folder), *args], capture_output=True, text=True, timeout=10
            )
        except (OSError, subprocess.SubprocessError):
            return None
        return done.stdout.strip() if done.returncode == 0 else None

    commit = git("rev-parse", "HEAD")
    dirty = git("status", "--porcelain", "--untracked-files=no")
    return {"commit": commit, "dirty": None if dirty is None else bool(dirty)}


def sweep_job() -> dict[str, str]:
    """For a job of a multirun: the command that launched the sweep and the job's folder
    in it (re-running the command resumes or skips the job by that name)."""
    subdir = sweep_subdir()
    if subdir is None:
        return {}
    job = {"job": subdir}
    if Path(sys.argv[0]).stem == "train":  # in the launching process (not a launcher worker)
        job["sweep_command"] = _command(sys.argv[1:])
    return job


def describe_device(device: torch.device | str) -> str:
    """A device in words: the GPU's name, or the CPU's model, architecture and thread
    count (what a step's speed depends on)."""
    device = torch.device(device)
    if device.type == "cuda":
        return f"cuda: {torch.cuda.get_device_name(device)}"
    return f"cpu: {cpu_model()} ({platform.machine()}), {torch.get_num_threads()} threads"


def provenance(
    device: torch.device | str,
    precision: str | None,
    started: datetime,
    code: dict[str, Any],
    began_with: list[str] | None = None,
    machine: dict[str, Any] | None = None,
    segments: list[dict[str, Any]] | None = None,
    **extra: Any,
) -> dict[str, Any]:
    """Everything needed to say how a results file was made, and to make it again.

    ``code`` is :func:`git_commit` read when the job started: the checkout may move on
    while a long run holds the code it imported. ``began_with``: for a resumed run, the
    overrides of the command that began it (``started_as``), since this command's name
    only the run folder. ``machine``: the CPU (or GPU) model and its native bf16 support
    (:meth:`motionlab.training.precision.Hardware.as_provenance`). ``segments``: every
    start or resume of the run (:mod:`motionlab.training.segments`); ``wall_s`` is then
    their sum.
    """
    finished = datetime.now(timezone.utc)
    began = {} if began_with is None else {"started_as": _command(began_with)}
    wall_s = round((finished - started).total_seconds(), 1)
    if segments:
        wall_s = total_wall_s(segments)
    return {
        **code,
        "command": _command(task_overrides()),
        "overrides": task_overrides(),
        **sweep_job(),
        "device": describe_device(device),
        "precision": precision,
        **(machine or {}),
        "torch": torch.__version__,
        "python": platform.python_version(),
        "started": started.isoformat(timespec="seconds"),
        "wall_s": wall_s,
        **({"segments": segments} if segments else {}),
        **began,
        **extra,
    }


def _command(arguments: list[str]) -> str:
    """``python -m <this module> arguments...``, as the command line was typed."""
    return " ".join(["python", "-m", _module_name(), *arguments])


def _module_name() -> str:
    """``motionlab.train`` when run as ``python -m motionlab.train`` (else the script)."""
    main = sys.modules.get("__main__")
    spec = getattr(main, "__spec__", None)
    return spec.name if spec is not None else Path(sys.argv[0]).name
