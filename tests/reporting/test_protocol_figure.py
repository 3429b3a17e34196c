"""The figure of every protocol's average Euler error against time, from hand-made bands."""

from __future__ import annotations

import numpy as np
from figure_layout import legend_gap_inches

from motionlab.reporting.across_protocols import protocol_figure

MS = [80, 160, 320, 400, 560, 1000]
#: Names as long as the record's longest.
ROWS = [f"Residual (SA), without S7 and S9, variant {k}" for k in range(14)]


def bands() -> dict:
    """(protocol, "euler", row) -> (ms, mean, (low, high), actions covered)."""
    average = {}
    for protocol in ("srnn8", "random256", "all"):
        for k, row in enumerate(ROWS):
            mean = np.linspace(0.3, 1.8, len(MS)) + 0.01 * k
            average[(protocol, "euler", row)] = (MS, mean, (mean - 0.1, mean + 0.1), ["walking"])
    return average


def test_each_protocol_is_a_panel_of_every_row() -> None:
    figure = protocol_figure(bands())
    assert figure is not None
    assert [axis.get_title() for axis in figure.axes] == ["srnn8", "random256", "all"]
    assert [line.get_label() for line in figure.axes[1].get_lines()] == sorted(ROWS)


def test_the_legend_sits_beside_the_panels_inside_the_figure() -> None:
    figure = protocol_figure(bands())
    assert figure is not None
    assert 0 <= legend_gap_inches(figure) < 0.25


def test_no_figure_without_an_euler_row() -> None:
    assert protocol_figure({("random256", "mpjpe", "m"): (MS, [], ([], []), [])}) is None
