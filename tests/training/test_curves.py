"""Validation curves: out of TensorBoard into validation.csv, and into the report."""

from __future__ import annotations

import json
import time
from pathlib import Path

from torch.utils.tensorboard import SummaryWriter

from motionlab.reporting.curves import read_curves
from motionlab.reporting.paper import write_report
from motionlab.training.curves import write_curves


def log_validation(run_dir: Path, values: dict[str, dict[int, list[float]]]) -> None:
    """action -> ms -> errors at steps 999, 1999, ... (as Lightning logs them)."""
    with SummaryWriter(str(run_dir / "tensorboard")) as writer:
        for action, by_ms in values.items():
            for ms, errors in by_ms.items():
                for k, error in enumerate(errors):
                    writer.add_scalar(f"val/{action}/{ms}ms", error, 1000 * (k + 1) - 1)
        writer.add_scalar("val/average/80ms", 5.0, 999)  # not an action: left out
        writer.add_scalar("train/loss", 3.0, 10)


def test_curves_are_read_back_from_the_events(tmp_path: Path) -> None:
    # a resumed run's second events file logs step 1999 again, later: its value counts,
    # whatever order the file names sort in (this one's file is created first)
    with SummaryWriter(str(tmp_path / "tensorboard"), filename_suffix=".2") as writer:
        writer.add_scalar("val/walking/80ms", 0.35, 1999, walltime=time.time() + 3600)
    time.sleep(1.1)  # the first file's name, with a later creation second, sorts last
    log_validation(tmp_path, {"walking": {80: [0.5, 0.4], 1000: [1.5, 1.7]}})
    written = write_curves(tmp_path)
    assert written == tmp_path / "validation.csv"
    curves = read_curves(written)
    assert curves.keys() == {"walking"}
    assert curves["walking"][80][1000] == 0.5
    assert abs(curves["walking"][80][2000] - 0.35) < 1e-6
    assert curves["walking"][1000] == {1000: 1.5, 2000: 1.7}
    assert write_curves(tmp_path / "nothing") is None  # a baseline logs no validation


def _results(folder: Path, row: str, trained_on: str) -> None:
    folder.mkdir(parents=True)
    actions = {"walking": {"80": 0.3, "160": 0.5, "320": 0.7, "400": 0.8}}
    results = {"model": "m", "row": row, "trained_on": trained_on, "seed": 0}
    results |= {"ms": [80, 160, 320, 400], "actions": actions}
    (folder / "results.json").write_text(json.dumps(results))


def test_the_report_shows_each_rows_curve_averaged_over_its_actions(tmp_path: Path) -> None:
    runs = tmp_path / "runs"
    for action, errors in (("walking", [1.0, 2.0]), ("eating", [3.0, 4.0])):
        folder = runs / action
        _results(folder, "Zero noise (SA)", action)
        # the single-action run also logs an action it was not trained for: not counted
        log_validation(folder, {action: {1000: errors}, "smoking": {1000: [9.0, 9.0]}})
        write_curves(folder)
    write_report(runs)
    markdown = (runs / "report.md").read_text()
    section = markdown.split("## During training")[1].split("##")[0]
    assert "| Zero noise (SA) | 1000 | 2.00 | 3.00 |" in section  # (1+3)/2, (2+4)/2
    assert (runs / "training.png").is_file()


def test_a_far_cell_inside_the_runs_own_swing_says_so(tmp_path: Path) -> None:
    """The paper's Residual (SA) walking cells are 0.60 at 160 ms and 0.95 at 320 ms; the
    final checkpoint is far from both, but the run crossed 0.60 in its second half."""
    folder = tmp_path / "runs" / "walking"
    _results(folder, "Residual (SA)", "walking")
    log_validation(folder, {"walking": {160: [0.9, 0.65, 0.55, 0.5], 320: [0.7] * 4}})
    write_curves(folder)
    write_report(tmp_path / "runs")
    far = (tmp_path / "runs" / "report.md").read_text().split("from the paper")[1]
    line = next(x for x in far.splitlines() if "Residual (SA), walking" in x)
    assert "160 ms -0.10" in line and "320 ms -0.25" in line
    assert "inside this run's own swing from step 2000 on: 160 ms 0.50–0.65)" in line
