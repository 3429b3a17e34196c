"""Reading the release: zip and folder agree, every bad input names its file and line."""

from __future__ import annotations

import hashlib
import logging
import zipfile
from pathlib import Path

import numpy as np
import pytest

from motionlab.data import DataError, SequenceId, load_motion_data
from motionlab.data import reader as reader_module
from motionlab.data.release import load_recordings
from motionlab.data.synthetic import synthetic_recording, write_synthetic_release

WALK = SequenceId(1, "walking", 1)
GOOD_LINE = ",".join(["0.1"] * 99)


def snapshot(folder: Path) -> dict[str, str]:
    return {
        str(p): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


def one_file_release(tmp_path: Path, text: str) -> Path:
    file = tmp_path / "dataset" / "S1" / "walking_1.txt"
    file.parent.mkdir(parents=True)
    file.write_text(text)
    return tmp_path / "dataset"


def test_zip_and_folder_give_identical_arrays(small_release: Path, tmp_path: Path) -> None:
    zipped = write_synthetic_release(
        tmp_path, actions=("walking", "eating"), frames=360, as_zip=True
    )
    a = load_motion_data(small_release, actions=["walking", "eating"], one_hot=False)
    b = load_motion_data(zipped, actions=["walking", "eating"], one_hot=False)
    assert a.train.keys() == b.train.keys() and len(a.train) == 24
    for key in a.train:
        assert np.array_equal(a.train[key], b.train[key])
    assert np.array_equal(a.normalization.mean, b.normalization.mean)


def test_parsed_values_are_the_file_values(small_release: Path) -> None:
    rec = load_recordings(small_release, [WALK])
    expected = np.round(synthetic_recording(WALK, 360), 7).astype(np.float32)
    assert rec.sequences[WALK].dtype == np.float32
    assert np.array_equal(rec.sequences[WALK], expected)


def test_any_parent_folder_of_the_dataset_works(small_release: Path) -> None:
    parent = small_release.parent.parent  # the folder holding h3.6m/dataset/S1
    assert load_recordings(parent, [WALK]).sequences[WALK].shape == (360, 99)


def test_missing_path(tmp_path: Path) -> None:
    with pytest.raises(DataError, match="no such file or folder.*data.path"):
        load_recordings(tmp_path / "nowhere.zip", [WALK])


def test_folder_without_recordings(tmp_path: Path) -> None:
    with pytest.raises(DataError, match="no recordings"):
        load_recordings(tmp_path, [WALK])


def test_missing_files_are_all_listed(tmp_path: Path) -> None:
    skip = ["S5/walking_2", "S7/eating_1", "S9/walking_1"]
    path = write_synthetic_release(tmp_path, actions=("walking", "eating"), frames=360, skip=skip)
    with pytest.raises(DataError) as info:
        load_motion_data(path, actions=["walking", "eating"], one_hot=False)
    message = str(info.value)
    assert "3 of 28" in message and "allow_missing" in message
    for name in skip:
        assert name in message


def test_allow_missing_skips_with_one_warning(tmp_path: Path, caplog) -> None:
    path = write_synthetic_release(
        tmp_path, actions=("walking", "eating"), frames=360, skip=["S5/walking_2", "S7/eating_1"]
    )
    with caplog.at_level(logging.WARNING):
        data = load_motion_data(
            path, actions=["walking", "eating"], one_hot=False, allow_missing=True
        )
    warnings = [r for r in caplog.records if r.levelno >= logging.WARNING]
    assert len(warnings) == 1 and "S5/walking_2 S7/eating_1" in warnings[0].getMessage()
    assert data.evaluable_actions == ("eating",)
    assert data.missing_actions == ("walking",)
    assert SequenceId(7, "eating", 1) not in data.train


@pytest.mark.parametrize(
    ("lines", "pattern"),
    [
        (
            [GOOD_LINE] * 4 + [",".join(["0.1"] * 98)],
            r"walking_1.txt, line 5: expected 99 .* found 98",
        ),
        (
            [GOOD_LINE, GOOD_LINE, ",".join(["0.1"] * 6 + ["abc"] + ["0.1"] * 92)],
            r"line 3, column 7: 'abc' is not a number",
        ),
        (
            [GOOD_LINE, ",".join(["0.1"] * 50 + ["nan"] + ["0.1"] * 48)],
            r"line 2, column 51: .*not finite",
        ),
        ([GOOD_LINE, ",".join(["inf"] + ["0.1"] * 98)], r"line 2, column 1: .*not finite"),
        ([GOOD_LINE, "", GOOD_LINE], r"line 2: expected 99 .* found 0"),
        ([GOOD_LINE, GOOD_LINE + ",0.2"], r"line 2: expected 99 .* found 100"),
    ],
    ids=["too-few-columns", "not-a-number", "nan", "inf", "blank-line", "too-many-columns"],
)
def test_bad_lines_name_file_and_line(tmp_path: Path, lines: list[str], pattern: str) -> None:
    path = one_file_release(tmp_path, "\n".join(lines) + "\n")
    before = snapshot(tmp_path)
    with pytest.raises(DataError, match=pattern):
        load_recordings(path, [WALK])
    assert snapshot(tmp_path) == before


def test_empty_file(tmp_path: Path) -> None:
    path = one_file_release(tmp_path, "")
    with pytest.raises(DataError, match=r"walking_1.txt: the file is empty"):
        load_recordings(path, [WALK])


def test_not_a_zip(tmp_path: Path) -> None:
    fake = tmp_path / "h3.6m.zip"
    fake.write_bytes(b"this is not a zip file at all" * 100)
    with pytest.raises(DataError, match="h3.6m.zip: not a readable zip file"):
        load_recordings(fake, [WALK])


def test_corrupt_zip_member(tmp_path: Path) -> None:
    archive = tmp_path / "h3.6m.zip"
    with zipfile.ZipFile(archive, "w", compression=zipfile.ZIP_STORED) as z:
        z.writestr("h3.6m/dataset/S1/walking_1.txt", (GOOD_LINE + "\n") * 50)
    raw = bytearray(archive.read_bytes())
    at = raw.index(b"0.1,0.1") + 200
    raw[at : at + 3] = b"9.9"  # same length, wrong CRC
    archive.write_bytes(bytes(raw))
    before = snapshot(tmp_path)
    with pytest.raises(
        DataError, match=r"h3.6m.zip:h3.6m/dataset/S1/walking_1.txt: the zip member is corrupt"
    ):
        load_recordings(archive, [WALK])
    assert snapshot(tmp_path) == before


def test_second_load_comes_from_the_cache(small_release: Path, tmp_path: Path, monkeypatch) -> None:
    cache = tmp_path / "cache"
    first = load_recordings(small_release, [WALK], cache_dir=cache)

    def no_parsing(*_args, **_kwargs):
        raise AssertionError("parsed again despite the cache")

    monkeypatch.setattr(reader_module, "parse_sequence", no_parsing)
    second = load_recordings(small_release, [WALK], cache_dir=cache)
    assert np.array_equal(first.sequences[WALK], second.sequences[WALK])


def test_changed_file_is_read_again(tmp_path: Path) -> None:
    path = one_file_release(tmp_path, (GOOD_LINE + "\n") * 3)
    cache = tmp_path / "cache"
    assert load_recordings(path, [WALK], cache_dir=cache).sequences[WALK][0, 0] == np.float32(0.1)
    (path / "S1" / "walking_1.txt").write_text((GOOD_LINE.replace("0.1", "0.7") + "\n") * 4)
    again = load_recordings(path, [WALK], cache_dir=cache).sequences[WALK]
    assert again.shape == (4, 99) and again[0, 0] == np.float32(0.7)


def test_training_on_some_subjects_reads_and_standardises_only_theirs(
    small_release: Path, tmp_path: Path
) -> None:
    everyone = load_motion_data(small_release, "walking", one_hot=False, cache_dir=tmp_path)
    some = load_motion_data(
        small_release, "walking", one_hot=False, cache_dir=tmp_path, train_subjects=(1, 6)
    )
    assert {s.subject for s in everyone.train} == {1, 6, 7, 8, 9, 11}
    assert {s.subject for s in some.train} == {1, 6}
    assert some.test.keys() == everyone.test.keys()  # the test subject is never narrowed
    raw = load_recordings(small_release, [s for s in everyone.train if s.subject in (1, 6)])
    frames = np.concatenate(list(raw.sequences.values()))  # at 50 Hz, as the official code
    assert np.allclose(some.normalization.mean, frames.mean(axis=0), atol=1e-5)
    assert not np.allclose(some.normalization.mean, everyone.normalization.mean)
