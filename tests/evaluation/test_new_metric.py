"""A metric added in one place (the registry of motionlab.evaluation.metrics) is computed
by the evaluator, stored in results.json and results.csv, shown by the report and
accepted by ``motionlab.compare``, with no other change."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

from motionlab import compare
from motionlab.data import load_motion_data
from motionlab.evaluation import metrics
from motionlab.evaluation.metrics import Metric
from motionlab.evaluation.runner import evaluate_model
from motionlab.evaluation.schema import read_results, write_results
from motionlab.models import RunningAverage
from motionlab.reporting.paper import write_report

#: A throw-away metric: the moving joints' error, doubled, so its every number is known
#: from another metric's in the same file.
DOUBLED = Metric(
    "doubled",
    "_doubled",
    "twice the moving joints' error (mm)",
    1,
    "twice the mean position error of the 22 moving joints",
    lambda frames: 2 * metrics.METRIC_REGISTRY["mm"].compute(frames),
)


@pytest.fixture
def runs(synthetic_folder: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.setitem(metrics.METRIC_REGISTRY, DOUBLED.name, DOUBLED)
    data = load_motion_data(
        synthetic_folder, actions=["walking", "eating"], one_hot=False, allow_missing=True
    )
    for frames in (1, 4):
        scored = evaluate_model(
            RunningAverage(frames), data, horizon_ms=400, protocols=("srnn8", "random256")
        )
        write_results(scored, tmp_path / f"ra{frames}")
    return tmp_path


def test_the_new_metric_is_stored_beside_the_others(runs: Path) -> None:
    stored = json.loads((runs / "ra1" / "results.json").read_text())
    for scores in (stored, *stored["protocols"].values()):
        assert scores["actions_doubled"] and scores["average_doubled"]
        for action, values in scores["actions_mm"].items():
            for ms, value in values.items():
                assert scores["actions_doubled"][action][ms] == pytest.approx(2 * value)
    random256 = stored["protocols"]["random256"]
    assert len(random256["per_window_doubled"]["walking"]) == 256
    assert "doubled" in random256["intervals"]
    assert random256["protocol"]["metric_doubled"] == DOUBLED.description
    with (runs / "ra1" / "results.csv").open() as handle:
        assert {"doubled"} <= {row["metric"] for row in csv.DictReader(handle)}
    assert read_results(runs / "ra1" / "results.json").first.scored_metrics()[-1] == "doubled"


def test_the_report_and_compare_show_it(runs: Path, capsys: pytest.CaptureFixture) -> None:
    write_report(runs)
    report = (runs / "report.md").read_text()
    assert f"### random256: {DOUBLED.title}, average" in report
    with (runs / "protocols.csv").open() as handle:
        assert "doubled" in {row["metric"] for row in csv.DictReader(handle)}
    capsys.readouterr()
    compare.main([str(runs / "ra1"), str(runs / "ra4"), "--metric", "doubled"])
    printed = capsys.readouterr().out
    assert "doubled" in printed and "walking" in printed
