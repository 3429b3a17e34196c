"""The paper's-budget figure: a row's 100,000-step run against its 10,000-step seeds and
the paper, from hand-written results and validation.csv files."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from figure_layout import legend_gap_inches

from motionlab.reporting.budget_figure import budget_figure, budget_panels
from motionlab.reporting.paper import find_results, write_report

ROW = "Residual sup. (MA)"
# The paper's Residual sup. (MA) cells (Martinez et al. 2017, Tables 1 and 2), at 80/400 ms
PAPER_WALKING = {80: 0.28, 400: 0.81}
PAPER_EATING = {80: 0.23, 400: 0.76}


def run(folder: Path, steps: int, seed: int, errors: dict[int, dict[str, dict[int, float]]]):
    """A results.json of ROW over walking and eating, and its validation.csv:
    ``errors`` is step -> action -> ms -> Euler error; 10,000 steps in bf16, longer in
    fp32 (precision follows the machine, so the two budgets' runs may differ in it)."""
    folder.mkdir(parents=True)
    results = {
        "model": "m",
        "row": ROW,
        "trained_on": "all",
        "seed": seed,
        "step": steps,
        "checkpoint": "final",
        "provenance": {"precision": "bf16-mixed" if steps == 10_000 else "32-true"},
        "ms": [80, 160, 320, 400],
        "actions": {
            a: {"80": 0.3, "160": 0.5, "320": 0.7, "400": 0.8} for a in ("walking", "eating")
        },
    }
    (folder / "results.json").write_text(json.dumps(results))
    lines = ["step,action,ms,euler"]
    for step, by_action in errors.items():
        for action, by_ms in by_action.items():
            lines += [f"{step},{action},{ms},{error}" for ms, error in by_ms.items()]
    (folder / "validation.csv").write_text("\n".join(lines) + "\n")


def both(walking: float, eating: float) -> dict[str, dict[int, float]]:
    """walking and eating at 80 ms, and 0.5 more at 400 ms."""
    return {
        "walking": {80: walking, 400: walking + 0.5},
        "eating": {80: eating, 400: eating + 0.5},
    }


@pytest.fixture
def record(tmp_path: Path) -> Path:
    run(tmp_path / "s0", 10_000, 0, {1000: both(0.50, 0.40), 10_000: both(0.40, 0.30)})
    run(tmp_path / "s1", 10_000, 1, {1000: both(0.52, 0.44), 10_000: both(0.42, 0.30)})
    run(
        tmp_path / "long",
        100_000,
        0,
        {1000: both(0.51, 0.41), 50_000: both(0.35, 0.25), 100_000: both(0.30, 0.20)},
    )
    return tmp_path


def test_each_view_has_the_long_run_the_seeds_and_the_paper(record: Path) -> None:
    walking, average = budget_panels(find_results(record))
    assert walking.title == f"{ROW}: walking"
    assert average.title == f"{ROW}: average over 2 actions"
    assert walking.long[80] == {1000: 0.51, 50_000: 0.35, 100_000: 0.30}
    assert average.long[80] == pytest.approx({1000: 0.46, 50_000: 0.30, 100_000: 0.25})
    assert average.long[400] == pytest.approx({1000: 0.96, 50_000: 0.80, 100_000: 0.75})
    assert sorted(s[80][1000] for s in average.seeds) == pytest.approx([0.45, 0.48])
    assert walking.paper == PAPER_WALKING
    assert average.paper == pytest.approx(
        {m: (PAPER_WALKING[m] + PAPER_EATING[m]) / 2 for m in (80, 400)}
    )


def test_the_figure_draws_the_long_run_the_seed_band_and_the_paper(record: Path) -> None:
    figure = budget_figure(budget_panels(find_results(record)))
    assert figure is not None
    axis = figure.axes[0]  # walking
    lines = {line.get_label(): line for line in axis.get_lines()}
    assert list(lines["80 ms, 100k steps (fp32)"].get_xdata()) == [1000, 50_000, 100_000]
    assert list(lines["80 ms, 100k steps (fp32)"].get_ydata()) == [0.51, 0.35, 0.30]
    assert list(lines["400 ms, paper"].get_ydata()) == [0.81, 0.81]
    # walking 80 ms at step 1000: seeds 0.50 and 0.52, mean 0.51, std 0.0141
    [band] = [c for c in axis.collections if c.get_label().startswith("80 ms, 10k steps")]
    assert band.get_label() == "80 ms, 10k steps (bf16): 2 seeds, mean ± 2 std"
    vertices = band.get_paths()[0].vertices
    at_first = vertices[np.isclose(vertices[:, 0], 1000)][:, 1]
    std = np.std([0.50, 0.52], ddof=1)
    assert at_first.min() == pytest.approx(0.51 - 2 * std)
    assert at_first.max() == pytest.approx(0.51 + 2 * std)
    assert axis.get_xscale() == "log"


def test_the_report_shows_the_figure_under_the_budget_section(record: Path) -> None:
    write_report(record)
    assert (record / "budget.png").is_file()
    budget = (record / "report.md").read_text().split("## The paper's budget")[1]
    assert "![The paper's budget, by training step](budget.png)" in budget.split("\n## ")[0]


def test_no_figure_without_a_long_run(record: Path) -> None:
    runs = [r for r in find_results(record) if r.trained_steps == 10_000]
    assert budget_panels(runs) == []
    assert budget_figure([]) is None


def test_a_single_action_row_is_drawn_for_its_action_beside_seeds_of_that_action(
    tmp_path: Path,
) -> None:
    """Zero noise (SA) at 100k on walking: one panel, walking, and of the 10k runs only the
    one trained on walking (the eating run is another action's model, not a seed)."""
    for name, steps, action, error in (
        ("walk", 10_000, "walking", 0.60),
        ("eat", 10_000, "eating", 0.90),
        ("long", 100_000, "walking", 0.45),
    ):
        run(tmp_path / name, steps, 0, {1000: {action: {80: error, 400: error + 0.5}}})
        file = tmp_path / name / "results.json"
        data = json.loads(file.read_text())
        data.update(row="Zero noise (SA)", trained_on=action)
        file.write_text(json.dumps(data))
    [panel] = budget_panels(find_results(tmp_path))
    assert panel.title == "Zero noise (SA): walking"
    assert panel.long == {80: {1000: 0.45}, 400: {1000: 0.95}}
    assert panel.seeds == [{80: {1000: 0.60}, 400: {1000: 1.10}}]
    assert panel.paper == {80: 0.44, 400: 1.34}  # the paper's Table 1, walking


def test_the_legend_sits_beside_the_last_panel_inside_the_figure(record: Path) -> None:
    figure = budget_figure(budget_panels(find_results(record)))
    assert figure is not None
    assert 0 <= legend_gap_inches(figure) < 0.25
