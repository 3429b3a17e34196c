"""results.json through its schema: a committed file read and written back byte for byte,
the single-protocol layout read as today's, and unreadable files as one line that names
them, in the reader and in the commands."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from motionlab.errors import DataError
from motionlab.evaluation.schema import Results, ResultsError, read_results, write_results
from motionlab.reporting.paper import find_results

REPO = Path(__file__).resolve().parents[2]
COMMITTED = sorted(
    [*(REPO / "results").rglob("results.json"), *(REPO / "benchmarks").rglob("results.json")]
)
#: Committed files in today's layout (a ``protocols`` key) and in the single-protocol one.
TODAYS = [f for f in COMMITTED if '"protocols": {' in f.read_text()]
SINGLE = [f for f in COMMITTED if f not in TODAYS]


def _ids(files: list[Path]) -> list[str]:
    return [str(f.parent.relative_to(REPO)) for f in files]


@pytest.mark.skipif(not TODAYS, reason="no committed results in today's layout")
@pytest.mark.parametrize("file", TODAYS, ids=_ids(TODAYS))
def test_a_committed_file_is_written_back_byte_for_byte(file: Path, tmp_path: Path) -> None:
    text = file.read_text()
    assert read_results(file).to_json() == text
    # and through the writer the commands end with
    [written, _] = write_results(read_results(file), tmp_path)
    assert written.read_text() == text


def test_training_fields_are_written_as_null_beside_their_partners(tmp_path: Path) -> None:
    """A baseline's training fields (no row, no checkpoint) are written as null; an
    evaluation-only file has no training fields at all."""
    scored = {"model": "m", "ms": [80], "protocols": {"p": {"actions": {"walking": {"80": 1.0}}}}}
    trained = {**scored, "row": None, "trained_on": "all", "seed": 0, "step": 0}
    written = json.loads(Results.from_dict({**trained, "checkpoint": None}).to_json())
    assert written["row"] is None and written["checkpoint"] is None
    evaluated = json.loads(Results.from_dict(scored).to_json())
    assert not {"row", "trained_on", "seed", "step", "checkpoint"} & set(evaluated)
    # the first protocol's numbers are repeated at the top level
    assert evaluated["actions"] == {"walking": {"80": 1.0}}


def test_keys_the_schema_does_not_name_are_kept() -> None:
    data = {"model": "m", "ms": [80], "protocols": {"p": {"actions": {}, "note": 1}}, "x": [2]}
    written = json.loads(Results.from_dict(data).to_json())
    assert written["x"] == [2] and written["protocols"]["p"]["note"] == 1


def test_the_single_protocol_layout_is_read_as_the_official_protocol() -> None:
    """Its numbers move under ``protocols``; its per-window errors, kept at every predicted
    frame, are cut to the reported ms (80 ms: the 2nd frame, 160 ms: the 4th)."""
    old = {
        "model": "zero_velocity",
        "protocol": {"name": "srnn-8-windows-euler"},
        "ms": [80, 160],
        "actions": {"walking": {"80": 0.5, "160": 0.7}},
        "average": {"80": 0.5, "160": 0.7},
        "per_window": {"walking": [[0.1, 0.2, 0.3, 0.4], [1.1, 1.2, 1.3, 1.4]]},
        "per_frame": {"walking": [0.6, 0.7, 0.8, 0.9]},
        "missing_actions": [],
    }
    results = Results.from_dict(old)
    assert list(results.protocols) == ["srnn8"]
    official = results.protocols["srnn8"]
    assert official.protocol == {"name": "srnn-8-windows-euler"}
    euler = official.metrics["euler"]
    assert euler.actions == old["actions"] and euler.average == old["average"]
    assert euler.per_window == {"walking": [[0.2, 0.4], [1.2, 1.4]]}
    assert official.windows is None and official.actions_of("mm") is None
    assert results.per_frame_of("euler") == old["per_frame"] == euler.per_frame


@pytest.mark.skipif(not SINGLE, reason="no committed results in the single-protocol layout")
@pytest.mark.parametrize("file", SINGLE, ids=_ids(SINGLE))
def test_a_committed_single_protocol_file_reads(file: Path) -> None:
    data = json.loads(file.read_text())
    official = read_results(file).protocols["srnn8"]
    assert official.actions_of("euler") == data["actions"]
    assert official.actions_of("mm") == data["actions_mm"]
    walking = official.window_errors("euler")["walking"]
    assert walking.shape == (len(data["per_window"]["walking"]), len(data["ms"]))
    assert walking[3, -1] == data["per_window"]["walking"][3][data["ms"][-1] // 40 - 1]


@pytest.mark.parametrize(
    ("text", "said"),
    [
        ("{broken", "not JSON"),
        ("", "not JSON"),
        ("[1, 2]", "not a motionlab results file (a JSON array)"),
        ('{"name": "a package.json"}', "not a motionlab results file (no 'protocols', nor"),
        ('{"ms": [80], "actions": {}}', "not a motionlab results file (no 'model')"),
        ('{"model": "m", "ms": "80", "actions": {}}', "'ms' is not a list of horizons"),
        ('{"model": "m", "ms": [80], "protocols": {}}', "(no protocol scored)"),
        ('{"model": "m", "ms": [80], "protocols": {"p": 3}}', "protocol 'p': not a motionlab"),
        ('{"model": 1, "ms": [80], "actions": {}}', "('model' is a JSON number, not a string)"),
    ],
)
def test_an_unreadable_file_is_one_line_naming_it(tmp_path: Path, text: str, said: str) -> None:
    file = tmp_path / "results.json"
    file.write_text(text)
    with pytest.raises(ResultsError) as raised:
        read_results(file)
    message = str(raised.value)
    assert message.startswith(f"{file}: ") and said in message and "\n" not in message
    assert isinstance(raised.value, DataError)  # the commands' one-line errors


def test_the_report_skips_an_unreadable_file_beside_readable_ones(tmp_path: Path) -> None:
    (tmp_path / "good").mkdir()
    (tmp_path / "good" / "results.json").write_text(
        json.dumps({"model": "m", "ms": [80], "actions": {"walking": {"80": 0.3}}})
    )
    (tmp_path / "bad").mkdir()
    (tmp_path / "bad" / "results.json").write_text("{broken")
    assert [r.file for r in find_results(tmp_path)] == [tmp_path / "good" / "results.json"]


def _broken(folder: Path) -> Path:
    folder.mkdir(parents=True)
    file = folder / "results.json"
    file.write_text('{"model": "m", "ms": [80],')  # cut off mid-write
    return file


def test_compare_names_a_broken_file_in_one_line(tmp_path: Path, cli) -> None:
    broken = _broken(tmp_path / "a")
    done = cli("motionlab.compare", str(tmp_path / "a"), str(tmp_path / "a"))
    assert done.returncode == 2
    [line] = done.stderr.strip().splitlines()  # no traceback
    assert line.startswith(f"error: {broken}: not JSON")


def test_report_of_a_folder_without_results_says_so_in_one_line(tmp_path: Path, cli) -> None:
    (tmp_path / "empty").mkdir()
    for folder, says in (
        (tmp_path / "empty", "no results.json below it"),
        (tmp_path / "nope", "no such folder"),
    ):
        done = cli("motionlab.report", str(folder))
        assert done.returncode == 2
        [line] = done.stderr.strip().splitlines()
        assert line.startswith(f"error: {folder}") and says in line


def test_report_names_the_only_results_file_when_it_is_broken(tmp_path: Path, cli) -> None:
    broken = _broken(tmp_path / "runs" / "job")
    done = cli("motionlab.report", str(tmp_path / "runs"))
    assert done.returncode == 2
    [line] = done.stderr.strip().splitlines()
    assert line.startswith(f"error: {broken}: not JSON")
    assert "no results.json below" not in done.stderr
