"""Protocols end to end: several in one evaluation, the report's interval tables and
ranking, and paired comparisons of two runs."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import pytest

from motionlab.data import load_motion_data
from motionlab.evaluation.intervals import Bootstrap
from motionlab.evaluation.runner import evaluate_model
from motionlab.evaluation.schema import Results, ResultsError, write_results
from motionlab.models import RunningAverage
from motionlab.reporting.comparison import compare
from motionlab.reporting.paper import write_report

PROTOCOLS = ("srnn8", "random256", "all")


@pytest.fixture(scope="module")
def scored(synthetic_folder: Path) -> dict[int, dict]:
    data = load_motion_data(
        synthetic_folder, actions=["walking", "eating"], one_hot=False, allow_missing=True
    )
    return {
        frames: evaluate_model(
            RunningAverage(frames), data, horizon_ms=400, protocols=PROTOCOLS, stride=25
        ).to_dict()
        for frames in (1, 4)
    }


def test_every_protocol_is_scored_and_the_first_is_the_top_level(scored) -> None:
    results = scored[1]
    assert list(results["protocols"]) == list(PROTOCOLS)
    srnn8 = results["protocols"]["srnn8"]
    assert results["actions"] == srnn8["actions"] and results["protocol"]["name"] == "srnn8"
    for name, count in (("srnn8", 8), ("random256", 256)):
        assert results["protocols"][name]["protocol"]["windows"]["walking"] == count
    # the official windows open the 256, so their per-window errors do too
    first8 = np.array(results["protocols"]["random256"]["per_window"]["walking"][:8])
    assert np.allclose(first8, srnn8["per_window"]["walking"], atol=1e-5)
    for name in PROTOCOLS:
        p = results["protocols"][name]
        per_window = np.array(p["per_window"]["eating"])
        assert np.allclose(per_window.mean(0), list(p["actions"]["eating"].values()), atol=1e-5)
        low, high = np.array([p["intervals"]["euler"]["eating"][m] for m in ("80", "400")]).T
        assert np.all(low <= per_window.mean(0)[[0, 3]]) and np.all(
            per_window.mean(0)[[0, 3]] <= high
        )


def test_an_evaluation_is_written_key_for_key_in_its_order(scored, tmp_path: Path) -> None:
    """results.json holds what evaluate_model returned, every object's keys in its order
    (the data's path as the file writes it: no absolute path of this machine)."""

    def keys(value: object) -> list:
        if isinstance(value, dict):
            return [(k, keys(v)) for k, v in value.items()]
        return [keys(v) for v in value] if isinstance(value, list) else []

    results = {**scored[1], "row": None, "trained_on": "all", "step": 0, "checkpoint": None}
    [written, _] = write_results(Results.from_dict(results), tmp_path)
    read = json.loads(written.read_text())
    release = Path(results["source"])  # a synthetic release below the test's temporary folder
    assert read["source"] == f"<elsewhere>/{release.name}"
    assert read == {**results, "source": read["source"]} and keys(read) == keys(results)


def test_the_paired_difference_is_the_difference_of_the_means(scored) -> None:
    one, four = Results.from_dict(scored[1]), Results.from_dict(scored[4])
    ms, differences = compare(one, four, "random256", "euler", Bootstrap())
    a, b = scored[1]["protocols"]["random256"], scored[4]["protocols"]["random256"]
    for action in ("walking", "eating"):
        expected = [b["actions"][action][str(m)] - a["actions"][action][str(m)] for m in ms]
        mean, bounds = differences[action]
        assert np.allclose(mean, expected, atol=1e-5)
        assert np.all(bounds[0] <= mean) and np.all(mean <= bounds[1])
    # a run against itself: no difference, a zero-width interval
    mean, bounds = compare(one, one, "all", "mm", Bootstrap())[1]["average (2)"]
    assert np.allclose(mean, 0) and np.allclose(bounds, 0)


def test_runs_that_did_not_score_the_same_windows_are_not_compared(scored) -> None:
    one = Results.from_dict(scored[1])
    moved = copy.deepcopy(scored[4])
    windows = moved["protocols"]["random256"]["windows"]["eating"]
    windows[0] = [windows[0][0], windows[0][1] + 1]  # one window starts a frame later
    with pytest.raises(ResultsError, match="eating: the runs scored different windows"):
        compare(one, Results.from_dict(moved), "random256", "euler", Bootstrap())
    only_walking = copy.deepcopy(scored[4])
    for name in ("actions", "per_window"):
        only_walking["protocols"]["random256"][name].pop("walking")
    walking = copy.deepcopy(scored[1])
    for name in ("actions", "per_window"):
        walking["protocols"]["random256"][name].pop("eating")
    with pytest.raises(ResultsError, match="share no evaluated action"):
        compare(
            Results.from_dict(walking),
            Results.from_dict(only_walking),
            "random256",
            "euler",
            Bootstrap(),
        )


def test_the_report_shows_each_protocol_and_the_ranking(scored, tmp_path: Path) -> None:
    for frames, results in scored.items():
        write_results(Results.from_dict(results), tmp_path / f"ra{frames}")
    write_report(tmp_path)
    report = (tmp_path / "report.md").read_text()
    for name in PROTOCOLS:
        assert f"### {name}: Euler-angle error" in report
    averages = {
        f: json.loads((tmp_path / f"ra{f}" / "results.json").read_text())["protocols"]["all"][
            "average"
        ]["400"]
        for f in (1, 4)
    }
    order = sorted(averages, key=averages.get)
    names = {1: "Zero-velocity", 4: "Running avg. 4"}
    ranked = next(line for line in report.splitlines() if line.startswith("- **all**"))
    assert ranked.index(names[order[0]]) < ranked.index(names[order[1]])
    assert (tmp_path / "protocols.csv").is_file() and (tmp_path / "protocols.png").is_file()
