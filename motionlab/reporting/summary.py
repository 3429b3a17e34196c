"""The report's opening table: every entry at a glance, ours beside the paper.

Walking and the average over the actions an entry has numbers for, at 80 and 400 ms, in
Euler angles (beside the paper's cell) and as MPJPE (the paper has none), each the mean ±
std over the entry's seeds where it has several, with the steps, precision and seeds of
each: what a reader wants before the per-action tables.
"""

from __future__ import annotations

import statistics
from collections import defaultdict

from motionlab.data.h36m import ACTIONS
from motionlab.evaluation.results import counts_for, paper_row
from motionlab.evaluation.schema import Results
from motionlab.reference import published, table_layout
from motionlab.reporting.cells import MISSING
from motionlab.reporting.markdown import markdown_table
from motionlab.run_names import short

SUMMARY_MS = (80, 400)
OFFICIAL = "srnn8"


def per_seed(runs: list[Results], metric: str) -> dict[int | None, dict[str, dict[int, float]]]:
    """seed -> action -> ms -> error under the official windows (srnn8), for the actions a
    run counts for (a single-action run: its own)."""
    seeds: dict[int | None, dict[str, dict[int, float]]] = defaultdict(dict)
    for results in runs:
        scores = results.protocols.get(OFFICIAL)
        for action, values in ((scores.actions_of(metric) if scores else None) or {}).items():
            if counts_for(results, action):
                seeds[results.seed][action] = {int(ms): float(v) for ms, v in values.items()}
    return seeds


def spread(values: list[float], digits: int) -> str:
    """``mean`` or ``mean ± std`` (over seeds); — for none."""
    if not values:
        return MISSING
    mean = f"{statistics.fmean(values):.{digits}f}"
    return mean + (f" ± {statistics.stdev(values):.{digits}f}" if len(values) > 1 else "")


#: The summary's cells: walking and the average over the entry's actions, at SUMMARY_MS.
CELLS = [(what, ms) for what in ("walking", "average") for ms in SUMMARY_MS]


def seed_cells(
    runs: list[Results], metric: str = "euler"
) -> tuple[dict[int | None, dict[tuple[str, int], float]], list[str]]:
    """seed -> (walking or "average", ms) -> error, and the actions averaged over (a seed
    that lacks one of them has no average)."""
    seeds = per_seed(runs, metric)
    actions = sorted({a for by_action in seeds.values() for a in by_action}, key=ACTIONS.index)
    values: dict[int | None, dict[tuple[str, int], float]] = {}
    for seed, by_action in seeds.items():
        cells = {
            ("walking", ms): by_action["walking"][ms] for ms in SUMMARY_MS if "walking" in by_action
        }
        if set(by_action) == set(actions):
            for ms in SUMMARY_MS:
                cells[("average", ms)] = statistics.fmean(by_action[a][ms] for a in actions)
        values[seed] = cells
    return values, actions


def _cells(runs: list[Results], metric: str, digits: int) -> tuple[list[str], list[str]]:
    """The summary's cells over the seeds, and the actions averaged over. A metric that
    only some of the entry's seeds were scored by (a run made before it existed) says
    which seeds its cells are of, so that they are not read as the whole entry's."""
    values, actions = seed_cells(runs, metric)
    shown = [spread([v[key] for v in values.values() if key in v], digits) for key in CELLS]
    seeds = {r.seed for r in runs} - {None}
    scored = sorted(s for s, v in values.items() if v and s in seeds)
    if scored and len(scored) < len(seeds):
        which = f"seed{'s' * (len(scored) > 1)} {', '.join(map(str, scored))}"
        shown = [c if c == MISSING else f"{c} ({which})" for c in shown]
    return shown, actions


