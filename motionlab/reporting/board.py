"""The leaderboard's rows: which results stand for which model and checkpoint rule, and
their averages under each protocol, ranked.

Every model, released weights and runs trained here alike, is scored on the same windows
with the same MPJPE and bootstrap intervals. A results file becomes a row named after its
model and how its checkpoint was chosen (released weights, nothing trained, the last of a
run, or one of the rules of a run that held subject 11 out); several seeds of a row are
averaged. :mod:`.leaderboard` writes the board, :mod:`.leaderboard_figure` draws it.
"""

from __future__ import annotations

import statistics
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from motionlab.data.h36m import HELD_OUT_SUBJECT
from motionlab.data.window_draws import PROTOCOLS
from motionlab.evaluation.intervals import Bootstrap
from motionlab.evaluation.results import SELECTION_TITLES, SYNTHETIC, paper_row
from motionlab.evaluation.schema import Results
from motionlab.reporting.across_protocols import averages, gather_protocols
from motionlab.reporting.cells import MISSING

#: The horizons the leaderboard shows, and the one it ranks at (the field's longest).
SHOWN_MS: tuple[int, ...] = (80, 400, 1000)
RANK_MS = 1000
#: How the checkpoint of each kind of row was chosen.
RELEASED = "released weights"
NOTHING_TRAINED = "nothing trained"
LAST_WITH_S11 = "last (S11 trained on)"
#: A run that held S11 out, at its last checkpoint.
LAST_HELD_OUT = "last (S11 held out)"
#: What a printed row's selection rule means.
PRINTED_RULE = {**SELECTION_TITLES, "test": "chosen on S5 (test)", "": MISSING}


@dataclass(frozen=True)
class Entry:
    """A leaderboard row: its name and how its checkpoint was chosen."""

    name: str
    checkpoint: str


def entry_of(results: Results) -> Entry:
    """The row a results file stands in: released weights under the model's name (which
    names the weights file), a baseline under its row, a trained run under its report
    entry and, where the run held S11 out, the rule its checkpoint was chosen by (a run
    scored at its last checkpoint only joins the other seeds' last)."""
    if released(results):
        return Entry(results.model, RELEASED)
    if not results.step:
        return Entry(paper_row(results), NOTHING_TRAINED)
    row = paper_row(results).removesuffix(SYNTHETIC)  # marked again once renamed
    if results.selection:
        title = str(results.selection.get("title") or results.selection.get("rule"))
        rule = results.selection.get("rule")
        return Entry(f"{row} · {title}", LAST_HELD_OUT if rule == "last" else title)
    subjects = ((results.config or {}).get("data") or {}).get("train_subjects")
    if subjects is not None and HELD_OUT_SUBJECT not in subjects:
        return Entry(f"{row} · {SELECTION_TITLES['last']}", LAST_HELD_OUT)
    return Entry(row, LAST_WITH_S11)


def released(results: Results) -> bool:
    """Weights trained elsewhere, scored here (nothing trained by motionlab)."""
    return not results.step and bool(((results.config or {}).get("model") or {}).get("weights"))


def per_horizon(results: Results) -> bool:
    """Released weights of a model trained for a shorter horizon than the board's (one of
    STS-GCN's models per output length), scored on its own frames only: read by the
    cumulative table, not ranked."""
    return released(results) and max(results.ms) < RANK_MS


def leaderboard_only(results: Results) -> bool:
    """Results the leaderboard reads and the report's other sections leave out: a run's
    results under a rule its ``select=`` did not name, and per-horizon models."""
    other_rule = bool(results.selection) and not results.selection.get("headline", True)
    return other_rule or per_horizon(results)


def base_model(name: str) -> str:
    """A released row's model without its weights file: ``siMLPe (h36m_model_2023.pth)``
    -> ``siMLPe``, the name its paper's printed row goes by."""
    return name.rsplit(" (", 1)[0]


