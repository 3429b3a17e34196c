"""A library leaves the user's matplotlib alone: importing motionlab's drawing modules and
drawing with them neither switches the backend the user chose nor brings in pyplot."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

#: In a fresh interpreter (this one's matplotlib may be set up already): the user picks a
#: backend, then imports and draws; the backend must still be theirs afterwards.
SCRIPT = """
import sys
from pathlib import Path

import matplotlib
import numpy as np

matplotlib.use("svg")
from motionlab.drawing.poses import save_strip, skeleton_strip
from motionlab.reporting.across_protocols import plot_protocol_averages
from motionlab.reporting.figures import plot_error_curves, plot_training_curves

out = Path(sys.argv[1])
poses = np.random.default_rng(0).normal(scale=300.0, size=(60, 32, 3))
skeleton_strip(poses[:50], poses[50:], poses[50:])
save_strip(out / "strip.png", poses[:50], poses[50:], poses[50:])
plot_error_curves({"row": {"walking": [1.0, 2.0]}}, ["walking"], out / "curves.png")
plot_training_curves({"row": {80: {100: 1.0, 200: 0.9}}}, out / "training.png")
band = ([80, 160], [1.0, 2.0], ([0.9, 1.8], [1.1, 2.2]), None)
plot_protocol_averages({("srnn8", "euler", "row"): band}, out / "protocols.png")
print(matplotlib.get_backend(), "matplotlib.pyplot" in sys.modules)
"""


def test_drawing_keeps_the_users_backend_and_never_imports_pyplot(tmp_path: Path) -> None:
    env = {**os.environ, "PYTHONPATH": str(REPO), "PYTHONWARNINGS": "ignore"}
    env.pop("MPLBACKEND", None)
    done = subprocess.run(
        [sys.executable, "-c", SCRIPT, str(tmp_path)],
        cwd=REPO,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.split() == ["svg", "False"]
    for name in ("strip.png", "curves.png", "training.png", "protocols.png"):
        assert (tmp_path / name).stat().st_size > 1000, name
