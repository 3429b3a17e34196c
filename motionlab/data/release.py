"""Loading the recordings a run needs, with the missing ones named up front."""

from __future__ import annotations

import logging
import os
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from tqdm.auto import tqdm

from motionlab.data.cache import ArrayCache
from motionlab.data.h36m import ACTIONS, SequenceId
from motionlab.data.reader import DataError, open_source

log = logging.getLogger(__name__)


@dataclass
class Recordings:
    """Raw 50 Hz recordings (float32, frames x 99) by sequence, and the ones absent."""

    source: str
    sequences: dict[SequenceId, np.ndarray]
    missing: list[SequenceId] = field(default_factory=list)
    #: What each recording's content is keyed by (see :meth:`ReleaseSource.fingerprint`).
    fingerprints: dict[SequenceId, str] = field(default_factory=dict)


def _reading_order(sequence: SequenceId) -> tuple[int, int, int]:
    return sequence.subject, ACTIONS.index(sequence.action), sequence.subaction


def load_recordings(
    path: str | os.PathLike[str],
    wanted: Iterable[SequenceId],
    allow_missing: bool = False,
    cache_dir: str | os.PathLike[str] | None = None,
) -> Recordings:
    """Read the wanted recordings from the release at ``path``, through the cache.

    Missing recordings are an error listing every one of them, unless ``allow_missing``,
    in which case they are skipped with a single warning and reported in ``missing``.
    """
    source = open_source(path)
    wanted = list(dict.fromkeys(wanted))
    missing = sorted((s for s in wanted if s not in source.members), key=_reading_order)
    if missing and not allow_missing:
        listing = " ".join(s.relpath.removesuffix(".txt") for s in missing)
        raise DataError(
            f"{source.path}: {len(missing)} of {len(wanted)} recordings needed are missing: "
            f"{listing}. Use the full release, or set data.allow_missing=true to skip them "
            "(actions without test recordings are then reported as missing)."
        )
    if missing:
        log.warning(
            "%s: skipping %d missing recordings: %s",
            source.path,
            len(missing),
            " ".join(s.relpath.removesuffix(".txt") for s in missing),
        )
    cache = ArrayCache(cache_dir)
    present = [s for s in wanted if s in source.members]
    sequences: dict[SequenceId, np.ndarray] = {}
    to_parse = []
    for sequence in present:
        cached = cache.get(source.fingerprint(sequence))
        if cached is None:
            to_parse.append(sequence)
        else:
            sequences[sequence] = cached
    for sequence in tqdm(
        to_parse,
        desc=f"parsing {Path(source.path).name}",
        unit="file",
        disable=not to_parse or None,
    ):
        sequences[sequence] = source.read(sequence)
        cache.put(source.fingerprint(sequence), sequences[sequence])
    return Recordings(
        source=str(source.path),
        sequences={s: sequences[s] for s in present},
        missing=missing,
        fingerprints={s: source.fingerprint(s) for s in present},
    )
