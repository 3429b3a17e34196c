"""The committed reproduction record: RESULTS.md is what ``motionlab.report`` makes of
``results/``, byte for byte, so no number in it can be edited by hand."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from motionlab.report import write_report

REPO = Path(__file__).resolve().parents[1]
RECORD = REPO / "results"


def recorded() -> list[Path]:
    return sorted(RECORD.rglob("results.json")) if RECORD.is_dir() else []


@pytest.mark.skipif(not recorded(), reason="no committed record in results/")
def test_results_md_is_the_report_of_the_record(tmp_path: Path) -> None:
    markdown = tmp_path / "RESULTS.md"
    write_report(RECORD, out=tmp_path / "results", markdown_path=markdown)
    assert markdown.read_text() == (REPO / "RESULTS.md").read_text(), (
        "RESULTS.md is stale: python -m motionlab.report results --markdown RESULTS.md"
    )


@pytest.mark.skipif(not recorded(), reason="no committed record in results/")
def test_every_recorded_run_says_how_it_was_made() -> None:
    for file in recorded():
        results = json.loads(file.read_text())
        made = results["provenance"]
        assert len(made["commit"]) == 40 and made["dirty"] is False, file
        assert made["command"].startswith("python -m motionlab.train"), file
        for key in ("device", "wall_s", "overrides", "started"):
            assert made[key] not in (None, ""), (file, key)
        if results["step"]:  # trained rows: the record's budget
            assert results["step"] == 10_000 and made["precision"] == "bf16-mixed", file
            assert results["seed"] == 0, file


PRIOR_WALKING = REPO / "benchmarks" / "prior_walking"


@pytest.mark.skipif(
    not list(PRIOR_WALKING.rglob("results.json")), reason="no prior-work walking runs"
)
def test_the_prior_work_walking_report_is_the_report_of_its_runs(tmp_path: Path) -> None:
    markdown = tmp_path / "prior" / "REPORT.md"
    write_report(PRIOR_WALKING, out=tmp_path / "prior", markdown_path=markdown)
    assert markdown.read_text() == (PRIOR_WALKING / "REPORT.md").read_text(), (
        "REPORT.md is stale: python -m motionlab.report benchmarks/prior_walking "
        "--markdown benchmarks/prior_walking/REPORT.md"
    )
