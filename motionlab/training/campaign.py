"""The record's campaign: every job the record should hold, what state each is in on this
machine, what is left and in which order to run it.

A job is one trained model (or one baseline evaluation) the record should hold: a row of
the paper or of later work, an action for a single-action row, a seed, a number of steps
and a precision. It is named after all five, ``residual_sup_ma/10k_bf16/seed1``, and that
name is both its folder in the record (``results/``) and its run folder below the run
root, where its checkpoints live while it trains.

On each machine a job is

- **done** when the record holds its results;
- **partial at step N** when its run folder holds a ``last.ckpt`` of step N (the job
  resumes from it exactly);
- **running** when another campaign process holds its lock;
- **missing** otherwise (a run root gone with another machine: it starts cleanly).

The precision of a job is the machine's (``trainer.precision=auto``): a row's seeds are
compared in one precision, so the campaign completes a group of seeds in the precision of
the machine at hand, unless another precision already holds every seed of the group (the
record's seed-0 jobs, made on a bf16 machine, are not run again in fp32 on an AVX2 one).
"""

from __future__ import annotations

import fcntl
import os
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from motionlab.run_names import LONG, short, steps_label
from motionlab.training.segments import KEY as SEGMENTS_KEY

#: The steps of a plan entry that names none (the record's budget).
DEFAULT_STEPS = 10_000
LOCK = ".campaign.lock"


@dataclass(frozen=True)
class PlanEntry:
    """One line of the plan: rows x actions x seeds at ``steps``."""

    rows: tuple[str, ...]
    actions: tuple[str, ...] | None = None  # single-action rows: one job per action
    seeds: tuple[int, ...] = (0,)
    steps: int = DEFAULT_STEPS

    @classmethod
    def of(cls, entry: dict[str, Any]) -> PlanEntry:
        unknown = set(entry) - {"rows", "actions", "seeds", "steps"}
        if unknown or "rows" not in entry:
            raise ValueError(
                f"hydra.sweeper.plan entry {dict(entry)}: takes rows (required), actions, "
                f"seeds and steps{'; not ' + ', '.join(sorted(unknown)) if unknown else ''}"
            )
        actions = entry.get("actions")
        return cls(
            rows=tuple(entry["rows"]),
            actions=None if actions is None else tuple(actions),
            seeds=tuple(int(s) for s in entry.get("seeds", (0,))),
            steps=int(entry.get("steps", DEFAULT_STEPS)),
        )


@dataclass(frozen=True)
class Job:
    """One job of the plan (``precision`` resolved for this machine)."""

    row: str
    action: str | None
    seed: int | None  # None: a baseline, nothing trained
    steps: int
    precision: str | None

    @property
    def name(self) -> str:
        """``row[/action]/<K>k_<precision>/seed<N>``; a baseline is its row alone."""
        parts = [self.row, *([self.action] if self.action else [])]
        if self.seed is not None:
            parts += [f"{steps_label(self.steps)}_{short(str(self.precision))}", f"seed{self.seed}"]
        return "/".join(parts)

    @property
    def group(self) -> str:
        """The name less the precision and seed: the jobs whose seeds are compared."""
        return "/".join(self.name.split("/")[:-2]) + f"/{steps_label(self.steps)}"

    def overrides(self) -> list[str]:
        """The command-line overrides that make this job."""
        job = [f"experiment={self.row}"]
        if self.action is not None:
            job.append(f"data.action={self.action}")
        if self.seed is not None:
            job += [f"seed={self.seed}", f"trainer.max_steps={self.steps}"]
        return [*job, f"hydra.sweep.subdir='{self.name}'"]


@dataclass
class JobState:
    """Where a job stands on this machine."""

    job: Job
    state: str  # done, partial, running, missing
    step: int = 0
    done_as: str | None = None  # the record's folder that holds it, when done
    seconds_per_step: float | None = None
    speed_source: str = ""
    #: the segments its last checkpoint carries (a partial or running job)
    segments: list[dict[str, Any]] = field(default_factory=list)

    @property
    def steps_left(self) -> int:
        return 0 if self.state == "done" else max(self.job.steps - self.step, 0)

    @property
    def seconds_left(self) -> float | None:
        if not self.steps_left:
            return 0.0
        return None if self.seconds_per_step is None else self.steps_left * self.seconds_per_step


