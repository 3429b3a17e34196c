"""A row's entries: its runs grouped by training steps and precision.

Seeds of one configuration are averaged into mean ± std; runs of the same row trained for
another number of steps, or in another precision, are a different measurement and are
never averaged with them. Each row's main entry keeps the row's name (the one with the
most seeds, the record's budget and bf16-mixed breaking ties); every other entry is named
after what sets it apart, ``Residual sup. (MA) [100k steps, bf16]``, and is set beside the
same published numbers.
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import replace

from motionlab.evaluation.results import paper_row
from motionlab.evaluation.schema import Results
from motionlab.run_names import short, steps_label

#: The record's budget and precision: an entry with these wins a tie for the row's name.
RECORD_STEPS = 10_000
RECORD_PRECISION = "bf16-mixed"


def entry_key(results: Results) -> tuple[str, int, str]:
    """(paper row, steps trained, precision) of a run; a baseline has 0 steps and no
    precision. Seeds whose S11-chosen checkpoints differ in step are one entry."""
    made = results.provenance or {}
    steps = results.trained_steps
    return paper_row(results), steps, str(made.get("precision") or "") if steps else ""


def label(row: str, steps: int, precision: str) -> str:
    """A non-main entry's name: the row, then its steps and precision."""
    return f"{row} [{steps_label(steps)} steps, {short(precision)}]"


def labelled(runs: list[Results]) -> tuple[list[Results], dict[str, str]]:
    """``runs`` with each run's ``row`` set to its entry's name, and name -> paper row."""
    seeds: dict[tuple[str, int, str], set[int | None]] = defaultdict(set)
    for results in runs:
        seeds[entry_key(results)].add(results.seed)
    by_row: dict[str, list[tuple[str, int, str]]] = defaultdict(list)
    for key in seeds:
        by_row[key[0]].append(key)
    names: dict[tuple[str, int, str], str] = {}
    for row, keys in by_row.items():
        main = max(
            keys,
            key=lambda k: (len(seeds[k]), k[1] == RECORD_STEPS, k[2] == RECORD_PRECISION, -k[1]),
        )
        for key in keys:
            names[key] = row if key == main else label(*key)
    base = {name: key[0] for key, name in names.items()}
    named = []
    for results in runs:
        name = names[entry_key(results)]
        named.append(results if name == paper_row(results) else replace(results, row=name))
    return named, base
