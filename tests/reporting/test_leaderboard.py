"""The leaderboard from hand-made results: the ranking, how each row's checkpoint is
named, the printed rows under their own protocol, STS-GCN's cumulative table and the
lessons' numbers, each checked against values worked out here."""

from __future__ import annotations

import numpy as np
import pytest
from figure_layout import legend_gap_inches

from motionlab.evaluation.intervals import Bootstrap
from motionlab.evaluation.schema import Results
from motionlab.reporting.board import board_of, leaderboard_only
from motionlab.reporting.leaderboard import leaderboard_section

MS = [80, 400, 1000]
ACTIONS = ("walking", "eating")
RNG = np.random.default_rng(0)
#: per action, 256 windows' errors at MS, the same hard and easy windows for every model
HARDNESS = {a: RNG.gamma(4.0, 10.0, size=(256, 1)) * np.array([0.2, 1.0, 2.0]) for a in ACTIONS}


def results(
    model: str,
    scale: float = 1.0,
    *,
    weights: str | None = None,
    step: int | None = None,
    selection: dict | None = None,
    curve: list[float] | None = None,
    ms: list[int] = MS,
    seed: int = 0,
    protocol: str = "random256",
) -> Results:
    """A random256 results file whose per-window MPJPE is ``scale`` x HARDNESS."""
    columns = [MS.index(m) for m in ms]
    per_window = {a: (scale * HARDNESS[a][:, columns]).tolist() for a in ACTIONS}
    means = {a: np.mean(per_window[a], axis=0) for a in ACTIONS}
    scores = {
        "actions_mpjpe": {
            a: {str(m): float(v) for m, v in zip(ms, means[a], strict=True)} for a in ACTIONS
        },
        "average_mpjpe": {
            str(m): float(np.mean([means[a][i] for a in ACTIONS])) for i, m in enumerate(ms)
        },
        "per_window_mpjpe": per_window,
        **({"per_frame_mpjpe": {a: curve for a in ACTIONS}} if curve else {}),
    }
    return Results.from_dict(
        {
            "model": model,
            "ms": ms,
            "protocols": {protocol: scores},
            "config": {"model": {"weights": weights}, "data": {"train_subjects": [1, 6, 7, 8, 9]}},
            **({"step": step, "seed": seed, "row": model} if step else {}),
            **({"selection": selection} if selection else {}),
        }
    )


def board(*runs: Results) -> str:
    return "\n".join(leaderboard_section(board_of(runs, Bootstrap(resamples=200))))


@pytest.fixture(scope="module")
def text() -> str:
    s11 = {"rule": "s11", "title": "chosen on S11", "headline": True}
    oracle = {"rule": "test", "title": "chosen on S5 (oracle)", "headline": False}
    return board(
        results("STS-GCN (h36_3d_25frames_ckpt)", 1.2, weights="w", curve=list(range(1, 26))),
        results("STS-GCN (h36_3d_2frames_ckpt)", 1.0, weights="w", curve=[10.0, 20.0], ms=[80]),
        results("Mine", 1.0, step=100, selection=s11),
        results("Mine", 0.9, step=80, selection=oracle),
    )


def test_rows_are_ranked_at_1000_ms_with_their_checkpoint_rule(text: str) -> None:
    table = text[text.index("### random256") :]
    ranked = [
        line.split(" | ")[1]
        for line in table.splitlines()
        if line.startswith("| ") and line[2].isdigit()
    ]
    # 0.9 x < 1.0 x < 1.2 x; the 2-frame model is not ranked
    assert ranked == [
        "Mine · chosen on S5 (oracle)",
        "Mine · chosen on S11",
        "STS-GCN (h36_3d_25frames_ckpt)",
    ]
    assert "| STS-GCN (h36_3d_25frames_ckpt) | released weights | 1 |" in table
    first = next(line for line in table.splitlines() if line.startswith("| 1 |"))
    assert first.startswith("| 1 | Mine · chosen on S5 (oracle) | chosen on S5 (oracle) | 1 | ")
    at_1000 = 0.9 * np.mean([HARDNESS[a][:, 2].mean() for a in ACTIONS])
    assert first.split(" | ")[4] == "1 seed"  # trained once: no spread to give
    assert first.split(" | ")[7].startswith(f"{at_1000:.1f} [")


def test_printed_rows_stand_under_the_protocol_their_paper_used(text: str) -> None:
    random256 = text[text.index("### random256") : text.index("Neighbours")]
    assert "HisRepItself (*printed*" in random256
    assert "10.1 (cumulative)" in random256  # STS-GCN's printed 80 ms
    assert "PGBIG (*printed*" not in random256  # printed on every window, not random256


