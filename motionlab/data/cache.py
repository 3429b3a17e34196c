"""A cache of parsed recordings, so that only the first load pays for text parsing.

Entries are keyed by the source's own fingerprint of each recording (size and CRC of a
zip member, size and mtime of a file), so a changed source is re-read and an unchanged
one never is. The cache lives in a user folder, never beside the data (which may be on a
read-only disk).
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from pathlib import Path

import numpy as np

CACHE_FORMAT = "v1"


def default_cache_dir() -> Path:
    """``$MOTIONLAB_CACHE``, else ``$XDG_CACHE_HOME/motionlab``, else ``~/.cache/motionlab``."""
    if os.environ.get("MOTIONLAB_CACHE"):
        return Path(os.environ["MOTIONLAB_CACHE"]).expanduser()
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "motionlab"


class ArrayCache:
    """Parsed arrays stored as ``.npy`` files named by a hash of their fingerprint."""

    def __init__(self, folder: str | os.PathLike[str] | None = None) -> None:
        self.folder = Path(folder).expanduser() if folder else default_cache_dir()

    def _file(self, fingerprint: str) -> Path:
        digest = hashlib.sha256(f"{CACHE_FORMAT}:{fingerprint}".encode()).hexdigest()[:24]
        return self.folder / "h36m" / f"{digest}.npy"

    def get(self, fingerprint: str) -> np.ndarray | None:
        file = self._file(fingerprint)
        if not file.exists():
            return None
        try:
            return np.load(file)
        except (OSError, ValueError):  # a damaged entry is re-parsed, not trusted
            return None

    def put(self, fingerprint: str, array: np.ndarray) -> None:
        """Store atomically: a concurrent reader sees the whole entry or none."""
        file = self._file(fingerprint)
        try:
            file.parent.mkdir(parents=True, exist_ok=True)
            with tempfile.NamedTemporaryFile(dir=file.parent, suffix=".tmp", delete=False) as tmp:
                np.save(tmp, array)
            os.replace(tmp.name, file)
        except OSError:
            pass  # an unwritable cache only costs speed
