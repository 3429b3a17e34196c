"""A run's budget and precision in short, as job folders (``10k_bf16``) and the report's
entry labels (``[100k steps, bf16]``) both write them, and a short precision back.

Kept apart from ``training`` (``training.precision`` decides a run's precision from the
hardware, ``training.campaign`` names its jobs) because the report names runs too and sits
beside training, not above it.
"""

from __future__ import annotations

#: The short form of a Lightning precision.
SHORT = {"bf16-mixed": "bf16", "32-true": "fp32", "32": "fp32", "bf16-true": "bf16true"}
#: A short form's precision as a run is given it.
LONG = {"bf16": "bf16-mixed", "fp32": "32-true", "bf16true": "bf16-true"}


def short(precision: str) -> str:
    """``bf16`` / ``fp32``: the precision as a job's folder name and an entry's label carry it."""
    return SHORT.get(str(precision), str(precision).replace("-", ""))


def steps_label(steps: int) -> str:
    """10000 -> ``10k``; a count that is no whole thousand is written out."""
    return f"{steps // 1000}k" if steps % 1000 == 0 else str(steps)