def test_stsgcn_cumulative_table_is_the_mean_up_to_each_horizon(text: str) -> None:
    table = text[text.index("**STS-GCN as its paper prints it**") :]
    own = next(line for line in table.splitlines() if line.startswith("| released, each horizon"))
    assert own.split(" | ")[1] == "15.0"  # the 2-frame model: mean of 10 and 20
    full = next(
        line
        for line in table.splitlines()
        if line.startswith("| STS-GCN (h36_3d_25frames_ckpt): cumulative")
    )
    # frames 1..n of the curve 1, 2, ..., 25: mean (n + 1) / 2 at 80, 160, 320, 400, 560, 1000 ms
    assert full.split(" | ")[1:] == ["1.5", "2.5", "4.5", "5.5", "7.5", "13.0 |"]
    at = next(
        line
        for line in table.splitlines()
        if line.startswith("| STS-GCN (h36_3d_25frames_ckpt): at")
    )
    assert at.split(" | ")[1:] == ["2.0", "4.0", "8.0", "10.0", "14.0", "25.0 |"]


def test_a_row_of_several_seeds_gives_their_spread() -> None:
    text = board(results("Mine", 1.0, step=100, seed=0), results("Mine", 1.1, step=100, seed=1))
    row = next(line for line in text.splitlines() if line.startswith("| 1 | Mine · last |"))
    at_1000 = np.mean([HARDNESS[a][:, 2].mean() for a in ACTIONS])
    cells = row.split(" | ")
    assert cells[3:5] == ["2", f"{0.1 * at_1000 / np.sqrt(2):.1f}"]  # two values' sample std
    assert cells[7].startswith(f"{1.05 * at_1000:.1f} [")  # the seeds' mean


def test_a_cumulative_paper_is_met_by_its_own_measure(text: str) -> None:
    # STS-GCN printed 75.6 at 1000 ms as the mean over 25 frames; the curve 1 ... 25 has 13.0
    assert "STS-GCN (its 25-frame model, cumulative as printed) -62.6 mm" in text


def test_a_held_out_run_scored_at_its_last_checkpoint_joins_the_other_seeds_last() -> None:
    last = {"rule": "last", "title": "last", "headline": False}
    s11 = {"rule": "s11", "title": "chosen on S11", "headline": True}
    text = board(
        results("Mine", 1.0, step=100, seed=0),  # held out, no other rule scored
        results("Mine", 1.1, step=100, seed=1, selection=last),
        results("Mine", 0.9, step=100, seed=1, selection=s11),
    )
    rows = {
        cells[1]: cells[2:4]
        for line in text.splitlines()
        if line.startswith("| ") and line[2].isdigit() and (cells := line.split(" | "))
    }
    assert rows == {
        "Mine · chosen on S11": ["chosen on S11", "1"],
        "Mine · last": ["last (S11 held out)", "2"],
    }


def test_the_runs_of_a_row_are_the_seeds_it_scored_under_the_protocol() -> None:
    text = board(
        results("Mine", 1.0, step=100, seed=0, protocol="srnn8"),
        results("Mine", 1.0, step=100, seed=1),
        results("Mine", 1.1, step=100, seed=2),
    )
    random256 = text[text.index("### random256") :]
    row = next(line for line in random256.splitlines() if line.startswith("| 1 | Mine · last |"))
    assert row.split(" | ")[3] == "2"  # seed 0 was scored on srnn8 only
    srnn8 = text[text.index("### srnn8") : text.index("### random256")]
    row = next(line for line in srnn8.splitlines() if line.startswith("| 1 | Mine · last |"))
    assert row.split(" | ")[3:5] == ["1", "1 seed"]


def test_a_pair_with_a_row_trained_once_says_its_interval_is_over_windows_only() -> None:
    text = board(
        results("Mine", 1.0, step=100, seed=0), results("Theirs (w.pth)", 1.01, weights="w")
    )
    line = next(line for line in text.splitlines() if line.startswith("Neighbours"))
    assert line.startswith("Neighbours whose intervals overlap at 1000 ms, paired: Mine · last / ")
    assert line.endswith("(one seed: over windows only).")
    released_pair = board(results("A (a)", 1.0, weights="w"), results("B (b)", 1.01, weights="w"))
    assert "one seed" not in released_pair  # released weights are one model, not one seed


def test_released_weights_without_a_printed_number_are_named() -> None:
    text = board(results("Nobody's model (w.pth)", weights="w"), results("STARS (s)", weights="w"))
    assert "no printed number in `motionlab/reference/field3d.csv` to set beside: " in text
    assert "set beside: Nobody's model (w.pth)." in text  # STARS has its printed row


def test_the_lesson_on_test_set_selection_is_the_oracles_gain(text: str) -> None:
    gain = -0.1 * np.mean([HARDNESS[a][:, 2].mean() for a in ACTIONS])
    assert f"Mine {gain:+.1f} mm (random256) (the steps chosen: Mine on S11 100, on S5 80)." in text


