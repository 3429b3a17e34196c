"""Resuming is the run's: its own configuration, its own folder, and no silent change."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from omegaconf import OmegaConf

from motionlab.config.resume import started_as

TINY = [
    "data=synthetic",
    "model.hidden_size=8",
    "trainer.val_check_interval=2",
    "trainer.enable_progress_bar=false",
    "eval_horizon_ms=400",
]


def first_run(tmp_path: Path, cli, *overrides: str) -> Path:
    """A tiny run into ``tmp_path/run``, finished: the run the tests resume."""
    run = tmp_path / "run"
    done = cli("motionlab.train", *TINY, *overrides, f"hydra.run.dir={run}", cwd=tmp_path)
    assert done.returncode == 0, done.stderr[-2000:]
    return run


@pytest.mark.slow
def test_a_resumed_run_keeps_its_model_and_folder(tmp_path: Path, cli) -> None:
    """``model=seq2seq`` (no residual) resumed with the README's command and no model
    switch: the run goes on as seq2seq, in its folder, its earlier results kept."""
    run = first_run(tmp_path, cli, "model=seq2seq", "trainer.max_steps=4")
    assert json.loads((run / "results.json").read_text())["step"] == 4

    again = cli(
        "motionlab.train",
        f"ckpt_path={run}/checkpoints/last.ckpt",
        "trainer.max_steps=6",
        cwd=tmp_path,
    )
    assert again.returncode == 0, again.stderr[-2000:]
    results = json.loads((run / "results.json").read_text())
    assert results["step"] == 6 and results["config"]["model"]["residual"] is False
    assert results["config"]["trainer"]["max_steps"] == 6
    assert json.loads((run / "results-step4.json").read_text())["step"] == 4
    assert not (tmp_path / "outputs").exists() or not any((tmp_path / "outputs").rglob("*.ckpt"))
    assert len(list((run / "tensorboard").glob("events.*"))) == 2  # one run, two sessions


def test_an_override_that_changes_what_is_trained_is_refused(tmp_path: Path, command) -> None:
    run = first_run(tmp_path, command, "model=seq2seq", "trainer.max_steps=2")
    before = (run / "results.json").read_bytes()

    refused = command("motionlab.train", f"ckpt_path={run}", "model=residual", cwd=tmp_path)
    assert refused.returncode == 2
    [line] = refused.stderr.strip().splitlines()
    assert "model=residual" in line and "cannot change" in line and str(run) in line
    # the run's own value typed again is no change
    same = command(
        "motionlab.train",
        f"ckpt_path={run}",
        "model=seq2seq",
        "model.hidden_size=8",
        "data=synthetic",
        "trainer.max_steps=3",
        cwd=tmp_path,
    )
    assert same.returncode == 0, same.stderr[-2000:]
    results = json.loads((run / "results.json").read_text())
    assert results["step"] == 3
    assert (run / "results-step2.json").read_bytes() == before
    # the provenance lists both segments, the second from the checkpoint's step
    made = results["provenance"]
    assert made["resumed_from"].endswith("checkpoints/last.ckpt")
    first, second = made["segments"]
    assert (first["steps_from"], first["steps_to"]) == (0, 2)
    assert (second["steps_from"], second["steps_to"]) == (2, 3)
    assert first["started"] < second["started"] or first["started"] == second["started"]
    assert made["wall_s"] == round(first["wall_s"] + second["wall_s"], 1)
    assert {first["precision"], second["precision"]} == {"32-true"}


@pytest.mark.slow
def test_the_resumed_progress_bar_counts_the_runs_steps(tmp_path: Path, cli) -> None:
    """Total ``max_steps``, position the global step: a run resumed at 4 of 6 counts on
    from there to 6/6, not from zero."""
    run = first_run(tmp_path, cli, "trainer.max_steps=4")
    again = cli(
        "motionlab.train",
        f"ckpt_path={run}",
        "trainer.max_steps=6",
        "trainer.enable_progress_bar=true",
        cwd=tmp_path,
    )
    assert again.returncode == 0, again.stderr[-2000:]
    shown = again.stdout + again.stderr  # wherever tqdm writes
    bars = [part for part in shown.replace("\n", "\r").split("\r") if part.startswith("Training")]
    # (Lightning draws 0/? and 0/6 before the restored step is known)
    counted = [bar for bar in bars if "/6 " in bar and " 0/6 " not in bar]
    assert counted and " 6/6 " in counted[-1], bars
    assert " 5/6 " in counted[0] or " 4/6 " in counted[0], bars  # from the restored step
    assert not any(" 1/6 " in bar for bar in counted), bars  # not from zero


def test_a_resumed_run_is_recorded_and_described_as_the_run_it_continues(
    tmp_path: Path, command
) -> None:
    """Resumed with nothing but its folder, a run keeps its preset's record folder and says
    which command began it (the resume's own command line names no preset)."""
    began = ["experiment=residual_sup_ma", *TINY, "trainer.max_steps=4"]
    run = tmp_path / "run"
    done = command("motionlab.train", *began, f"hydra.run.dir={run}", cwd=tmp_path)
    assert done.returncode == 0, done.stderr[-2000:]
    record = tmp_path / "record"
    again = command(
        "motionlab.train",
        f"ckpt_path={run}",
        "trainer.max_steps=6",
        f"record={record}",
        cwd=tmp_path,
    )
    assert again.returncode == 0, again.stderr[-2000:]
    assert [p.parent.relative_to(record) for p in record.rglob("results.json")] == [
        Path("residual_sup_ma/6_fp32/seed0")  # its row, steps, precision and seed
    ]
    made = json.loads((record / "residual_sup_ma/6_fp32/seed0/results.json").read_text())[
        "provenance"
    ]
    assert made["started_as"] == " ".join(["python -m motionlab.train", *began])  # hydra.* aside
    # the run's folder and the record named without this machine's paths
    assert made["command"] == (
        "python -m motionlab.train ckpt_path=<run> trainer.max_steps=6 record=<elsewhere>/record"
    )


def test_a_sweep_jobs_folder_resumed_keeps_its_job_name_and_a_bare_checkpoint_has_none(
    tmp_path: Path,
) -> None:
    run = tmp_path / "sweep" / "residual_sa" / "walking" / "seed0" / "optim.lr=0.005"
    (run / ".hydra").mkdir(parents=True)
    (run / ".hydra" / "config.yaml").write_text("seed: 0\n")
    (run / ".hydra" / "overrides.yaml").write_text("- experiment=residual_sa\n- optim.lr=0.005\n")
    (run / ".hydra" / "hydra.yaml").write_text(
        "hydra:\n  mode: MULTIRUN\n  sweep:\n    subdir: residual_sa/walking/seed0/optim.lr=0.005\n"
        "  runtime:\n    choices:\n      experiment: residual_sa\n"
    )
    began = started_as(OmegaConf.create({"ckpt_path": str(run)}))
    assert began is not None and began.sweep_job == "residual_sa/walking/seed0/optim.lr=0.005"
    assert began.overrides == ["experiment=residual_sa", "optim.lr=0.005"]
    bare = tmp_path / "elsewhere" / "model.ckpt"
    assert started_as(OmegaConf.create({"ckpt_path": str(bare)})) is None
    assert started_as(OmegaConf.create({"ckpt_path": None})) is None
