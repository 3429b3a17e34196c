"""Training end to end on synthetic data: every switch, the schedule, exact resume."""

from __future__ import annotations

import itertools
from pathlib import Path

import pytest
import torch
from conftest import compose_config, quiet_trainer, tiny_forecaster
from omegaconf import DictConfig

from motionlab.config.training_run import train
from motionlab.data.synthetic import write_synthetic_release
from motionlab.evaluate import evaluate

TINY = ["data=synthetic", "model.hidden_size=16", "trainer.enable_progress_bar=false"]


def config(run_dir: Path, *overrides: str, name: str = "train") -> DictConfig:
    return compose_config(name, *overrides, run_dir=run_dir)


@pytest.mark.parametrize(
    ("model", "weights", "loss", "data"),
    list(
        itertools.product(
            ["residual", "seq2seq"],
            ["tied", "untied"],
            ["sampling", "supervised"],
            ["synthetic", "unsup"],
        )
    ),
)
def test_every_switch_trains_and_evaluates(tmp_path: Path, model, weights, loss, data) -> None:
    overrides = [
        *TINY,
        f"model={model}",
        f"weights={weights}",
        f"loss={loss}",
        "trainer.max_steps=2",
        "trainer.val_check_interval=2",
        "eval_horizon_ms=400",
    ]
    if data == "unsup":
        overrides.append("data.one_hot=false")
    results = train(config(tmp_path, *overrides))
    assert results.step == 2
    assert results.model == "_".join([model, weights, loss])
    assert len(results.first.actions_of("euler")) == 15
    assert (tmp_path / "checkpoints" / "last.ckpt").is_file()
    assert list((tmp_path / "tensorboard").glob("events.out.tfevents.*"))


def test_learning_rate_decays_in_steps(tmp_path: Path) -> None:
    cfg = config(
        tmp_path,
        *TINY,
        "trainer.max_steps=5",
        "trainer.val_check_interval=5",
        "optim.scheduler.step_size=2",
        "optim.lr=0.1",
    )
    train(cfg)
    state = torch.load(tmp_path / "checkpoints" / "last.ckpt", weights_only=False)
    assert state["optimizer_states"][0]["param_groups"][0]["lr"] == pytest.approx(0.1 * 0.95**2)
    assert state["hyper_parameters"]["optim"]["optimizer"]["lr"] == 0.1


def final_weights(run_dir: Path) -> dict[str, torch.Tensor]:
    return torch.load(run_dir / "checkpoints" / "last.ckpt", weights_only=False)["state_dict"]


def test_resume_reaches_the_same_weights(tmp_path: Path) -> None:
    # Adam's state and a rate that changes at steps 2 and 4: a resume that lost either
    # (or ignored the checkpoint) would end elsewhere
    common = [*TINY, "trainer.val_check_interval=3", "optim=adam", "optim.scheduler.step_size=2"]
    train(config(tmp_path / "straight", *common, "trainer.max_steps=6"))
    train(config(tmp_path / "first", *common, "trainer.max_steps=3"))
    resumed = train(
        config(
            tmp_path / "second",
            *common,
            "trainer.max_steps=6",
            f"ckpt_path={tmp_path / 'first/checkpoints/last.ckpt'}",
        )
    )
    assert resumed.step == 6
    straight, again = final_weights(tmp_path / "straight"), final_weights(tmp_path / "second")
    assert straight.keys() == again.keys()
    for key in straight:
        assert torch.equal(straight[key], again[key]), key
    # and the stopped run differs, so the comparison can fail
    stopped = final_weights(tmp_path / "first")
    assert not all(torch.equal(stopped[k], straight[k]) for k in straight)


