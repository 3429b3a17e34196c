"""Results files that name no path of the machine that made them.

A results file travels: it is committed to the record, compared on other machines, read
years later. An absolute path in it (the data zip, the run folder, the checkpoint a run
resumed from, ``hydra.run.dir=`` in the command) says nothing useful elsewhere and tells
every reader how one machine was laid out. Every string of a results file is therefore
rewritten as it is written: a path inside the project (or beside it, as ``../shared``)
becomes relative to the project; one inside the campaign's run root becomes
``<runs>/...``, one inside the run's own folder ``<run>/...``; any other keeps only its
file name, as ``<elsewhere>/name``.
"""

from __future__ import annotations

import os
import re
from pathlib import Path
from typing import Any

#: The project's root: the folder that holds ``motionlab/``.
PROJECT = Path(__file__).resolve().parents[2]
#: What a path inside the run root is written as.
RUNS = "<runs>"
#: What a path inside the run's own folder (outside the run root) is written as.
RUN = "<run>"
ELSEWHERE = "<elsewhere>"

#: An absolute POSIX path inside a string: a "/" that starts a token (after a space, a
#: quote, "=", "[" or "," or at the start), so a URL's "//" or "1/2" are left alone.
ABSOLUTE = re.compile(r"(?:^|(?<=[\s'\"=\[,(]))/[^\s'\",\]\[()]+")


def portable(
    value: Any, run_root: str | Path | None = None, run_dir: str | Path | None = None
) -> Any:
    """``value`` (a results file's content: dicts, lists, strings) with every absolute
    path rewritten as the module says; ``run_dir``: the run's own folder, whose paths
    outside the run root become ``<run>/...`` (its checkpoints, its logs)."""
    return _walk(value, _anchors(run_root, run_dir))


def _anchors(
    run_root: str | Path | None, run_dir: str | Path | None
) -> list[tuple[Path, str | None]]:
    """(folder, what it becomes) from the most to the least specific: the run root first,
    since it may lie inside the project, then the run's folder."""
    anchors: list[tuple[Path, str | None]] = []
    for root in (run_root, os.environ.get("MOTIONLAB_RUNS")):
        if root:
            anchors.append((Path(root).expanduser().resolve(), RUNS))
    if run_dir:
        anchors.append((Path(run_dir).expanduser().resolve(), RUN))
    anchors.append((PROJECT, None))  # None: relative to the project
    anchors.append((PROJECT.parent, None))
    return anchors


def _walk(value: Any, anchors: list[tuple[Path, str | None]]) -> Any:
    if isinstance(value, dict):
        return {_walk(k, anchors): _walk(v, anchors) for k, v in value.items()}
    if isinstance(value, list):
        return [_walk(v, anchors) for v in value]
    if isinstance(value, str):
        return ABSOLUTE.sub(lambda match: _rewrite(match.group(0), anchors), value)
    return value


def _rewrite(path: str, anchors: list[tuple[Path, str | None]]) -> str:
    target = Path(os.path.normpath(path))
    for folder, label in anchors:
        if target == folder or folder in target.parents:
            if label is not None:
                return f"{label}/{target.relative_to(folder).as_posix()}".rstrip("/.")
            return Path(os.path.relpath(target, PROJECT)).as_posix()
    return f"{ELSEWHERE}/{target.name}"
