"""Checkpoint selection: a run that holds subject 11 out is scored under the last, the
S11-chosen and the test-chosen (oracle) checkpoint; the rule it names is its results.json,
the others sit beside it; a run that trains on 11 has nothing to choose on."""

from __future__ import annotations

import csv
import statistics
from pathlib import Path

import pytest
from conftest import compose_config
from hydra.core.global_hydra import GlobalHydra

from motionlab.config.training_run import train_and_select
from motionlab.errors import ConfigError
from motionlab.evaluation.schema import read_results
from motionlab.reporting.paper import write_report
from motionlab.training.selection import Score, chosen, resolve_rule

FIELD_SPLIT = [
    "data=synthetic",
    "data.train_subjects=[1,6,7,8,9]",
    "data.actions=[walking,eating]",
    "model=velocity_mlp",
    "optim=adam",
    "trainer.max_steps=4",
    "trainer.val_check_interval=2",
    "trainer.enable_progress_bar=false",
    "eval_horizon_ms=400",
    "eval.protocol=[random256]",
]


@pytest.fixture(scope="module")
def field_run(tmp_path_factory: pytest.TempPathFactory):
    run_dir = tmp_path_factory.mktemp("field_split")
    headline, others = train_and_select(compose_config("train", *FIELD_SPLIT, run_dir=run_dir))
    GlobalHydra.instance().clear()
    return run_dir, headline, others


def test_auto_chooses_on_s11_and_keeps_the_other_rules(field_run) -> None:
    run_dir, headline, others = field_run
    assert headline.selection["rule"] == "s11" and headline.selection["headline"]
    assert set(others) == {"last", "test"}
    assert others["last"].step == 4 and others["last"].checkpoint == "final"
    with (run_dir / "selection.csv").open() as handle:
        scores = list(csv.DictReader(handle))
    assert [int(s["step"]) for s in scores] == [2, 4]
    best_s11 = min(scores, key=lambda s: (float(s["s11"]), int(s["step"])))
    best_s5 = min(scores, key=lambda s: (float(s["s5"]), int(s["step"])))
    assert headline.step == int(best_s11["step"])
    assert headline.checkpoint == f"step{int(best_s11['step']):06d}.ckpt"
    assert others["test"].step == int(best_s5["step"])
    # whichever step was chosen, every rule's results say the run trained 4 steps
    assert {r.trained_steps for r in (headline, *others.values())} == {4}


def test_the_criterion_on_s5_is_the_random256_average_the_evaluation_prints(field_run) -> None:
    # two roads to one number: the criterion (selection.py) and the final evaluation of
    # the same checkpoint under random256 (runner.py), averaged over its ms
    _, headline, others = field_run
    for results in (headline, *others.values()):
        if "s5" not in results.selection:
            continue
        printed = statistics.fmean(results.protocols["random256"].average_of("euler").values())
        assert results.selection["s5"] == pytest.approx(printed, rel=1e-4)


def test_the_report_counts_the_run_once_and_the_leaderboard_shows_three_rules(
    field_run, tmp_path: Path
) -> None:
    run_dir, headline, others = field_run
    from motionlab.evaluation.schema import write_results

    write_results(headline, tmp_path / "run")
    for rule, results in others.items():
        write_results(results, tmp_path / "run" / "selection" / rule)
    assert read_results(tmp_path / "run" / "selection" / "test" / "results.json").selection
    write_report(tmp_path, tmp_path / "out")
    report = (tmp_path / "out" / "report.md").read_text()
    board = report[report.index("## Leaderboard") :]
    for title, checkpoint in (
        ("last", "last (S11 held out)"),
        ("chosen on S11", "chosen on S11"),
        ("chosen on S5 (oracle)", "chosen on S5 (oracle)"),
    ):
        assert f"· {title} (synthetic data) | {checkpoint} | 1 |" in board
    # the protocol tables see one run, not three seeds of it
    with (tmp_path / "out" / "protocols.csv").open() as handle:
        runs = [r["runs"] for r in csv.DictReader(handle) if r["runs"] and r["action"] != "average"]
    assert runs and set(runs) == {"1"}


def test_a_rule_that_needs_s11_is_refused_when_training_on_it() -> None:
    assert resolve_rule("auto", holds_out=False) == "last"
    assert resolve_rule("test", holds_out=True) == "test"
    with pytest.raises(ConfigError, match="select=s11: this run trains on subject 11"):
        resolve_rule("s11", holds_out=False)
    with pytest.raises(ConfigError, match="select=best: choose auto, last, s11, test"):
        resolve_rule("best", holds_out=True)


def test_chosen_takes_the_lowest_score_and_the_earlier_step_on_a_tie() -> None:
    scores = [
        Score(2, Path("a"), held_out=3.0, test=1.0),
        Score(4, Path("b"), held_out=2.0, test=1.0),
        Score(6, Path("c"), held_out=2.0, test=5.0),
    ]
    assert chosen(scores, "s11").step == 4
    assert chosen(scores, "test").step == 2
    assert chosen(scores, "last").step == 6
