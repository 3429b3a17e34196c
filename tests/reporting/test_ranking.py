"""The ranking's paired differences: two rows scored on the same windows are told apart
by their window-by-window difference where their own intervals overlap."""

from __future__ import annotations

import numpy as np

from motionlab.evaluation.intervals import Bootstrap
from motionlab.reporting.across_protocols import ProtocolCell, averages, ranking_section

MS = [80, 400]


def cells_of(rows: dict[str, dict[str, np.ndarray]]) -> dict:
    """{(protocol, metric, row, action): cell} for one protocol, errors (windows, ms)."""
    return {
        ("all", "euler", row, action): ProtocolCell(action, MS, [errors], [0])
        for row, by_action in rows.items()
        for action, errors in by_action.items()
    }


def neighbours_line(cells: dict) -> str:
    bootstrap = Bootstrap()
    lines = ranking_section(averages(cells, bootstrap), cells, bootstrap, ["all"])
    return next(line for line in lines if "neighbours" in line)


def test_a_small_difference_on_the_same_hard_and_easy_windows_is_resolved() -> None:
    rng = np.random.default_rng(0)
    # windows from easy to very hard: each row's own interval is wide
    hardness = {a: rng.gamma(1.0, 1.0, size=(200, 1)) * np.ones(len(MS)) for a in ("w", "e")}
    cells = cells_of(
        {
            "A": hardness,
            # worse by 0.1 at 400 ms only, so the ranking's horizon is the one read
            "B": {
                a: h + [0.0, 0.1] + 0.01 * rng.standard_normal(h.shape) for a, h in hardness.items()
            },
        }
    )
    line = neighbours_line(cells)
    expected = np.mean([cells[("all", "euler", "B", a)].windows()[:, 1].mean() for a in "we"])
    expected -= np.mean([cells[("all", "euler", "A", a)].windows()[:, 1].mean() for a in "we"])
    assert f"A / B: paired {expected:+.3f} [" in line and "the order holds" in line


def test_a_difference_the_windows_do_not_support_is_not_resolved() -> None:
    rng = np.random.default_rng(1)
    a = {"w": rng.gamma(1.0, 1.0, size=(200, len(MS)))}
    b = {"w": a["w"] + rng.standard_normal(a["w"].shape)}  # noise around A, no shift
    line = neighbours_line(cells_of({"A": a, "B": b}))
    assert "paired" in line and "not resolved" in line


def test_rows_scored_on_other_windows_are_not_paired() -> None:
    rng = np.random.default_rng(2)
    a = {"w": 1 + rng.random((200, len(MS)))}
    b = {"w": 1.01 + rng.random((150, len(MS)))}
    assert "A / B (not paired: other windows or horizons)" in neighbours_line(
        cells_of({"A": a, "B": b})
    )
