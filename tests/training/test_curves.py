"""Validation curves: validation.csv written as training runs, and read into the report."""

from __future__ import annotations

import json
from pathlib import Path

from conftest import compose_config
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

from motionlab.config.training_run import train
from motionlab.evaluation.validation_file import curves, write_rows
from motionlab.reporting.paper import write_report


def read_curves(path: Path) -> dict[str, dict[int, dict[int, float]]]:
    return curves(path, "euler")


def log_validation(
    run_dir: Path,
    values: dict[str, dict[int, list[float]]],
    metric: str = "euler",
    every: int = 1000,
) -> None:
    """action -> ms -> errors at steps ``every``, 2 x ``every``, ..., as training writes
    them in ``metric``."""
    rows = {
        (every * (k + 1), action, ms, metric): error
        for action, by_ms in values.items()
        for ms, errors in by_ms.items()
        for k, error in enumerate(errors)
    }
    write_rows(run_dir / "validation.csv", rows)


def test_training_writes_the_curves_tensorboard_shows_and_a_resume_continues_them(
    tmp_path: Path,
) -> None:
    common = [
        "data=synthetic",
        "model.hidden_size=8",
        "trainer.enable_progress_bar=false",
        "trainer.val_check_interval=2",
        "eval_horizon_ms=400",
    ]
    train(compose_config("train", *common, "trainer.max_steps=2", run_dir=tmp_path))
    first = read_curves(tmp_path / "validation.csv")
    assert set(first["walking"][80]) == {2}
    resumed = compose_config(
        "train",
        *common,
        "trainer.max_steps=4",
        f"ckpt_path={tmp_path / 'checkpoints' / 'last.ckpt'}",
        run_dir=tmp_path,
    )
    train(resumed)
    curves = read_curves(tmp_path / "validation.csv")
    assert set(curves["walking"][80]) == {2, 4} and len(curves) == 15
    # the same numbers as the TensorBoard curves of the same evaluations
    logged = {}
    for events in (tmp_path / "tensorboard").glob("events.out.tfevents.*"):
        accumulator = EventAccumulator(str(events), size_guidance={"scalars": 0})
        accumulator.Reload()
        if "val/eating/400ms" in accumulator.Tags()["scalars"]:
            logged |= {e.step: e.value for e in accumulator.Scalars("val/eating/400ms")}
    assert sorted(logged) == [1, 3]  # Lightning logs at the step before the count
    for step in (2, 4):
        assert abs(curves["eating"][400][step] - logged[step - 1]) < 1e-4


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
    write_report(tmp_path / "runs")
    far = (tmp_path / "runs" / "report.md").read_text().split("from the paper")[1]
    line = next(x for x in far.splitlines() if "Residual (SA), walking" in x)
    assert "160 ms -0.10" in line and "320 ms -0.25" in line
    assert "inside this run's own swing from step 2000 on: 160 ms 0.50–0.65)" in line


def test_a_model_in_3d_keeps_its_curves_in_3d_and_an_angle_model_in_every_metric(
    tmp_path: Path,
) -> None:
    common = ["data=synthetic", "trainer.enable_progress_bar=false", "eval_horizon_ms=400"]
    for name, model in (
        ("xyz", ["model=simlpe", "model.blocks=2"]),
        ("gru", ["model.hidden_size=8"]),
    ):
        run = compose_config(
            "train",
            *common,
            *model,
            "trainer.max_steps=2",
            "trainer.val_check_interval=2",
            run_dir=tmp_path / name,
        )
        train(run)
    header = {
        name: (tmp_path / name / "validation.csv").read_text().splitlines()[0]
        for name in ("xyz", "gru")
    }
    assert header == {"xyz": "step,action,ms,mm,mpjpe", "gru": "step,action,ms,euler,mm,mpjpe"}
    xyz = curves(tmp_path / "xyz" / "validation.csv", "mpjpe")
    assert set(xyz["walking"][400]) == {2} and xyz["walking"][400][2] > 0
    assert curves(tmp_path / "xyz" / "validation.csv", "euler") == {}


def test_the_report_follows_a_model_in_3d_and_shows_a_long_run_in_ten_steps(
    tmp_path: Path,
) -> None:
    runs = tmp_path / "runs"
    _results(runs / "short", "Residual sup. (MA)", "all")
    log_validation(runs / "short", {"walking": {400: [1.0, 0.9]}})
    _results(runs / "long", "m in 3D", "all")
    # 50 evaluations every 577 steps, as STS-GCN's recipe: the table shows every fifth
    log_validation(
        runs / "long", {"walking": {400: [float(k) for k in range(50)]}}, "mpjpe", every=577
    )
    write_report(runs)
    section = (runs / "report.md").read_text().split("## During training")[1].split("\n## ")[0]
    euler, mpjpe = section.split("MPJPE (mm) on the protocol's windows")
    assert "| Residual sup. (MA) | 400 | 1.00 | 0.90 |" in euler and "m in 3D" not in euler
    assert "10 of these runs' 50 evaluations:" in mpjpe
    header = next(line for line in mpjpe.splitlines() if line.startswith("| row |"))
    assert header.split(" | ")[2:] == [str(577 * k) for k in range(5, 51, 5)][:-1] + ["28850 |"]
    assert "| m in 3D | 400 | 4.00 | 9.00 |" in mpjpe and mpjpe.rstrip().endswith(
        "(training_mpjpe.png)"
    )
    assert (runs / "training_mpjpe.png").is_file() and (runs / "training.png").is_file()
