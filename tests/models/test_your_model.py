"""The forecaster contract end to end: a model that is not the paper's trains, evaluates and
reports from the command line, and bad configuration values stop with one line."""

from __future__ import annotations

import csv
import json
import sys
import textwrap
from pathlib import Path

import pytest
import torch

from motionlab.errors import ConfigError
from motionlab.training.forecaster_config import build_forecaster

QUICK = [
    "data=synthetic",
    "trainer.max_steps=4",
    "trainer.val_check_interval=4",
    "trainer.enable_progress_bar=false",
    "eval_horizon_ms=400",
]

#: A user's own forecaster, outside the package, in raw exp-map space, no base class.
USER_MODULE = '''
import torch
from torch import nn


class DampedVelocity(nn.Module):
    """Continue the last velocity, damped by a learned factor per column."""

    space = "expmap"

    def __init__(self, input_size, initial=0.5):
        super().__init__()
        self.input_size = input_size
        self.decay = nn.Parameter(torch.full((input_size,), float(initial)))

    name = "damped_velocity"

    def forward(self, observed, future_frames, targets=None):
        assert observed.shape[-1] == self.input_size == 99, observed.shape
        velocity, frame, frames = observed[:, -1] - observed[:, -2], observed[:, -1], []
        for _ in range(future_frames):
            velocity = velocity * self.decay
            frame = frame + velocity
            frames.append(frame)
        return torch.stack(frames, 1)
'''


def only_results(folder: Path) -> dict:
    [found] = list(folder.rglob("results.json"))
    return json.loads(found.read_text())