def test_only_the_headline_rule_and_full_length_models_reach_the_other_sections() -> None:
    assert not leaderboard_only(
        results("Mine", step=100, selection={"rule": "s11", "headline": True})
    )
    assert leaderboard_only(
        results("Mine", step=100, selection={"rule": "test", "headline": False})
    )
    assert leaderboard_only(results("STS-GCN (x)", weights="w", ms=[80]))
    assert not leaderboard_only(results("STS-GCN (x)", weights="w"))


def test_the_figure_draws_each_ranked_row_and_the_printed_numbers_at_the_horizon() -> None:
    from motionlab.reporting.leaderboard_figure import leaderboard_figure

    s11 = {"rule": "s11", "title": "chosen on S11", "headline": True}
    oracle = {"rule": "test", "title": "chosen on S5 (oracle)", "headline": False}
    runs = (
        results("STS-GCN (h36_3d_25frames_ckpt)", 1.2, weights="w"),
        results("STS-GCN (h36_3d_2frames_ckpt)", 1.0, weights="w", ms=[80]),
        results("Mine", 1.0, step=100, selection=s11),
        results("Mine", 0.9, step=80, selection=oracle),
    )
    (axis,) = leaderboard_figure(board_of(runs, Bootstrap(resamples=50))).axes
    lines = {line.get_label(): line for line in axis.get_lines()}
    assert axis.get_title() == "random256"
    # the released model solid, the run's S11 choice dashed, its oracle dash-dotted; the
    # 2-frame model is not ranked, so not drawn
    styles = {label: line.get_linestyle() for label, line in lines.items()}
    assert {k: v for k, v in styles.items() if "printed" not in k} == {
        "STS-GCN (h36_3d_25frames_ckpt)": "-",
        "Mine · chosen on S11": "--",
        "Mine · chosen on S5 (oracle)": "-.",
    }
    oracle_line = lines["Mine · chosen on S5 (oracle)"]
    expected = [0.9 * np.mean([HARDNESS[a][:, i].mean() for a in ACTIONS]) for i in range(3)]
    np.testing.assert_allclose(oracle_line.get_ydata(), expected)
    # random256's printed numbers at the horizon (siMLPe's 109.4 at 1000 ms); STS-GCN's
    # cumulative means measure something else and are left out
    printed = lines["siMLPe (printed, random256)"]
    assert list(printed.get_xdata())[-1] == 1000 and list(printed.get_ydata())[-1] == 109.4
    assert not any(label.startswith("STS-GCN (printed") for label in lines)


def test_the_figures_legend_sits_beside_its_panels_inside_the_figure() -> None:
    from motionlab.reporting.leaderboard_figure import leaderboard_figure

    runs = [results(f"Model {k}", 1.0 + 0.1 * k, weights="w") for k in range(6)]
    figure = leaderboard_figure(board_of(runs, Bootstrap(resamples=50)))
    assert 0 <= legend_gap_inches(figure) < 0.25


def test_the_frame_figure_draws_each_run_apart_under_its_headline_rule() -> None:
    from motionlab.reporting.frame_figure import frame_figure, run_curves

    s11 = {"rule": "s11", "title": "chosen on S11", "headline": True}
    oracle = {"rule": "test", "title": "chosen on S5 (oracle)", "headline": False}
    spiked = [10.0 * k for k in range(1, 26)]
    spiked[-1] = 900.0  # one bad output frame, at 1000 ms
    runs = (
        results("STS-GCN (h36_3d_25frames_ckpt)", weights="w", curve=list(range(1, 26))),
        results("Mine", step=100, selection=s11, seed=0, curve=[5.0] * 25),
        results("Mine", step=100, selection=s11, seed=1, curve=spiked),
        results("Mine", step=80, selection=oracle, seed=0, curve=[1.0] * 25),
    )
    board = board_of(runs, Bootstrap(resamples=20))
    curves = run_curves(board)
    assert sorted(curves) == [
        "Mine · chosen on S11, seed 0",
        "Mine · chosen on S11, seed 1",
        "STS-GCN (h36_3d_25frames_ckpt)",
    ]
    # each run its own line, not the row's mean: seed 1's spike stays whole
    np.testing.assert_allclose(curves["Mine · chosen on S11, seed 1"], spiked)
    np.testing.assert_allclose(curves["STS-GCN (h36_3d_25frames_ckpt)"], range(1, 26))
    figure = frame_figure(board)
    assert figure is not None
    [line] = [x for x in figure.axes[0].get_lines() if x.get_label().endswith("seed 1")]
    assert list(line.get_xdata())[-1] == 1000 and list(line.get_ydata())[-1] == 900.0
    assert 0 <= legend_gap_inches(figure) < 0.25