def test_a_prior_work_run_resumed_mid_epoch_reaches_the_same_weights(tmp_path: Path) -> None:
    """ERD's epochs of shuffled strided windows and its input noise: stopped at step 3 of
    a 6-batch epoch and resumed to step 8 (into the next epoch), as a straight run."""
    common = [
        "experiment=erd",
        "data.synthetic=true",
        "data.action=walking",
        "batch_size=4",  # 24 windows: 6 batches an epoch
        "model.encoder_size=8",
        "model.hidden_size=8",
        "model.decoder_sizes=[8,6]",
        "trainer.val_check_interval=100",
        "trainer.enable_progress_bar=false",
        "eval_horizon_ms=400",
    ]
    train(config(tmp_path / "straight", *common, "trainer.max_steps=8"))
    train(config(tmp_path / "first", *common, "trainer.max_steps=3"))
    resumed = config(
        tmp_path / "second",
        *common,
        "trainer.max_steps=8",
        f"ckpt_path={tmp_path / 'first/checkpoints/last.ckpt'}",
    )
    assert train(resumed).step == 8
    straight, again = final_weights(tmp_path / "straight"), final_weights(tmp_path / "second")
    for key in straight:
        assert torch.equal(straight[key], again[key]), key
    stopped = final_weights(tmp_path / "first")
    assert not all(torch.equal(stopped[k], straight[k]) for k in straight)


def test_checkpoint_evaluates_without_training_data(tmp_path: Path) -> None:
    train(config(tmp_path / "run", *TINY, "trainer.max_steps=2", "trainer.val_check_interval=2"))
    test_only = write_synthetic_release(tmp_path / "s5", subjects=(5,))
    cfg = config(
        tmp_path / "eval",
        f"ckpt={tmp_path / 'run/checkpoints/last.ckpt'}",
        f"data.path={test_only}",
        "horizon_ms=1000",
        name="evaluate",
    )
    results = evaluate(cfg)
    assert results.ms == [80, 160, 320, 400, 560, 1000]
    assert len(results.first.actions_of("euler")) == 15
    assert results.trained_on == "all" and results.row is None


@pytest.mark.slow
def test_resume_after_sigkill_matches_an_uninterrupted_run(tmp_path: Path) -> None:
    """Kill a real training process with SIGKILL, resume from its last.ckpt, compare."""
    import os
    import signal
    import subprocess
    import sys
    import time

    common = [
        *TINY,
        "model.hidden_size=8",
        "trainer.val_check_interval=100",
        "trainer.max_steps=400",
        "eval_horizon_ms=400",
        "optim=adam",  # state to lose, and a rate that changes every 50 steps
        "optim.scheduler.step_size=50",
    ]
    train(config(tmp_path / "straight", *common))
    killed_dir = tmp_path / "killed"
    process = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "motionlab.train",
            *common,
            f"paths.run_dir={killed_dir}",
            f"paths.output_dir={tmp_path / 'hydra'}",
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env={**os.environ, "PYTHONWARNINGS": "ignore"},
    )
    deadline = time.time() + 300
    saved = [killed_dir / "checkpoints" / name for name in ("step000100.ckpt", "last.ckpt")]
    while not all(path.exists() for path in saved):  # last.ckpt is written after the step's
        assert process.poll() is None and time.time() < deadline, "no checkpoint appeared"
        time.sleep(0.05)
    os.kill(process.pid, signal.SIGKILL)
    assert process.wait() == -signal.SIGKILL
    stopped = torch.load(killed_dir / "checkpoints" / "last.ckpt", weights_only=False)
    assert 100 <= stopped["global_step"] < 400
    # a save interrupted by the kill leaves only a .partial file, never a torn last.ckpt
    resumed = train(
        config(
            tmp_path / "resumed", *common, f"ckpt_path={killed_dir / 'checkpoints' / 'last.ckpt'}"
        )
    )
    assert resumed.step == 400
    # the resumed segment trained only the steps after the checkpoint's, from its weights
    made = resumed.provenance
    assert made["resumed_from"] == str(killed_dir / "checkpoints" / "last.ckpt")
    first, second = made["segments"]
    assert (first["steps_from"], first["steps_to"]) == (0, stopped["global_step"])
    assert (second["steps_from"], second["steps_to"]) == (stopped["global_step"], 400)
    straight, again = final_weights(tmp_path / "straight"), final_weights(tmp_path / "resumed")
    for key in straight:
        assert torch.equal(straight[key], again[key]), key