def test_the_example_model_trains_evaluates_and_reports(tmp_path: Path, command) -> None:
    out = tmp_path / "outputs"
    done = command(
        "motionlab.train",
        "model=velocity_mlp",
        "optim=adam",
        f"paths.output_dir={out}",
        *QUICK,
        cwd=tmp_path,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    trained = only_results(out / "train")
    assert trained["model"] == "velocity_mlp_10" and trained["step"] == 4
    assert trained["config"]["optim"]["optimizer"]["_target_"] == "torch.optim.Adam"
    [checkpoint] = list((out / "train").rglob("last.ckpt"))
    [curves] = list((out / "train").rglob("validation.csv"))  # the in-training evaluation
    assert "walking" in curves.read_text()

    done = command(
        "motionlab.evaluate",
        f"ckpt={checkpoint}",
        "data.synthetic=true",
        "horizon_ms=400",
        f"paths.output_dir={tmp_path / 'eval'}",
        cwd=tmp_path,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    evaluated = only_results(tmp_path / "eval")
    # the checkpoint's evaluation is the training run's final evaluation
    assert evaluated["actions"]["walking"] == pytest.approx(trained["actions"]["walking"])

    done = command("motionlab.report", str(out), cwd=tmp_path)
    assert done.returncode == 0, done.stderr[-3000:]
    with (out / "report.csv").open() as handle:
        own = "velocity_mlp_10 (synthetic data)"  # a synthetic run: marked, not the paper's
        rows = [r for r in csv.DictReader(handle) if r["row"] == own]
    walking_80 = next(r for r in rows if r["action"] == "walking" and r["ms"] == "80")
    assert float(walking_80["ours"]) == pytest.approx(trained["actions"]["walking"]["80"], abs=1e-4)


def test_a_model_from_the_users_own_module(tmp_path: Path, command) -> None:
    """Not in the package, no base class, raw exp-map space: the framework converts."""
    (tmp_path / "userpkg").mkdir()
    (tmp_path / "userpkg" / "__init__.py").write_text(textwrap.dedent(USER_MODULE))
    out = tmp_path / "outputs"
    done = command(
        "motionlab.train",
        "model=custom",
        "model._target_=userpkg.DampedVelocity",
        "+model.initial=0.9",
        "optim=adamw",
        f"paths.output_dir={out}",
        *QUICK,
        cwd=tmp_path,
        pythonpath=tmp_path,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    results = only_results(out / "train")
    assert results["model"] == "damped_velocity" and results["step"] == 4
    [checkpoint] = list((out / "train").rglob("last.ckpt"))
    state = torch.load(checkpoint, weights_only=False)
    # it learned in its own space: the decay moved from its initial value
    assert not torch.allclose(state["state_dict"]["model.decay"], torch.tensor(0.9))
    assert state["hyper_parameters"]["model"]["_target_"] == "userpkg.DampedVelocity"


def test_a_factory_function_and_its_declared_space() -> None:
    def make(input_size: int, scale: float = 1.0) -> torch.nn.Module:
        return torch.nn.Linear(input_size, input_size)

    make.space = "euler"  # type: ignore[attr-defined]
    sys.modules[__name__].make_factory = make  # importable by dotted path
    model, input_size = build_forecaster({"_target_": f"{__name__}.make_factory"}, 69)
    assert input_size == 99 and model.in_features == 99
    assert model.space == "euler"  # what evaluation reads from the instance
    model, input_size = build_forecaster({"_target_": "motionlab.models.Seq2SeqGRU"}, 69)
    assert input_size == 69


class PartsAware(torch.nn.Module):
    """Asks which raw column each of its input columns is."""

    def __init__(self, input_size: int, raw_columns: list[int]) -> None:
        super().__init__()
        self.input_size, self.raw_columns = input_size, raw_columns


class PartsAwareExpmap(PartsAware):
    space = "expmap"


def test_a_model_that_asks_gets_the_raw_column_of_each_input_column() -> None:
    kept = [3, 4, 7, 20]
    target = {"_target_": f"{__name__}.PartsAware"}
    model, input_size = build_forecaster(target, 4 + 2, raw_columns=kept)
    assert model.raw_columns == kept and input_size == 6  # two label columns after them
    model, _ = build_forecaster({"_target_": f"{__name__}.PartsAwareExpmap"}, 6, kept)
    assert model.raw_columns == list(range(99))  # the raw space holds every column
    with pytest.raises(ConfigError, match="raw columns"):
        build_forecaster(target, 6)
    # a model that does not ask is not given them
    model, _ = build_forecaster({"_target_": "motionlab.models.Seq2SeqGRU"}, 6, kept)
    assert not hasattr(model, "raw_columns")


def test_a_wrong_space_or_constructor_is_a_config_error() -> None:
    class Bad(torch.nn.Module):
        space = "quaternion"

        def __init__(self, input_size: int) -> None:
            super().__init__()

    sys.modules[__name__].BadSpace = Bad
    with pytest.raises(ConfigError, match="space must be one of normalized, expmap, euler"):
        build_forecaster({"_target_": f"{__name__}.BadSpace"}, 10)
    with pytest.raises(ConfigError, match="unexpected keyword argument 'depth'"):
        build_forecaster({"_target_": "motionlab.models.examples.VelocityMLP", "depth": 3}, 10)


@pytest.mark.parametrize(
    ("module", "override", "named"),
    [
        ("motionlab.train", "optim.lr=-1", "optim.lr"),
        ("motionlab.train", "model.hidden_size=-5", "model.hidden_size"),
        ("motionlab.train", "trainer.max_steps=abc", "trainer.max_steps"),
        ("motionlab.train", "eval_horizon_ms=30", "eval_horizon_ms"),
        ("motionlab.train", "data.train_subjects=[1,5]", "data.train_subjects"),
        ("motionlab.train", "data.train_subjects=7", "data.train_subjects"),
        ("motionlab.train", "model._target_=nowhere.Model", "model._target_"),
        ("motionlab.train", "ckpt_path=CORRUPT", "ckpt_path"),
        ("motionlab.evaluate", "ckpt=CORRUPT", "ckpt"),
    ],
)
def test_a_bad_value_is_one_line_and_writes_nothing(
    tmp_path: Path, command, module: str, override: str, named: str
) -> None:
    """Each value in this process (the command's own code, no interpreter start-up)."""
    stops_with_one_line(command, tmp_path, module, override, named)


def test_a_bad_value_from_the_shell_is_one_line_and_writes_nothing(tmp_path: Path, cli) -> None:
    """One of them through ``python -m`` itself: a new interpreter prints nothing more."""
    stops_with_one_line(cli, tmp_path, "motionlab.train", "optim.lr=-1", "optim.lr")


def stops_with_one_line(run, tmp_path: Path, module: str, override: str, named: str) -> None:
    corrupt = tmp_path / "broken.ckpt"
    corrupt.write_bytes(b"PK\x03\x04 this is not a checkpoint")
    out = tmp_path / "outputs"
    done = run(
        module,
        "data=synthetic",
        f"paths.output_dir={out}",
        override.replace("CORRUPT", str(corrupt)),
        cwd=tmp_path,
    )
    assert done.returncode == 2
    lines = [line for line in done.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith(f"error: {named}"), done.stderr
    assert "Traceback" not in done.stdout + done.stderr
    assert not out.exists() or not any(out.rglob("*")), list(out.rglob("*"))
