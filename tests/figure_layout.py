"""Where a figure's legend landed once drawn: the tests of every figure with a legend
beside its panels share this measure."""

from __future__ import annotations

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure


def legend_gap_inches(figure: Figure) -> float:
    """Inches between the panels' right edge (tick labels included) and the legend's left;
    asserts first that the legend lies inside the figure and clear of every panel."""
    canvas = FigureCanvasAgg(figure)
    canvas.draw()
    renderer = canvas.get_renderer()
    [legend] = figure.legends
    box = legend.get_window_extent(renderer)
    panels = [axis.get_tightbbox(renderer) for axis in figure.axes]
    # half a pixel: the edge's rounding
    assert box.x1 <= figure.bbox.x1 + 0.5, "the legend runs past the figure's right edge"
    assert all(not box.overlaps(panel) for panel in panels), "the legend covers a panel"
    return (box.x0 - max(panel.x1 for panel in panels)) / figure.dpi
