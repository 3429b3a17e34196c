"""The report's "3D, as the field reports it" section: every row's MPJPE per action and on
average under each protocol, with intervals, beside later work's published averages.

Read from the same per-window cells as the protocol sections
(:func:`motionlab.reporting.across_protocols.gather_protocols`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from motionlab.evaluation.intervals import Bootstrap
from motionlab.evaluation.metrics import METRIC_REGISTRY
from motionlab.reference import published_field_3d
from motionlab.reporting.cells import MISSING
from motionlab.reporting.markdown import markdown_table

METRIC = "mpjpe"
#: The protocol later work's published averages were computed under.
PUBLISHED_UNDER = "random256"


def _fmt(mean: float, bounds: np.ndarray) -> str:
    digits = METRIC_REGISTRY[METRIC].digits
    return f"{mean:.{digits}f} [{bounds[0]:.{digits}f}, {bounds[1]:.{digits}f}]"


def field_section(
    cells: dict, average: dict, protocols: Sequence[str], bootstrap: Bootstrap
) -> tuple[list[str], list[list[str]]]:
    """Markdown lines and protocols.csv rows (protocol, metric, row, action, ms, mean, low,
    high, runs) of the MPJPE of every row that has one, per protocol; nothing when no run
    has one."""
    scored = [p for p in protocols if any(k[:2] == (p, METRIC) for k in cells)]
    if not scored:
        return [], []
    lines = [
        "## 3D, as the field reports it",
        "",
        f"MPJPE ({METRIC_REGISTRY[METRIC].description}), in mm, per action and averaged over "
        "the actions each row has; mean [95% interval] over windows. The baselines and the "
        "paper's rows are scored through the kinematics of their exp-map forecasts, models "
        "in 3D on their own positions. Rows marked *published* are later work's printed "
        "15-action averages (siMLPe, WACV 2023, Table 1): a reference, not comparable cell "
        "for cell where this data has fewer actions.",
        "",
    ]
    csv_rows: list[list[str]] = []
    for protocol in scored:
        keys = sorted(k for k in cells if k[:2] == (protocol, METRIC))
        ms = cells[keys[0]].ms
        rows = sorted({k[2] for k in keys})
        actions = sorted({k[3] for k in keys})
        shown = []
        for action in actions:
            for row in rows:
                if (cell := cells.get((protocol, METRIC, row, action))) is None:
                    continue
                mean, bounds = cell.mean(), cell.interval(bootstrap)
                shown.append([row, action, *(_fmt(mean[i], bounds[:, i]) for i in range(len(ms)))])
                csv_rows += _csv(protocol, row, action, ms, mean, bounds, len(cell.per_seed))
        for row in rows:
            if (protocol, METRIC, row) not in average:
                continue
            _, mean, bounds, covered = average[(protocol, METRIC, row)]
            label = f"average ({len(covered)})"
            shown.append([row, label, *(_fmt(mean[i], bounds[:, i]) for i in range(len(ms)))])
            csv_rows += _csv(protocol, row, label, ms, mean, bounds, None)
        if protocol == PUBLISHED_UNDER:
            for row, values in published_field_3d().items():
                cells_shown = [f"{values[m]:.1f}" if m in values else MISSING for m in ms]
                shown.append([f"{row} (*published*)", "average (15)", *cells_shown])
        header = ["row", "action", *(f"{m} ms" for m in ms)]
        lines += [f"### {protocol}: MPJPE (mm)", "", *markdown_table(header, shown), ""]
    return lines, csv_rows


def _csv(
    protocol: str,
    row: str,
    action: str,
    ms: list[int],
    mean: np.ndarray,
    bounds: np.ndarray,
    runs: int | None,
) -> list[list[str]]:
    """One protocols.csv line per ms; ``runs``: the seeds of a per-action cell (None for
    an average, as the other protocol tables leave it)."""
    return [
        [protocol, METRIC, row, action, str(m)]
        + [f"{mean[i]:.4f}", f"{bounds[0, i]:.4f}", f"{bounds[1, i]:.4f}"]
        + ["" if runs is None else str(runs)]
        for i, m in enumerate(ms)
    ]
