"""Shared fixtures: synthetic releases in the real file format, and the real data if any."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from motionlab.data.synthetic import write_synthetic_release

REPO = Path(__file__).resolve().parents[1]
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
