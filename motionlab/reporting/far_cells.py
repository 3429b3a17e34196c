"""The cells far from the paper, and what the runs themselves show about each: fewer
steps than the paper's, absent training recordings, the paper's own zero-velocity cell
off the same way, the paper's value crossed during training, the seed spread; and, for a
row trained at both budgets, which cells the paper's budget moved towards it."""

from __future__ import annotations

import statistics
from collections import defaultdict
from dataclasses import dataclass

from motionlab.data.h36m import TEST_SUBJECT
from motionlab.evaluation.results import counts_for, paper_row
from motionlab.evaluation.schema import Results
from motionlab.reporting.cells import Comparison
from motionlab.reporting.entries import entry_key
from motionlab.reporting.training_curves import late_swing
from motionlab.run_names import short as short_precision

#: Differences from a published cell larger than this are listed with their likely causes.
NOTABLE = 0.05
PAPER_STEPS = 100_000
#: Rows whose models were trained for another length: the prior-work rows, 15,000
#: iterations in the S-RNN authors' code (``conf/experiment/erd.yaml`` etc.).
AUTHORS_STEPS = {"ERD": 15_000, "LSTM-3LR": 15_000, "SRNN": 15_000}


@dataclass
class Evidence:
    """What the runs themselves show about a cell far from the paper."""

    #: row -> the step counts its trained runs stopped at
    steps: dict[str, set[int]]
    #: (row, action) -> most training recordings absent from a run that counts there
    absent_training: dict[tuple[str, str], int]
    #: (action, ms) -> our zero-velocity minus the paper's
    zero_velocity_off: dict[tuple[str, str], float]
    #: (row, action, ms) -> lowest and highest in-training error over the second half
    swing: dict[tuple[str, str, int], tuple[float, float, int]]

    @classmethod
    def of(cls, runs: list[Results], compared: list[Comparison]) -> Evidence:
        steps: dict[str, set[int]] = defaultdict(set)
        absent_training: dict[tuple[str, str], int] = {}
        for results in runs:
            if not results.step:  # a baseline: no training to fall short
                continue
            row = paper_row(results)
            steps[row].add(results.trained_steps)
            missing = results.missing_recordings or []
            absent = [r for r in missing if f"S{TEST_SUBJECT}/" not in r]
            if not absent:
                continue
            counted = [a for a in results.first.actions_of("euler") or {} if counts_for(results, a)]
            for action in [*counted, "average"]:
                key = (row, action)
                absent_training[key] = max(absent_training.get(key, 0), len(absent))
        return cls(steps, absent_training, _zero_velocity_differences(compared), late_swing(runs))

    def causes(
        self, table: str, row: str, action: str, cells: list[tuple[int, float, float]]
    ) -> list[str]:
        """The causes for one (table, row, action)'s far cells, each ``(ms, diff, paper)``."""
        causes = []
        full = AUTHORS_STEPS.get(row, PAPER_STEPS)
        short = sorted(s for s in self.steps.get(row, ()) if s < full)
        if short:
            whose = "its authors'" if row in AUTHORS_STEPS else "the paper's"
            causes.append(f"trained {', '.join(map(str, short))} of {whose} {full} steps")
        if absent := self.absent_training.get((row, action)):
            causes.append(
                f"trained without {absent} absent training recording{'s' * (absent != 1)}"
            )
        if row == "Zero-velocity":
            if table == "Table 2":
                causes.append(
                    "the paper's Table 2 zero-velocity row is not the protocol's output: it "
                    "needs no training, and the same code reproduces Table 1's exactly"
                )
        elif same_way := [
            f"{ms} ms {zero:+.2f}"
            for ms, diff, _ in cells
            if (zero := self.zero_velocity_off.get((action, ms))) is not None
            and abs(zero) > NOTABLE
            and (zero > 0) == (diff > 0)
        ]:
            causes.append(
                "the paper's own zero-velocity cell is off the same way: " + ", ".join(same_way)
            )
        crossed = []
        for ms, _, paper in cells:
            swing = self.swing.get((row, action, ms))
            if swing is not None and swing[0] <= paper <= swing[1]:
                crossed.append((ms, *swing))
        if crossed:
            causes.append(
                f"the paper's cell is inside this run's own swing from step {crossed[0][3]} "
                "on: " + ", ".join(f"{ms} ms {lo:.2f}–{hi:.2f}" for ms, lo, hi, _ in crossed)
            )
        return causes


