"""Reading the release in place, from the zip or from an unpacked folder.

The zip is never extracted and nothing beside the data is written: the reader only
opens files for reading. Every problem with the data raises :class:`DataError` with the
file (and line) to look at and what to do, never a traceback from deep inside numpy.
"""

from __future__ import annotations

import io
import os
import zipfile
import zlib
from abc import ABC, abstractmethod
from pathlib import Path

import numpy as np

from motionlab.data.h36m import NUM_COLUMNS, SequenceId
from motionlab.errors import DataError


class ReleaseSource(ABC):
    """A copy of the release: which recordings it holds and their bytes."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.members: dict[SequenceId, str] = self._scan()

    @abstractmethod
    def _scan(self) -> dict[SequenceId, str]:
        """Map every recognisable recording to its location inside the source."""

    @abstractmethod
    def read_bytes(self, sequence: SequenceId) -> bytes:
        """The raw content of one recording."""

    @abstractmethod
    def fingerprint(self, sequence: SequenceId) -> str:
        """Changes whenever the recording's content may have changed (keys the cache)."""

    def where(self, sequence: SequenceId) -> str:
        """Human-readable location of a recording, for error messages."""
        return (
            f"{self.path}:{self.members[sequence]}"
            if self.path.is_file()
            else str(self.path / self.members[sequence])
        )

    def read(self, sequence: SequenceId) -> np.ndarray:
        """Parse one recording into a float32 array of shape (frames, 99)."""
        return parse_sequence(self.read_bytes(sequence), self.where(sequence))


class ZipSource(ReleaseSource):
    """The ``h3.6m.zip`` file itself, read member by member."""

    def _scan(self) -> dict[SequenceId, str]:
        try:
            self._zip = zipfile.ZipFile(self.path)
        except (zipfile.BadZipFile, OSError) as err:
            raise DataError(
                f"{self.path}: not a readable zip file ({err}). The download may be "
                "incomplete: fetch h3.6m.zip again, or point data.path at the unpacked folder."
            ) from err
        members: dict[SequenceId, str] = {}
        for info in self._zip.infolist():
            sequence = SequenceId.from_path(info.filename)
            if sequence is not None and not info.is_dir():
                members[sequence] = info.filename
        return members

    def read_bytes(self, sequence: SequenceId) -> bytes:
        try:
            return self._zip.read(self.members[sequence])
        except (zipfile.BadZipFile, zlib.error, OSError, EOFError) as err:
            raise DataError(
                f"{self.where(sequence)}: the zip member is corrupt ({err}). Fetch h3.6m.zip again."
            ) from err

    def fingerprint(self, sequence: SequenceId) -> str:
        info = self._zip.getinfo(self.members[sequence])
        return f"zip:{info.filename}:{info.file_size}:{info.CRC:08x}"


class FolderSource(ReleaseSource):
    """An unpacked release: the folder holding ``S1/`` or any folder above it."""

    def _scan(self) -> dict[SequenceId, str]:
        members: dict[SequenceId, str] = {}
        for file in sorted(self.path.rglob("*.txt")):
            sequence = SequenceId.from_path(str(file))
            if sequence is not None:
                members.setdefault(sequence, str(file.relative_to(self.path)))
        return members

    def read_bytes(self, sequence: SequenceId) -> bytes:
        return (self.path / self.members[sequence]).read_bytes()

    def fingerprint(self, sequence: SequenceId) -> str:
        file = (self.path / self.members[sequence]).resolve()
        stat = file.stat()
        return f"file:{file}:{stat.st_size}:{stat.st_mtime_ns}"


def open_source(path: str | os.PathLike[str]) -> ReleaseSource:
    """Open the release at ``path`` (the zip or a folder), with a clear error if absent."""
    path = Path(path).expanduser()
    if not path.exists():
        raise DataError(
            f"{path}: no such file or folder. Download the Human3.6M exp-map release "
            "(h3.6m.zip) and pass data.path=/path/to/h3.6m.zip, or set MOTIONLAB_H36M."
        )
    source: ReleaseSource = ZipSource(path) if path.is_file() else FolderSource(path)
    if not source.members:
        raise DataError(
            f"{path}: holds no recordings named like S1/walking_1.txt. Point data.path at "
            "h3.6m.zip or at the folder that contains S1/ ... S11/."
        )
    return source


def parse_sequence(content: bytes, where: str) -> np.ndarray:
    """Parse one recording: one line per frame, 99 comma-separated finite numbers.

    The official reader keeps float32 values; so do we. The fast path hands the whole
    file to numpy; only when it fails do we walk the lines to name the first bad one.
    """
    text = content.decode("utf-8", errors="replace").rstrip()
    if not text:
        raise DataError(f"{where}: the file is empty. Restore it from the release.")
    lines = text.split("\n")
    try:
        frames = np.loadtxt(io.StringIO(text), delimiter=",", dtype=np.float64, ndmin=2)
    except ValueError:
        frames = None
    if frames is None or frames.shape != (len(lines), NUM_COLUMNS):
        _raise_first_bad_line(lines, where)
    bad = ~np.isfinite(frames)
    if bad.any():
        row, col = np.argwhere(bad)[0]
        raise DataError(
            f"{where}, line {row + 1}, column {col + 1}: value {frames[row, col]} is not "
            "finite. Restore the file from the release."
        )
    return frames.astype(np.float32)


def _raise_first_bad_line(lines: list[str], where: str) -> None:
    """Find the first malformed line and raise a :class:`DataError` naming it."""
    for number, line in enumerate(lines, start=1):
        fields = line.strip().split(",")
        if len(fields) != NUM_COLUMNS:
            raise DataError(
                f"{where}, line {number}: expected {NUM_COLUMNS} comma-separated numbers, "
                f"found {len(fields) if line.strip() else 0}. Restore the file from the release."
            )
        for column, field in enumerate(fields, start=1):
            try:
                float(field)
            except ValueError:
                raise DataError(
                    f"{where}, line {number}, column {column}: {field.strip()!r} is not a "
                    "number. Restore the file from the release."
                ) from None
    raise DataError(f"{where}: could not be parsed. Restore the file from the release.")
