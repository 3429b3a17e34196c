"""The configuration as a user meets it: every override the README shows composes as
written (no ``+`` for a key the project defines), and each group builds its object."""

from __future__ import annotations

import logging
import re
import shlex
from pathlib import Path

import pytest
from conftest import REPO, compose_config
from hydra.utils import instantiate
from omegaconf import OmegaConf

from motionlab.config.rows import paper_rows, row_of
from motionlab.evaluation.runner import Evaluation
from motionlab.training.datamodule import MotionDataModule

COMMAND = re.compile(r"python -m motionlab\.(train|evaluate|visualize|predict)\b([^`\n#]*)")
OVERRIDE = re.compile(r"^'?([a-z_][\w.]*)=")


def overrides_of(text: str) -> list[str]:
    """The ``key=value`` words of a command line or a backticked span, quotes removed;
    ``+key=`` (a key of the user's own model) and ``hydra.`` keys are left out."""
    words = shlex.split(text.replace("<", "_").replace(">", "_"))
    return [w for w in words if OVERRIDE.match(w) and not w.startswith("hydra.")]


def readme_commands() -> list[tuple[str, list[str]]]:
    """(command, overrides) of every ``python -m motionlab.<command>`` in the README (a
    command continued over lines with ``\\`` read as one)."""
    readme = (REPO / "README.md").read_text().replace("\\\n", " ")
    found = [(m[1], overrides_of(m[2])) for m in COMMAND.finditer(readme)]
    assert len(found) >= 10, "the README's commands were not found"
    return found


def readme_switches() -> list[list[str]]:
    """The overrides of every backticked span in the README's switch table."""
    readme = (REPO / "README.md").read_text()
    table = readme[readme.index("| switch |") :].split("\n\n")[0]
    spans = re.findall(r"`([^`]+)`", table)
    found = [overrides_of(span) for span in spans if "=" in span and "+" not in span]
    assert len(found) >= 15, "the README's switch table was not found"
    return found


@pytest.mark.parametrize(("command", "overrides"), readme_commands())
def test_every_readme_command_composes_as_written(command: str, overrides: list[str]) -> None:
    cfg = compose_config(command, *overrides, hydra=True)
    for override in overrides:
        key = OVERRIDE.match(override)[1]
        if "." in key:  # a key, not a group choice: it is set
            assert OmegaConf.select(cfg, key) is not None or override.endswith("=null"), override


@pytest.mark.parametrize("overrides", readme_switches(), ids=" ".join)
def test_every_switch_in_the_readme_table_is_set_without_a_plus(overrides: list[str]) -> None:
    compose_config("train", *overrides)


def test_the_gru_implementation_is_a_key_of_the_model() -> None:
    """``model.impl`` is in the README's switch table: it must not need ``+``."""
    assert compose_config("train", "model.impl=reference").model.impl == "reference"
    assert compose_config("train", "model=seq2seq", "model.impl=fused").model.impl == "fused"


def test_the_data_group_builds_the_data_module_from_its_own_keys(synthetic_folder: Path):
    cfg = compose_config("train", f"data.path={synthetic_folder}", "data=single_action")
    module = instantiate(cfg.data, batch_size=4, seed=3, eval_horizon_ms=400, _convert_="all")
    assert isinstance(module, MotionDataModule)
    assert module.actions == "walking" and module.window_stride == cfg.data.window_stride
    assert module.window_frames == 50 + 10 and module.batch_size == 4 and module.eval_frames == 10


def test_the_eval_group_builds_its_evaluation() -> None:
    cfg = compose_config("evaluate", "eval.protocol=[srnn8,all]", "eval.stride=5")
    evaluation = instantiate(cfg.eval, _convert_="all")
    assert isinstance(evaluation, Evaluation)
    assert evaluation.protocols == ["srnn8", "all"] and evaluation.all_stride == 5
    assert evaluation.bootstrap.resamples == cfg.eval.bootstrap.resamples
    default = instantiate(compose_config("evaluate").eval, _convert_="all")
    assert default.protocols == ["srnn8"] and default.all_stride == 10


@pytest.mark.parametrize(
    ("overrides", "row"),
    [
        (["model=residual", "data=multi_action"], "Residual sup. (MA)"),  # the main job
        (["data=multi_action_unsup"], "Residual unsup. (MA)"),
        (["weights=untied"], "Untied (MA)"),
        (["data=single_action", "data.action=eating", "optim=single_action"], "Residual (SA)"),
        (
            [
                "model=seq2seq",
                "loss=supervised",
                "horizon=1s",
                "data=single_action",
                "optim=single_action",
            ],
            "Zero noise (SA)",
        ),
        (["model=zero_velocity"], "Zero-velocity"),
        # what does not change what is trained does not change the row
        (
            [
                "experiment=residual_sup_ma",
                "trainer.max_steps=10000",
                "seed=2",
                "trainer.precision=bf16-mixed",
                "model.impl=reference",
                "data.allow_missing=true",
            ],
            "Residual sup. (MA)",
        ),
    ],
)
def test_a_run_is_the_row_its_configuration_is(overrides: list[str], row: str) -> None:
    assert row_of(compose_config("train", *overrides)) == row


def test_a_changed_preset_is_no_longer_its_row_and_synthetic_runs_are_marked() -> None:
    assert (
        row_of(compose_config("train", "experiment=residual_sup_ma", "model.hidden_size=8")) is None
    )
    assert row_of(compose_config("train", "experiment=residual_sup_ma", "optim.lr=0.05")) is None
    study = compose_config("train", "experiment=residual_sup_ma", "optim.lr=0.05", "row=mine")
    assert row_of(study) == "mine"
    synthetic = compose_config("train", "experiment=residual_sup_ma", "data=synthetic")
    assert row_of(synthetic) == "Residual sup. (MA) (synthetic data)"
    assert row_of(synthetic) not in paper_rows()


def test_a_study_label_on_a_paper_rows_configuration_is_named_as_ignored(
    caplog: pytest.LogCaptureFixture,
) -> None:
    labelled = compose_config("train", "experiment=residual_sup_ma", "row=mine")
    with caplog.at_level(logging.WARNING, logger="motionlab.config.rows"):
        assert row_of(labelled) == "Residual sup. (MA)"
    assert 'row="mine" ignored' in caplog.text and '"Residual sup. (MA)"' in caplog.text
    caplog.clear()
    with caplog.at_level(logging.WARNING, logger="motionlab.config.rows"):
        row_of(compose_config("train", "experiment=residual_sup_ma"))
    assert not caplog.text