def differences_section(runs: list[Results], compared: list[Comparison]) -> list[str]:
    """Every cell further than ``NOTABLE`` from the paper, with what the runs show about
    it (:class:`Evidence`): fewer steps than the paper's, absent training recordings, the
    paper's own zero-velocity cell off the same way, the paper's value crossed during
    training; then Table 2's cells split by the zero-velocity test."""
    far: dict[tuple[str, str, str], list[tuple[int, float, float]]] = defaultdict(list)
    spreads: dict[tuple[str, str, str, int], float] = {}
    for c in compared:
        if c.diff is not None and c.paper is not None and abs(c.diff) > NOTABLE:
            far[(c.table, c.row, c.action)].append((c.ms, c.diff, c.paper))
            if c.std is not None:
                spreads[(c.table, c.row, c.action, c.ms)] = c.std
    lines = [f"## Cells more than {NOTABLE} from the paper", ""]
    if not far:
        return [*lines, "None.", ""]
    evidence = Evidence.of(runs, compared)
    for (table, row, action), cells in far.items():
        reason = "; ".join(evidence.causes(table, row, action, cells)) or "no cause the runs show"
        shown = ", ".join(
            f"{ms} ms {diff:+.2f}" + _against_spread(diff, spreads.get((table, row, action, ms)))
            for ms, diff, _ in cells
        )
        lines.append(f"- {table}, {row}, {action}: {shown} ({reason})")
    return [
        *lines,
        "",
        *_against_seeds(far, spreads),
        *_zero_velocity_agreement(compared, evidence.zero_velocity_off),
    ]


def _against_seeds(
    far: dict[tuple[str, str, str], list[tuple[int, float, float]]],
    spreads: dict[tuple[str, str, str, int], float],
) -> list[str]:
    """How many far cells of entries with several seeds lie within two seed standard
    deviations of the paper (seed noise could explain them) and which; the others are
    further from the paper than the seeds spread."""
    seeded = [
        (table, row, action, ms, diff)
        for (table, row, action), cells in far.items()
        for ms, diff, _ in cells
        if (table, row, action, ms) in spreads
    ]
    if not seeded:
        return []
    within = [
        f"{table} {row} {action} {ms} ms"
        for table, row, action, ms, diff in seeded
        if abs(diff) <= 2 * spreads[(table, row, action, ms)]
    ]
    return [
        f"Of the {len(seeded)} far cells of entries with several seeds, {len(within)} lie "
        "within two seed standard deviations of the paper, where the seeds' own spread "
        f"could explain them: {', '.join(within) or 'none'}; the other "
        f"{len(seeded) - len(within)} are further from the paper than the seeds spread.",
        "",
    ]


#: Said where a row's two budgets were trained in different precisions.
_PRECISIONS_DIFFER = (
    ' The precisions differ; what a change of precision alone moves is in "One seed in both'
    ' precisions".'
)


