"""The committed reproduction record: RESULTS.md is what ``motionlab.report`` makes of
``results/``, byte for byte, so no number in it can be edited by hand."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from motionlab.reporting.paper import write_report

REPO = Path(__file__).resolve().parents[2]
RECORD = REPO / "results"
#: The paper row the record keeps in fp32, scored under every protocol (results/notes.md).
FP32_ROW = "Residual unsup. (MA)"


def recorded() -> list[Path]:
    return sorted(RECORD.rglob("results.json")) if RECORD.is_dir() else []


@pytest.mark.skipif(not recorded(), reason="no committed record in results/")
def test_every_recorded_run_says_how_it_was_made() -> None:
    for file in recorded():
        results = json.loads(file.read_text())
        made = results["provenance"]
        assert len(made["commit"]) == 40 and made["dirty"] is False, file
        trained = made["command"].startswith("python -m motionlab.train")
        # weights trained elsewhere are scored by the evaluating command
        assert trained or made["command"].startswith("python -m motionlab.evaluate"), file
        for key in ("device", "wall_s", "overrides", "started"):
            assert made[key] not in (None, ""), (file, key)
        if results.get("step") and results["model"] == "siMLPe":  # its own recipe, in full
            assert results["step"] == 40_000 and results["seed"] == 0, file
        elif results.get("step"):  # the paper's trained rows: the record's budget, in
            # bf16-mixed but the one rerun in fp32 for 3D (equal: benchmarks/README.md)
            assert results["step"] == 10_000, file
            fp32 = results["row"] == FP32_ROW
            assert made["precision"] == ("32-true" if fp32 else "bf16-mixed"), file
            assert results["seed"] == 0, file


PRIOR_WALKING = REPO / "benchmarks" / "prior_walking"


@pytest.mark.parametrize(
    ("folder", "markdown"),
    [(RECORD, REPO / "RESULTS.md"), (PRIOR_WALKING, PRIOR_WALKING / "REPORT.md")],
    ids=["RESULTS.md", "prior_walking"],
)
def test_the_committed_report_is_the_report_of_its_runs(
    tmp_path: Path, folder: Path, markdown: Path
) -> None:
    if not list(folder.rglob("results.json")):
        pytest.skip(f"no committed runs in {folder.relative_to(REPO)}")
    # the same layout under tmp_path, so the report's relative figure links come out alike
    made = tmp_path / markdown.relative_to(REPO)
    write_report(folder, out=tmp_path / folder.relative_to(REPO), markdown_path=made)
    assert made.read_text() == markdown.read_text(), (
        f"{markdown.relative_to(REPO)} is stale: python -m motionlab.report "
        f"{folder.relative_to(REPO)} --markdown {markdown.relative_to(REPO)}"
    )