def plan_jobs(
    plan: Iterable[dict[str, Any]],
    precision: str,
    unseeded: Iterable[str] = (),
    only_actions: Iterable[str] | None = None,
) -> list[Job]:
    """Every job of ``plan`` in ``precision`` (this machine's), in the plan's order,
    each once; rows in ``unseeded`` (baselines) give one job without seed or steps."""
    unseeded, jobs = set(unseeded), []
    allowed = None if only_actions is None else set(only_actions)
    for entry in map(PlanEntry.of, plan):
        actions = entry.actions or (None,)
        for row in entry.rows:
            for action in actions:
                if action is not None and allowed is not None and action not in allowed:
                    continue
                if row in unseeded:
                    jobs.append(Job(row, action, None, 0, None))
                    continue
                jobs += [Job(row, action, seed, entry.steps, precision) for seed in entry.seeds]
    return list(dict.fromkeys(jobs))


def recorded_precisions(record: Path, job: Job) -> dict[str, set[int]]:
    """For a trained job's group: precision (short) -> the seeds the record holds."""
    held: dict[str, set[int]] = {}
    base = record / job.group.rsplit("/", 1)[0]
    for folder in base.glob(f"{steps_label(job.steps)}_*/seed*"):
        if (folder / "results.json").is_file() and folder.name[4:].isdigit():
            held.setdefault(folder.parent.name.split("_", 1)[1], set()).add(int(folder.name[4:]))
    return held


def in_precision_held(jobs: list[Job], record: Path) -> list[Job]:
    """``jobs`` with each group of seeds moved to a precision that already holds all of
    its seeds in the record, where one does (see the module's note)."""
    wanted: dict[str, set[int]] = {}
    for job in jobs:
        if job.seed is not None:
            wanted.setdefault(job.group, set()).add(job.seed)
    moved = []
    for job in jobs:
        if job.seed is None:
            moved.append(job)
            continue
        held = recorded_precisions(record, job)
        full = sorted(p for p, seeds in held.items() if wanted[job.group] <= seeds)
        if full and short(str(job.precision)) not in full:
            job = Job(job.row, job.action, job.seed, job.steps, _long(full[0]))
        moved.append(job)
    return moved


def checkpoint_step(checkpoint: Path) -> tuple[int, list[dict[str, Any]]]:
    """The step a ``last.ckpt`` was written at and the run's segments so far."""
    import torch

    state = torch.load(checkpoint, map_location="cpu", weights_only=True, mmap=True)
    return int(state.get("global_step", 0)), list(state.get(SEGMENTS_KEY, []))


def job_states(jobs: list[Job], record: Path, run_root: Path) -> list[JobState]:
    """Each job's state on this machine (nothing is changed)."""
    states = []
    for job in jobs:
        done = record / job.name / "results.json"
        run = run_root / job.name
        if done.is_file():
            states.append(JobState(job, "done", job.steps, done_as=job.name))
            continue
        step, segments = _last_checkpoint(run)
        if is_locked(run):
            states.append(JobState(job, "running", step, segments=segments))
        elif step > 0:
            states.append(JobState(job, "partial", step, segments=segments))
        else:
            states.append(JobState(job, "missing"))
    return states


def _last_checkpoint(run: Path) -> tuple[int, list[dict[str, Any]]]:
    """The step and segments of ``run``'s ``last.ckpt``; (0, []) without a readable one."""
    last = run / "checkpoints" / "last.ckpt"
    if not last.is_file():
        return 0, []
    try:
        return checkpoint_step(last)
    except Exception:  # a checkpoint being replaced or unreadable: train from its folder
        return 0, []


#: A job's speed is read from its latest segments, back to at least this many steps: the
#: code and the machine's load of now, not those of a segment run days ago beside other work.
RECENT_STEPS = 1000


def speed_from_segments(
    segments: Iterable[dict[str, Any]], device: str, precision: str
) -> float | None:
    """Seconds per step over the latest segments (in the order given, oldest first) that
    ran on ``device`` (the same CPU model and thread count) in ``precision``, back to at
    least :data:`RECENT_STEPS` steps, or all of them if they hold fewer; None without any."""
    steps = seconds = 0.0
    for segment in reversed(list(segments)):
        if segment.get("device") != device or segment.get("precision") != precision:
            continue
        trained = int(segment.get("steps_to", 0)) - int(segment.get("steps_from", 0))
        if trained > 0 and segment.get("wall_s"):
            steps, seconds = steps + trained, seconds + float(segment["wall_s"])
        if steps >= RECENT_STEPS:
            break
    return seconds / steps if steps else None