def budget_section(
    compared: list[Comparison], base: dict[str, str], runs: list[Results]
) -> list[str]:
    """For each row trained both at the record's 10,000 steps and at the paper's 100,000:
    which of its cells moved towards the paper's with the longer budget and which did not,
    the test of "the budget" as the cause of a far cell. Three decimals, so that a move
    the table's two hide is seen; where the 10,000-step entry has several seeds, how many
    moves are larger than twice their spread (smaller ones seed noise could make). Each
    side names its precision (the two may differ: precision follows the machine a run was
    trained on)."""
    diffs = {(c.table, c.row, c.action, c.ms): c.diff for c in compared if c.diff is not None}
    spreads = {(c.table, c.row, c.action, c.ms): c.std for c in compared if c.std is not None}
    precision = {paper_row(r): entry_key(r)[2] for r in runs}
    lines = []
    for entry, row in sorted(base.items()):
        if entry == row or "[100k steps" not in entry:
            continue
        towards, away, moves = [], [], []  # moves: (how much closer, the seeds' std)
        for (table, name, action, ms), long in diffs.items():
            short = diffs.get((table, row, action, ms))
            if name != entry or short is None or action == "average":
                continue
            cell = f"{action} {ms} ms {short:+.3f} -> {long:+.3f}"
            (towards if abs(long) < abs(short) else away).append(cell)
            if (std := spreads.get((table, row, action, ms))) is not None:
                moves.append((abs(short) - abs(long), std))
        if towards or away:
            short_in, long_in = short_precision(precision[row]), short_precision(precision[entry])
            beyond_noise = sum(closer > 2 * std for closer, std in moves)
            noise = (
                f", {beyond_noise} of them by more than twice the 10,000-step seeds' spread"
                if moves
                else ""
            )
            lines += [
                f"- {row}, 10,000 steps ({short_in}) -> 100,000 ({long_in}): {len(towards)} "
                f"cell{'' if len(towards) == 1 else 's'} moved towards the paper{noise} "
                f"({', '.join(towards) or 'none'}); "
                f"{len(away)} did not ({', '.join(away) or 'none'})."
                + ("" if short_in == long_in else _PRECISIONS_DIFFER),
            ]
    if not lines:
        return []
    return ["## The paper's budget", "", "Ours - paper at each budget.", "", *lines, ""]


def _against_spread(difference: float, std: float | None) -> str:
    """How the difference compares with the seed spread, where several seeds give one."""
    if std is None:
        return ""
    if abs(difference) <= 2 * std:
        return f" (within 2 seed std {std:.2f})"
    if std < 0.005:  # two seeds that agree to the printed digits: no ratio worth printing
        return " (seed std below 0.01)"
    return f" ({abs(difference) / std:.0f}x the seed std {std:.2f})"


def _zero_velocity_agreement(
    compared: list[Comparison], zero_velocity_off: dict[tuple[str, int], float]
) -> list[str]:
    """How far Table 2's trained cells are from the paper, split by whether the paper's
    zero-velocity cell for the same action and horizon is the protocol's: the evidence
    for reading a far Table 2 cell as the paper's printing rather than our training."""
    split: dict[bool, list[float]] = {True: [], False: []}
    for c in compared:
        zero = zero_velocity_off.get((c.action, c.ms))
        trained = c.row != "Zero-velocity" and c.action != "average"
        if c.table == "Table 2" and trained and c.diff is not None and zero is not None:
            split[abs(zero) <= NOTABLE].append(abs(c.diff))
    if not split[True] or not split[False]:
        return []
    return [
        f"Table 2's trained cells, by whether the paper's zero-velocity cell for the same "
        f"action and horizon is within {NOTABLE} of what the protocol computes: where it "
        f"is, ours are a median {statistics.median(split[True]):.2f} from the paper's "
        f"({len(split[True])} cells); where it is not, "
        f"{statistics.median(split[False]):.2f} ({len(split[False])} cells).",
        "",
    ]


def _zero_velocity_differences(compared: list[Comparison]) -> dict[tuple[str, int], float]:
    """Our zero-velocity minus the paper's, by (action, ms). Zero-velocity needs no training,
    so where its printed cell is off, the paper scored that action and horizon otherwise
    than the protocol does, and its trained cells there may be off with it."""
    return {
        (c.action, c.ms): c.diff
        for c in compared
        if c.row == "Zero-velocity" and c.diff is not None
    }