def summary_section(runs: list[Results], base: dict[str, str]) -> list[str]:
    """The table of every entry, in the paper's row order, then the rest."""
    by_entry: dict[str, list[Results]] = defaultdict(list)
    for results in runs:
        by_entry[paper_row(results)].append(results)
    order = [r for rows, _ in table_layout().values() for r in rows]
    position = {row: i for i, row in enumerate(dict.fromkeys(order))}

    def place(entry: str) -> tuple[int, str, bool, str]:
        row = base.get(entry, entry)
        return position.get(row, len(position)), row, entry != row, entry

    entries = sorted(by_entry, key=place)
    paper = published()
    header = ["row", "steps", "precision", "seeds", "data"]
    header += [f"{what} {ms}" for what, ms in CELLS]
    header += [f"MPJPE {what} {ms}" for what, ms in CELLS]
    shown = []
    for entry in entries:
        group = by_entry[entry]
        row = base.get(entry, entry)
        first = group[0]
        steps = first.trained_steps
        precision = str((first.provenance or {}).get("precision") or "") if steps else ""
        seeds = sorted({r.seed for r in group if r.seed is not None}) if steps else []
        euler, actions = _cells(group, "euler", 2)
        mpjpe, mpjpe_actions = _cells(group, "mpjpe", 1)
        theirs = [paper.get((row, "walking"), {}).get(ms) for ms in SUMMARY_MS]
        if actions and all((row, a) in paper for a in actions):
            theirs += [statistics.fmean(paper[(row, a)][ms] for a in actions) for ms in SUMMARY_MS]
        else:
            theirs += [None, None]
        beside = [
            ours if pub is None or ours == MISSING else f"{ours} ({pub:.2f})"
            for ours, pub in zip(euler, theirs, strict=True)
        ]
        # A model scored in 3D only still says over how many actions its average is.
        averaged = actions or mpjpe_actions
        label = (
            entry
            if not averaged
            else f"{entry} ({len(averaged)} action{'s' * (len(averaged) > 1)})"
        )
        shown.append(
            [
                label,
                f"{steps:,}" if steps else "",
                short(precision),
                ", ".join(map(str, seeds)),
                ", ".join(sorted({data_of(r) for r in group})),
                *beside,
                *mpjpe,
            ]
        )
    return [
        "## The record at a glance",
        "",
        "Each entry is a row's runs of one budget and precision under the official windows "
        "(srnn8): walking and the average over the entry's actions at 80 and 400 ms, the "
        "Euler-angle error with the paper's cell (averaged over the same actions) in "
        "brackets, and the field's MPJPE in mm (the paper has none). Several seeds give "
        "mean ± std; the seed spread is the yardstick for a distance to the paper. A "
        "row's runs in another budget or precision are their own entry (named after both), "
        "never averaged in. Data: complete, or how many of the recordings the run reads "
        f"were absent from the copy it ran on. {MISSING}: not scored; (seed N): only those "
        "seeds were scored by that metric.",
        "",
        *markdown_table(header, shown),
        "",
    ]


def data_of(results: Results) -> str:
    """What a run read: "synthetic", "complete", or "N absent" (the recordings it would
    read that its copy of the release lacked)."""
    if ((results.config or {}).get("data") or {}).get("synthetic"):
        return "synthetic"
    absent = len(results.missing_recordings or [])
    return f"{absent} absent" if absent else "complete"


def precision_section(runs: list[Results], base: dict[str, str]) -> list[str]:
    """For a row trained in two precisions at the same steps with a seed in common: that
    seed's difference between the precisions beside the seed spread of the entry with more
    seeds, so a reader sees which of the two is larger."""
    by_entry: dict[str, list[Results]] = defaultdict(list)
    for results in runs:
        if results.step:
            by_entry[paper_row(results)].append(results)
    lines = []
    for row in sorted({base.get(e, e) for e in by_entry}):
        entries = [e for e in by_entry if base.get(e, e) == row]
        for a in entries:
            for b in entries:
                first, second = by_entry[a][0], by_entry[b][0]
                pa = str((first.provenance or {}).get("precision"))
                pb = str((second.provenance or {}).get("precision"))
                same_budget = first.trained_steps == second.trained_steps
                if not same_budget or not (pa == "bf16-mixed" and pb == "32-true"):
                    continue
                va, vb = seed_cells(by_entry[a])[0], seed_cells(by_entry[b])[0]
                common = sorted(s for s in set(va) & set(vb) if s is not None)
                if not common:
                    continue
                seed = common[0]
                wider = va if len(va) >= len(vb) else vb
                cells = []
                for key in sorted(set(va[seed]) & set(vb[seed])):
                    difference = vb[seed][key] - va[seed][key]
                    across = [v[key] for v in wider.values() if key in v]
                    std = statistics.stdev(across) if len(across) > 1 else None
                    spread_text = f", seed std {std:.3f}" if std is not None else ""
                    shown = f"{round(difference, 3) or 0.0:+.3f}"  # never -0.000
                    cells.append(f"{key[0]} {key[1]} ms {shown}{spread_text}")
                many = len(wider)
                spread = (
                    f"seed std over the {many} {'bf16' if wider is va else 'fp32'} seeds"
                    if many > 1
                    else "no seed spread yet: one seed in each precision"
                )
                lines.append(
                    f"- {row}, {first.trained_steps:,} steps, seed {seed}: fp32 - bf16 "
                    + "; ".join(cells)
                    + f" ({spread})."
                )
    if not lines:
        return []
    return [
        "## One seed in both precisions",
        "",
        "Euler-angle error under srnn8, the same row and seed trained in fp32 and in "
        "bf16-mixed, beside the spread of the row's seeds.",
        "",
        *lines,
        "",
    ]