def test_gradients_are_clipped_and_the_norm_before_clipping_is_logged() -> None:
    import lightning as L
    from torch.utils.data import DataLoader

    # lr large enough that the update (lr x clip) is far above the rounding of the weights
    width, lr, clip = 6, 10.0, 1e-3
    module = tiny_forecaster(width, lr)

    class Watch(L.Callback):
        def on_before_optimizer_step(self, trainer, pl_module, optimizer) -> None:
            grads = [p.grad for p in pl_module.parameters()]
            self.norm = torch.linalg.vector_norm(torch.cat([g.flatten() for g in grads]))
            self.before = [p.detach().clone() for p in pl_module.parameters()]

    watch = Watch()
    trainer = quiet_trainer(max_steps=1, gradient_clip_val=clip, callbacks=[watch])
    torch.manual_seed(0)
    trainer.fit(module, DataLoader([torch.randn(4, 60, width)], batch_size=None))
    logged = trainer.callback_metrics["train/grad_norm"]
    assert watch.norm > 10 * clip  # so that clipping had work to do
    assert torch.allclose(logged, watch.norm, rtol=1e-5)
    update = torch.cat(
        [(b - p.detach()).flatten() for b, p in zip(watch.before, module.parameters(), strict=True)]
    )
    assert torch.linalg.vector_norm(update).item() == pytest.approx(lr * clip, rel=1e-4)


def test_a_finished_run_run_again_touches_nothing(tmp_path: Path, command) -> None:
    """The same run folder again (a sweep re-run, or hydra.run.dir= by hand): one line says
    the job is done; its results, checkpoints and curves are left exactly as they were."""
    run = tmp_path / "run"
    overrides = [
        *TINY,
        "model.hidden_size=8",
        "trainer.max_steps=2",
        "trainer.val_check_interval=2",
        f"hydra.run.dir={run}",
    ]
    first = command("motionlab.train", *overrides)
    assert first.returncode == 0, first.stderr[-2000:]
    kept = [p for p in run.rglob("*") if p.is_file() and ".hydra" not in p.parts]
    kept = [p for p in kept if p.suffix != ".log"]
    before = {p: (p.read_bytes(), p.stat().st_mtime_ns) for p in kept}
    assert run / "results.json" in before

    again = command("motionlab.train", *overrides)
    assert again.returncode == 0, again.stderr[-2000:]
    said = [line for line in again.stdout.splitlines() if line.strip()]
    assert said == [f"{run}: finished (its results.json is there), nothing to do"], said
    assert {p: (p.read_bytes(), p.stat().st_mtime_ns) for p in kept} == before


def test_a_checkpoint_of_a_partial_copy_is_scored_as_its_run_read_the_data(tmp_path: Path) -> None:
    release = write_synthetic_release(tmp_path / "release")
    (release / "S5" / "directions_1.txt").unlink()  # a partial copy: one test recording gone
    run_dir = tmp_path / "run"
    train(
        config(
            run_dir,
            *TINY,
            f"data.path={release}",
            "data.synthetic=false",
            "data.allow_missing=true",
            "trainer.max_steps=2",
            "trainer.val_check_interval=2",
            "eval_horizon_ms=400",
        )
    )
    checkpoint = run_dir / "checkpoints" / "last.ckpt"
    # evaluated without data.allow_missing: the checkpoint says its run allowed it
    scored = evaluate(
        compose_config(
            "evaluate",
            f"ckpt={checkpoint}",
            f"data.path={release}",
            "horizon_ms=400",
            run_dir=tmp_path / "eval",
        )
    )
    assert scored.missing_actions == ["directions"]
    assert "S5/directions_1.txt" in " ".join(scored.missing_recordings)