def cheapest_first(states: list[JobState]) -> list[JobState]:
    """The jobs left to run (partial or missing), the least time left first; a job of
    unknown speed goes by its steps left after every job of known speed."""
    left = [s for s in states if s.state in ("partial", "missing")]
    return sorted(
        left,
        key=lambda s: (s.seconds_left is None, s.seconds_left or 0.0, s.steps_left),
    )


def describe(states: list[JobState], where: str) -> str:
    """The dry run's table: every job with its state, speed and time left, then the total."""
    width = max([len(s.job.name) for s in states] + [3])
    lines = [
        f"campaign on {where}: {len(states)} jobs",
        f"{'job':<{width}}  {'state':<20}  {'s/step':>7}  {'left':>8}  speed from",
    ]
    total, unknown = 0.0, 0
    for s in states:
        state = {
            "done": f"done ({s.job.precision and short(s.job.precision) or 'baseline'})",
            "partial": f"partial at step {s.step}",
            "running": f"running, step {s.step}",
            "missing": "missing",
        }[s.state]
        speed = "" if s.seconds_per_step is None else f"{s.seconds_per_step:.3f}"
        left = s.seconds_left
        if left is None:
            unknown += 1
        else:
            total += left
        shown = "—" if s.state == "done" else ("?" if left is None else hours(left))
        cells = f"{s.job.name:<{width}}  {state:<20}  {speed:>7}  {shown:>8}"
        lines.append(f"{cells}  {s.speed_source}")
    lines.append(
        f"time left on this machine, one job at a time: {hours(total)}"
        + (f" (+ {unknown} job{'s' * (unknown > 1)} of unknown speed)" if unknown else "")
    )
    return "\n".join(lines)


def hours(seconds: float) -> str:
    """``3h05m`` / ``12m`` / ``0m``."""
    minutes = round(seconds / 60)
    return f"{minutes // 60}h{minutes % 60:02d}m" if minutes >= 60 else f"{minutes}m"


@contextmanager
def job_lock(run: Path) -> Iterator[bool]:
    """Holds the job's lock while the body runs; yields False (and holds nothing) when
    another process has it, so two campaign processes never train one job."""
    run.mkdir(parents=True, exist_ok=True)
    handle = os.open(run / LOCK, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            yield False
            return
        try:
            yield True
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)
    finally:
        os.close(handle)


def is_locked(run: Path) -> bool:
    """Whether another process holds ``run``'s job lock now."""
    if not (run / LOCK).is_file():
        return False
    with job_lock(run) as mine:
        return not mine


def _long(precision_short: str) -> str:
    """``bf16`` -> ``bf16-mixed``: the precision a job folder's short form names."""
    return LONG.get(precision_short, precision_short)


@dataclass
class Speeds:
    """Seconds per step known on this machine, by (row, precision): from the segments of
    finished and partial runs on this device; the rest measured by the caller."""

    device: str
    known: dict[tuple[str, str], tuple[float, str]] = field(default_factory=dict)

    def learn(
        self, row: str, precision: str, segments: Iterable[dict[str, Any]], source: str
    ) -> None:
        """The speed the segments show on this device, unless the row has one already."""
        speed = speed_from_segments(segments, self.device, precision)
        if speed is not None and (row, precision) not in self.known:
            self.known[(row, precision)] = (speed, source)

    def apply(self, states: list[JobState]) -> None:
        """Each job left gets its row's known speed; a job running in another process, the
        speed its own latest segments show, on whatever threads that process has."""
        for state in states:
            if state.state == "done":
                continue
            if state.state == "running" and (own := running_speed(state)) is not None:
                state.seconds_per_step, state.speed_source = own, "its own segments (running)"
                continue
            key = (state.job.row, str(state.job.precision))
            if key in self.known:
                state.seconds_per_step, state.speed_source = self.known[key]


def running_speed(state: JobState) -> float | None:
    """Seconds per step of a running job's latest segments on its latest segment's device
    (a process with one thread beside another is not this process's speed, but it is the
    speed at which that job goes on)."""
    if not state.segments:
        return None
    device = str(state.segments[-1].get("device", ""))
    return speed_from_segments(state.segments, device, str(state.job.precision))
