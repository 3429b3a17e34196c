"""Lightning's start-up lines that say nothing about the run, filtered where they are made.

A run's first lines should be where it is and what it trains. Lightning adds an advert
for a logging service, "GPU available: False" and "TPU available: False" on a machine with
neither, and a deprecation warning from its own pytree helper (Lightning's code, not the
user's): each is dropped by a filter on the logger or warning that makes it, nothing
else is silenced (a GPU that is there and unused is still reported).
"""

from __future__ import annotations

import logging
import warnings

#: Starts of Lightning's info lines that carry no information about this run.
NOISE = ("💡 Tip:", "GPU available: False", "TPU available: False", "HPU available: False")
LIGHTNING_LOGGERS = (
    "lightning.pytorch.utilities.rank_zero",
    "lightning.fabric.utilities.rank_zero",
)


class DropNoise(logging.Filter):
    """Drop the records whose message starts with one of :data:`NOISE`."""

    def filter(self, record: logging.LogRecord) -> bool:
        return not record.getMessage().startswith(NOISE)


def quiet_lightning() -> None:
    """Install the filters (idempotent: a second call adds nothing)."""
    for name in LIGHTNING_LOGGERS:
        logger = logging.getLogger(name)
        if not any(isinstance(f, DropNoise) for f in logger.filters):
            logger.addFilter(DropNoise())
    warnings.filterwarnings(
        "ignore",
        message=r"`isinstance\(treespec, LeafSpec\)` is deprecated",
        module=r"lightning\.pytorch\.utilities\._pytree",
    )
