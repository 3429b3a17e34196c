"""A model in 3D end to end: siMLPe trains through the same command, its weights load into
the evaluating command, and the report sets it beside the baselines in MPJPE, with a dash
where the Euler error does not apply."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import torch

from motionlab.evaluation.schema import read_results
from motionlab.reporting.paper import write_report

TINY_SIMLPE = [
    "experiment=simlpe",
    "data.synthetic=true",
    "data.actions=[walking,eating]",
    "model.blocks=2",
    "batch_size=8",
    "data.window_stride=50",
    "trainer.max_steps=3",
    "trainer.val_check_interval=3",
    "trainer.enable_progress_bar=false",
    "eval.protocol=[srnn8,random256]",
]


def test_a_3d_model_trains_loads_its_weights_and_is_reported(tmp_path: Path, cli) -> None:
    out = tmp_path / "outputs"
    trained = cli("motionlab.train", *TINY_SIMLPE, f"paths.output_dir={out}", cwd=tmp_path)
    assert trained.returncode == 0, trained.stderr[-3000:]
    # the run's own results (its other checkpoint rules lie below it, in selection/)
    [run] = [p.parent for p in (out / "train").rglob("results.json") if "selection" not in p.parts]
    results = read_results(run / "results.json")
    assert results.step == 3 and results.first.actions_of("euler") is None  # no Euler angles
    assert "Euler-angle error (srnn8): — (a model in 3D positions" in trained.stdout
    assert set(results.protocols) == {"srnn8", "random256"}
    # the average is the mean over the actions, by hand; each action's, the mean of its
    # 256 windows' own errors
    random256 = results.protocols["random256"]
    by_hand = sum(v["1000"] for v in random256.actions_of("mpjpe").values()) / 2
    assert random256.average_of("mpjpe")["1000"] == pytest.approx(by_hand, rel=1e-9)
    for action, windows in random256.window_errors("mpjpe").items():
        assert len(windows) == 256
        assert random256.actions_of("mpjpe")[action]["1000"] == pytest.approx(
            windows[:, -1].mean(), abs=0.01
        )

    # the run's weights, as a plain state dict, scored by the evaluating command
    state = torch.load(run / "checkpoints" / "last.ckpt", weights_only=False)["state_dict"]
    weights = tmp_path / "mine.pth"
    torch.save({k.removeprefix("model."): v for k, v in state.items()}, weights)
    scored = cli(
        "motionlab.evaluate",
        "model=simlpe",
        "model.blocks=2",
        f"model.weights={weights}",
        "data.synthetic=true",
        "data.actions=[walking,eating]",
        "data.train_subjects=[1,6,7,8,9]",  # the run's statistics, so the same numbers
        "eval.protocol=[srnn8,random256]",
        f"paths.output_dir={out}",
        cwd=tmp_path,
    )
    assert scored.returncode == 0, scored.stderr[-3000:]
    [evaluated] = [read_results(p) for p in (out / "evaluate").rglob("results.json")]
    assert evaluated.model == "siMLPe (mine.pth)"
    for action, values in results.first.actions_of("mpjpe").items():  # the same weights
        assert evaluated.first.actions_of("mpjpe")[action] == pytest.approx(values, rel=1e-6)

    baseline = cli(
        "motionlab.evaluate",
        "model=zero_velocity",
        "data.synthetic=true",
        "data.actions=[walking,eating]",
        "eval.protocol=[srnn8,random256]",
        f"hydra.run.dir={out}/zero_velocity",
        cwd=tmp_path,
    )
    assert baseline.returncode == 0, baseline.stderr[-3000:]
    write_report(out)
    report = (out / "report.md").read_text()
    field = report.split("## 3D, as the field reports it")[1].split("\n## ")[0]
    assert "| siMLPe (synthetic data) | walking |" in field
    assert "| Zero-velocity (synthetic data) | average (2) |" in field
    assert "siMLPe (*published*)" in field.split("### random256")[1]
    assert "(*published*)" not in field.split("### random256")[0]  # srnn8: no such numbers
    euler = report.split("### srnn8: Euler-angle error")[1].split("###")[0]
    assert "| siMLPe (synthetic data) | average | — |" in euler
    assert "no Euler angles" in euler
    assert "average MPJPE (mm) at 400 ms" in report
    csv_rows = (out / "protocols.csv").read_text()
    assert "random256,mpjpe,siMLPe (synthetic data),walking,80," in csv_rows
    assert json.loads((run / "results.json").read_text())["row"] is None
