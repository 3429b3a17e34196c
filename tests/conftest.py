"""Shared fixtures: synthetic releases in the real file format, and the real data if any."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from omegaconf import DictConfig

from motionlab.data.synthetic import write_synthetic_release

REPO = Path(__file__).resolve().parents[1]
CONF = REPO / "conf"
#: A table sweep's jobs made small: synthetic data, an 8-unit GRU, two steps.
TINY_SWEEP = [
    "data.synthetic=true",
    "model.hidden_size=8",
    "trainer.max_steps=2",
    "trainer.enable_progress_bar=false",
    "eval_horizon_ms=400",
]
#: Where the commands look (MOTIONLAB_H36M, else the README's data/h3.6m.zip), then the
#: shared development copy beside the checkout.
REAL_DATA_PLACES = [
    *([Path(os.environ["MOTIONLAB_H36M"])] if os.environ.get("MOTIONLAB_H36M") else []),
    REPO / "data" / "h3.6m.zip",
    REPO.parent / "shared" / "data" / "h3.6m.zip",
]
REAL_DATA = next((p for p in REAL_DATA_PLACES if p.exists()), REAL_DATA_PLACES[0])


@pytest.fixture(autouse=True, scope="session")
def _private_cache(tmp_path_factory: pytest.TempPathFactory):
    """Every test session gets its own parse cache: tests never read a stale user cache."""
    patch = pytest.MonkeyPatch()
    patch.setenv("MOTIONLAB_CACHE", str(tmp_path_factory.getbasetemp() / "cache"))
    yield
    patch.undo()


@pytest.fixture(scope="session")
def synthetic_folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A small full release (all subjects and actions) as an unpacked folder."""
    return write_synthetic_release(tmp_path_factory.mktemp("release"))


@pytest.fixture(scope="session")
def small_release(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Two actions only: quick to write and read for reader tests."""
    return write_synthetic_release(
        tmp_path_factory.mktemp("small"), actions=("walking", "eating"), frames=360
    )


@pytest.fixture(scope="session")
def real_data() -> Path:
    if not REAL_DATA.exists():
        places = ", ".join(str(p) for p in REAL_DATA_PLACES)
        pytest.skip(f"real Human3.6M data not found at any of {places} (set MOTIONLAB_H36M)")
    return REAL_DATA


def run_module(
    module: str, *arguments: str, cwd: Path | None = None, pythonpath: Path | None = None
) -> subprocess.CompletedProcess:
    """``python -m module arguments...`` as a user runs it, output captured."""
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    if pythonpath is not None:
        env["PYTHONPATH"] = f"{pythonpath}{os.pathsep}{env.get('PYTHONPATH', '')}"
    return subprocess.run(
        [sys.executable, "-m", module, *arguments],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=900,
        env=env,
    )


@pytest.fixture
def cli():
    """:func:`run_module`, for tests that drive the commands."""
    return run_module


@pytest.fixture
def tiny_table(tmp_path: Path):
    """A table preset with the given rows (Table 1's sweep settings), on Hydra's search
    path: returns the overrides that select it."""

    def make(rows: str) -> list[str]:
        extra = tmp_path / "conf"
        (extra / "table").mkdir(parents=True, exist_ok=True)
        (extra / "table" / "tiny.yaml").write_text(
            (REPO / "conf" / "table" / "table1.yaml").read_text().split("    rows:")[0]
            + f"    rows: {rows}\n"
        )
        return [f"hydra.searchpath=[file://{extra}]", "+table=tiny"]

    return make


def compose_config(
    name: str, *overrides: str, run_dir: Path | None = None, hydra: bool = False
) -> DictConfig:
    """The command ``name``'s configuration (``train``, ``evaluate``, ...) with the given
    command-line overrides, composed as the command composes it; ``run_dir`` stands in for
    the run folder Hydra would make, ``hydra`` keeps the ``hydra`` node."""
    extra = [f"paths.run_dir={run_dir}"] if run_dir is not None else []
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return compose(name, overrides=[*extra, *overrides], return_hydra_config=hydra)
