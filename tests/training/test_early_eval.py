"""The early evaluation: one line and TensorBoard's val/ scalars at ``early_eval_step``, the
validation's numbers, and nothing else of the run changed."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch
from conftest import compose_config
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

from motionlab.config.checks import TRAIN_RULES, check
from motionlab.config.training_run import train
from motionlab.errors import ConfigError
from motionlab.evaluation.validation_file import curves
from motionlab.training.early_eval import is_due, summary

TINY = [
    "data=synthetic",
    "model.hidden_size=8",
    "trainer.enable_progress_bar=false",
    "eval_horizon_ms=400",
    "trainer.max_steps=3",
]
TAG = "val/average/400ms"


def logged(run_dir: Path, tag: str = TAG) -> dict[int, float]:
    """TensorBoard's ``tag`` of a run: step -> value."""
    found: dict[int, float] = {}
    for events in (run_dir / "tensorboard").glob("events.out.tfevents.*"):
        accumulator = EventAccumulator(str(events), size_guidance={"scalars": 0})
        accumulator.Reload()
        if tag in accumulator.Tags()["scalars"]:
            found |= {e.step: e.value for e in accumulator.Scalars(tag)}
    return found


def early_lines(output: str) -> list[str]:
    return [line for line in output.splitlines() if line.startswith("early evaluation")]


def test_the_early_evaluation_is_the_validations_and_changes_nothing_of_the_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    def run(name: str, *overrides: str) -> tuple[dict, torch.Tensor, str]:
        results = train(compose_config("train", *TINY, *overrides, run_dir=tmp_path / name))
        return results, torch.get_rng_state(), capsys.readouterr().out

    early, early_rng, said = run("early", "trainer.val_check_interval=3", "early_eval_step=2")
    plain, plain_rng, quiet = run("plain", "trainer.val_check_interval=3", "early_eval_step=null")
    validated = run("validated", "trainer.val_check_interval=2", "early_eval_step=null")[0]

    [line] = early_lines(said)
    prefix = "early evaluation at step 2 (srnn8, average over actions): Euler-angle error 80 ms "
    assert line.startswith(prefix) and line.count(" ms ") == 4, line  # 80, 160, 320, 400
    assert not early_lines(quiet)
    # TensorBoard: the early point (step 2, at x 1 as Lightning logs a step) before the
    # validation's (step 3), and the validation's number at step 2 of the same training
    assert sorted(logged(tmp_path / "early")) == [1, 2]
    assert sorted(logged(tmp_path / "plain")) == [2]
    assert logged(tmp_path / "early")[1] == pytest.approx(logged(tmp_path / "validated")[1])
    assert f"400 ms {logged(tmp_path / 'validated')[1]:.2f}" in line
    # validation.csv keeps the validation only; the run trains and ends as without it
    assert set(curves(tmp_path / "early/validation.csv", "euler")["walking"][80]) == {3}
    assert (tmp_path / "early/validation.csv").read_bytes() == (
        tmp_path / "plain/validation.csv"
    ).read_bytes()
    euler = [r.first.actions_of("euler") for r in (early, plain, validated)]
    assert euler[0] == euler[1] == euler[2]
    assert torch.equal(early_rng, plain_rng)  # it drew nothing from the random state


def test_it_runs_once_at_its_step_unless_the_validation_scores_that_step() -> None:
    assert is_due(100, 100, 1000)
    assert not is_due(100, 99, 1000) and not is_due(100, 101, 1000)
    assert not is_due(None, 100, 1000)
    assert not is_due(1000, 1000, 1000) and not is_due(100, 100, 50)
    metrics = {"val_mpjpe/average/80ms": 41.5, "val_mpjpe/walking/80ms": 40.0}
    assert summary(7, metrics) == (
        "early evaluation at step 7 (srnn8, average over actions): MPJPE (mm) 80 ms 41.50"
    )
    metrics |= {"val/average/80ms": 0.25, "val/average/400ms": 1.5}  # angles come first
    assert summary(7, metrics) == (
        "early evaluation at step 7 (srnn8, average over actions): "
        "Euler-angle error 80 ms 0.25, 400 ms 1.50"
    )


@pytest.mark.parametrize("value", ["0", "-5", "1.5", "abc"])
def test_a_step_that_is_not_a_positive_whole_number_is_refused(value: str) -> None:
    with pytest.raises(ConfigError, match="early_eval_step"):
        check(compose_config("train", f"early_eval_step={value}"), TRAIN_RULES)
