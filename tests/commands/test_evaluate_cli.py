"""``python -m motionlab.evaluate``: the table, results.json/.csv, and clear errors."""

from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import compose_config
from field_kinematics import field_positions

from motionlab.evaluate import evaluate


def run_cli(*overrides: str, cwd: Path) -> subprocess.CompletedProcess:
    return run_cli_module("motionlab.evaluate", *overrides, cwd=cwd)


def run_cli_module(module: str, *overrides: str, cwd: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    return subprocess.run(
        [sys.executable, "-m", module, *overrides],
        cwd=cwd,
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
    )


def test_compose_and_evaluate_running_average(synthetic_folder: Path, tmp_path: Path) -> None:
    cfg = compose_config(
        "evaluate",
        "model=running_average",
        "model.frames=4",
        f"data.path={synthetic_folder}",
        f"paths.run_dir={tmp_path}",
    )
    results = evaluate(cfg).to_dict()  # as its results.json holds it
    assert results["model"] == "running_average_4"
    assert results["ms"] == [80, 160, 320, 400, 560, 1000]
    assert len(results["actions"]) == 15 and results["missing_actions"] == []
    for m in results["ms"]:
        mean = sum(v[str(m)] for v in results["actions"].values()) / 15
        assert results["average"][str(m)] == pytest.approx(mean)
    assert len(results["per_frame"]["walking"]) == 25


def test_cli_writes_table_json_and_csv(tmp_path: Path, command) -> None:
    from motionlab.data.synthetic import write_synthetic_release

    path = write_synthetic_release(tmp_path / "data", skip=["S5/waiting_1"])
    done = command(
        "motionlab.evaluate",
        "model=zero_velocity",
        f"data.path={path}",
        "data.allow_missing=true",
        f"paths.output_dir={tmp_path / 'out'}",
        "horizon_ms=400",
        cwd=tmp_path,
    )
    assert done.returncode == 0, done.stderr
    assert "walking" in done.stdout and "(no test recordings)" in done.stdout
    [json_file] = list((tmp_path / "out").rglob("results.json"))
    results = json.loads(json_file.read_text())
    assert results["ms"] == [80, 160, 320, 400]
    assert results["missing_actions"] == ["waiting"]
    assert results["missing_recordings"] == ["S5/waiting_1.txt"]
    assert set(results["actions"]["walking"]) == {"80", "160", "320", "400"}
    rows = list(csv.reader((json_file.parent / "results.csv").open()))
    assert rows[0] == ["model", "protocol", "metric", "action", "bound", "80", "160", "320", "400"]
    assert ["zero_velocity", "srnn8", "euler", "waiting", "mean", "", "", "", ""] in rows
    walking = {r[4]: [float(v) for v in r[5:]] for r in rows if r[2:4] == ["euler", "walking"]}
    walking = {b: walking[b] for b in ("low", "mean", "high")}
    assert walking["mean"] == pytest.approx([results["actions"]["walking"][m] for m in rows[0][5:]])
    assert all(lo <= mean <= hi for lo, mean, hi in zip(*walking.values(), strict=True))


def test_cli_missing_data_is_one_clear_line(tmp_path: Path) -> None:
    done = run_cli("data.path=/no/such/h3.6m.zip", f"paths.output_dir={tmp_path}", cwd=tmp_path)
    assert done.returncode == 2
    assert "error: /no/such/h3.6m.zip: no such file or folder" in done.stderr
    assert "Traceback" not in done.stderr


MOVING = [2, 3, 4, 5, 7, 8, 9, 10, 12, 13, 14, 15, 17, 18, 19, 21, 22, 25, 26, 27, 29, 30]


def zero_velocity_mm_by_hand(dataset: Path, action: str, ms: int) -> float:
    """Zero-velocity's 3D error without the project's code: subject 5's two recordings
    read as text and kept at 25 fps, the official 8 starts (a fresh RandomState(1234567890),
    subactions alternating, ``randint(16, T - 150)``), the last observed pose held, the
    mean distance of the 22 moving joints through the tests' transcription of later work's
    kinematics (global translation and rotation unused)."""
    tracks = []
    for subaction in (1, 2):
        raw = np.loadtxt(dataset / "S5" / f"{action}_{subaction}.txt", delimiter=",")[::2]
        tracks.append(field_positions(raw))
    rng, frame, errors = np.random.RandomState(1234567890), ms // 40 - 1, []
    for k in range(8):
        track = tracks[k % 2]
        start = rng.randint(16, len(track) - 150)
        held, truth = track[start + 49, MOVING], track[start + 50 + frame, MOVING]
        errors.append(np.linalg.norm(held - truth, axis=-1).mean())
    return float(np.mean(errors))


def test_results_carry_the_3d_error_beside_the_euler_error(
    synthetic_folder: Path, tmp_path: Path
) -> None:
    overrides = [
        "model=zero_velocity",
        f"data.path={synthetic_folder}",
        f"paths.run_dir={tmp_path}",
    ]
    cfg = compose_config("evaluate", *overrides)
    results = evaluate(cfg).to_dict()  # as its results.json holds it
    assert set(results["actions_mm"]) == set(results["actions"])
    assert len(results["per_frame_mm"]["walking"]) == 25
    for ms in (80, 400, 1000):  # the protocol's number, and the same computed by hand
        expected = zero_velocity_mm_by_hand(synthetic_folder, "walking", ms)
        assert results["actions_mm"]["walking"][str(ms)] == pytest.approx(expected, abs=1e-3)
    assert "22 moving joints" in results["protocol"]["metric_mm"]


def test_visualize_writes_strip_and_animation(
    synthetic_folder: Path, tmp_path: Path, command
) -> None:
    done = command(
        "motionlab.visualize",
        "model=zero_velocity",
        "action=eating",
        f"data.path={synthetic_folder}",
        f"paths.output_dir={tmp_path}",
        "horizon_ms=400",
        cwd=tmp_path,
    )
    assert done.returncode == 0, done.stderr
    [strip] = list(tmp_path.rglob("strip_eating_0.png"))
    [gif] = list(tmp_path.rglob("animation_eating_0.gif"))
    from PIL import Image

    with Image.open(gif) as image:
        assert image.n_frames == 50 + 10
    assert strip.stat().st_size > 0
