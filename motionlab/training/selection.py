"""Which checkpoint of a run is scored: the last, the one chosen on the held-out subject
(11), or the one chosen on the test subject (5), an oracle.

Later work trains on subjects 1, 6, 7, 8, 9 and several of its codebases keep the
checkpoint with the lowest error on the test subject itself, which flatters the number
they print. A run that holds subject 11 out (``data.train_subjects`` without 11) scores
every checkpoint it kept on both subjects with one criterion, and its results are given
under all three rules; ``select=`` names the one its ``results.json`` carries (the others
go to ``selection/<rule>/``). A run that trains on subject 11 (the paper's split) has
nothing to choose on: its rule is ``last``.

The criterion: the model's own metric (the Euler-angle error for a model in angles, the
field's MPJPE for one in 3D) on the ``random256`` draw of the subject's recordings (256
windows per action, the windows later work scores), averaged over the reported horizons
up to the run's forecast and over the subject's actions. Lower is better; ties go to the
earlier step.
"""

from __future__ import annotations

import csv
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import torch
from torch import nn

from motionlab.data.dataset import MotionData
from motionlab.data.h36m import FRAME_MS, HELD_OUT_SUBJECT, TEST_SUBJECT
from motionlab.errors import ConfigError
from motionlab.evaluation.forecast import protocol_forecaster
from motionlab.evaluation.results import SCORES_FILE, SELECTION_TITLES
from motionlab.evaluation.scoring import REPORT_MS, frame_of_ms, window_errors
from motionlab.models.contract import device_of
from motionlab.models.weights import read_state_dict

#: The rules, in the order reports list them.
RULES: tuple[str, ...] = ("last", "s11", "test")
#: How a report titles each rule.
TITLES = SELECTION_TITLES
#: The draw whose windows the criterion is computed on.
CRITERION_PROTOCOL = "random256"
#: The criterion, as results files state it.
CRITERION = (
    f"lowest mean error (Euler for a model in angles, else MPJPE) over {CRITERION_PROTOCOL} "
    "windows of the subject, its actions and the reported horizons"
)
_STEP_CHECKPOINT = re.compile(r"^step(\d+)\.ckpt$")


@dataclass(frozen=True)
class Score:
    """One kept checkpoint's criterion on the held-out and on the test subject."""

    step: int
    path: Path
    held_out: float
    test: float


def resolve_rule(rule: str, holds_out: bool) -> str:
    """``select=auto``: ``s11`` where the run holds subject 11 out, else ``last``; an
    explicit rule is checked against what the run can choose on."""
    if rule == "auto":
        return "s11" if holds_out else "last"
    if rule not in RULES:
        raise ConfigError(f"select={rule}: choose auto, {', '.join(RULES)}")
    if rule != "last" and not holds_out:
        raise ConfigError(
            f"select={rule}: this run trains on subject {HELD_OUT_SUBJECT}, so there is "
            "nothing to choose on; train without it (data.train_subjects=[1,6,7,8,9]) or "
            "select=last"
        )
    return rule


def criterion_windows(
    data: MotionData, subject: int, horizon_ms: int, device: torch.device
) -> dict[str, torch.Tensor]:
    """``subject``'s random256 windows per action, cut once for every checkpoint scored."""
    frames = horizon_ms // FRAME_MS
    windows = {
        action: torch.from_numpy(
            data.test_windows(action, frames, CRITERION_PROTOCOL, subject=subject)
        ).to(device)
        for action in data.evaluable_actions_of(subject)
    }
    if not windows:
        raise ConfigError(
            f"no action of subject {subject} has both recordings: nothing to choose a checkpoint on"
        )
    return windows


def criterion(
    model: nn.Module, data: MotionData, windows: dict[str, torch.Tensor], horizon_ms: int
) -> float:
    """The model's mean error over the windows' actions and the reported horizons (see
    the module's docstring)."""
    forecast = protocol_forecaster(model, data.normalization)
    errors = window_errors(forecast, windows, data.normalization)
    metric = "euler" if forecast.angles else "mpjpe"
    columns = [frame_of_ms(ms) for ms in REPORT_MS if ms <= horizon_ms]
    per_action = [e[:, columns].double().mean() for e in errors[metric].values()]
    return float(torch.stack(per_action).mean())


def kept_checkpoints(folder: Path) -> list[tuple[int, Path]]:
    """(step, path) of every ``step<N>.ckpt`` in ``folder``, by step."""
    found = []
    for path in folder.glob("step*.ckpt"):
        if match := _STEP_CHECKPOINT.match(path.name):
            found.append((int(match.group(1)), path))
    return sorted(found)


@torch.no_grad()
def score_checkpoints(
    model: nn.Module,
    data: MotionData,
    checkpoints: Iterable[tuple[int, Path]],
    horizon_ms: int,
) -> list[Score]:
    """Each checkpoint's weights loaded into ``model`` in turn and scored on the held-out
    and the test subject; ``model`` is left holding the last checkpoint's weights."""
    from tqdm import tqdm  # Lightning's progress bars' own dependency

    model.eval()
    device = device_of(model)
    held_out = criterion_windows(data, HELD_OUT_SUBJECT, horizon_ms, device)
    test = criterion_windows(data, TEST_SUBJECT, horizon_ms, device)
    scores = []
    checkpoints = list(checkpoints)
    for step, path in tqdm(checkpoints, desc="choosing a checkpoint", unit="ckpt"):
        model.load_state_dict(read_state_dict(path))
        scores.append(
            Score(
                step,
                path,
                criterion(model, data, held_out, horizon_ms),
                criterion(model, data, test, horizon_ms),
            )
        )
    return scores


def chosen(scores: Sequence[Score], rule: str) -> Score:
    """The checkpoint ``rule`` picks: the last step, or the lowest criterion on S11 or S5."""
    if not scores:
        raise ConfigError("no step checkpoints kept: nothing to choose from")
    if rule == "last":
        return max(scores, key=lambda s: s.step)
    value = (lambda s: s.held_out) if rule == "s11" else (lambda s: s.test)
    return min(scores, key=lambda s: (value(s), s.step))


def write_scores(scores: Sequence[Score], folder: Path) -> Path:
    """``selection.csv``: step, criterion on S11, criterion on S5, for every checkpoint."""
    path = folder / SCORES_FILE
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["step", f"s{HELD_OUT_SUBJECT}", f"s{TEST_SUBJECT}"])
        writer.writerows([s.step, f"{s.held_out:.4f}", f"{s.test:.4f}"] for s in scores)
    return path