@dataclass(frozen=True)
class Board:
    """What the leaderboard is made of: every row's per-action cells (each seed's errors)
    and averages, by ``(protocol, metric, row)``, and how each row's checkpoint was
    chosen."""

    runs: list[Results]  # renamed to their board rows; per-horizon models apart
    horizon_models: list[Results]
    cells: dict
    average: dict  # (protocol, metric, row) -> (ms, mean, interval, actions)
    checkpoint: dict[str, str]
    protocols: list[str]  # those with a 3D error, in the order reports list them
    bootstrap: Bootstrap  # how the intervals were drawn (the paired ones draw alike)


def board_of(runs: Sequence[Results], bootstrap: Bootstrap) -> Board | None:
    """The board of every run that kept per-window errors (None when none has a 3D error
    under any protocol)."""
    horizon_models = [r for r in runs if per_horizon(r)]
    renamed, checkpoint = [], {}
    for results in (r for r in runs if not per_horizon(r)):
        entry = entry_of(results)
        results = replace(results, row=entry.name)
        name = paper_row(results)  # the name the protocol cells go by
        renamed.append(results)
        checkpoint[name] = entry.checkpoint
    cells = gather_protocols(renamed)
    average = averages(cells, bootstrap)
    protocols = [p for p in PROTOCOLS if any(k[:2] == (p, "mpjpe") for k in average)]
    if not protocols:
        return None
    return Board(renamed, horizon_models, cells, average, checkpoint, protocols, bootstrap)


def rank_ms(average: dict, protocol: str) -> int | None:
    """The horizon a protocol's rows are ranked at: :data:`RANK_MS`, or the longest one
    every row has where some forecast less (None: no row in 3D)."""
    horizons = [
        set(ms)
        for (p, metric, _), (ms, *_) in average.items()
        if (p, metric) == (protocol, "mpjpe")
    ]
    common = set.intersection(*horizons) if horizons else set()
    return RANK_MS if RANK_MS in common else max(common, default=None)


def scored_seeds(board: Board, protocol: str, row: str) -> list[int | None]:
    """The seeds of a row that every action it is ranked on scored in 3D under
    ``protocol`` (a seed whose run kept no 3D errors there is not one of them)."""
    key = (protocol, "mpjpe", row)
    if key not in board.average:
        return []
    cells = [board.cells[(*key, action)] for action in board.average[key][3]]
    common = set.intersection(*(set(c.seeds) for c in cells))
    return sorted(common, key=lambda seed: (seed is None, seed or 0))


def seed_spread(board: Board, protocol: str, row: str, ms: int | None) -> float | None:
    """The sample std, over a row's :func:`scored_seeds`, of each seed's MPJPE at ``ms``
    averaged over the actions the row is ranked on (the spread a reader compares a gap
    between rows with), from the same cells as the row's mean; None for fewer than two."""
    seeds = scored_seeds(board, protocol, row)
    key = (protocol, "mpjpe", row)
    if len(seeds) < 2 or ms not in board.average[key][0]:
        return None
    cells = [board.cells[(*key, action)] for action in sorted(board.average[key][3])]
    column = cells[0].ms.index(ms)
    values = [
        np.mean([c.per_seed[c.seeds.index(seed)][:, column].mean() for c in cells])
        for seed in seeds
    ]
    return statistics.stdev(float(v) for v in values)


def ranked_rows(average: dict, protocol: str) -> list[tuple[str, float, frozenset]]:
    """(row, MPJPE at :func:`rank_ms`, actions) of the rows over the protocol's largest
    action set, best first."""
    at = rank_ms(average, protocol)
    found = []
    for (p, metric, row), (ms, mean, _, covered) in average.items():
        if p == protocol and metric == "mpjpe" and at in ms:
            found.append((row, float(mean[ms.index(at)]), covered))
    if not found:
        return []
    largest = max((c for *_, c in found), key=lambda c: (len(c), sorted(c)))
    return sorted((f for f in found if f[2] == largest), key=lambda f: (f[1], f[0]))
