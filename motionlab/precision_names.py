"""A training precision's short name, as job folders (``10k_bf16``) and the report's entry
labels (``[100k steps, bf16]``) both write it, and back.

Kept apart from ``training.precision`` (which decides a run's precision from the hardware)
because the report names precisions too and sits beside training, not above it.
"""

from __future__ import annotations

#: The short form of a Lightning precision.
SHORT = {"bf16-mixed": "bf16", "32-true": "fp32", "32": "fp32", "bf16-true": "bf16true"}
#: A short form's precision as a run is given it.
LONG = {"bf16": "bf16-mixed", "fp32": "32-true", "bf16true": "bf16-true"}


def short(precision: str) -> str:
    """``bf16`` / ``fp32``: the precision as a job's folder name and an entry's label carry it."""
    return SHORT.get(str(precision), str(precision).replace("-", ""))
