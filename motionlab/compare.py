"""Two runs compared on the same windows: is their difference real?

    python -m motionlab.compare RUN_A RUN_B                       # official protocol, Euler
    python -m motionlab.compare RUN_A RUN_B --protocol random256 --metric mm

RUN_A and RUN_B are results.json files or folders holding one. For each action both runs
scored, and for the average over those actions, prints the mean difference B - A at each
reported horizon with its 95% paired-bootstrap interval (the windows resampled together
for both runs, which removes what the two share: a hard window is hard for both). An
interval that excludes 0 says the difference is unlikely to come from the windows drawn.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np

from motionlab.evaluation.intervals import Bootstrap, average_interval, paired_difference
from motionlab.reporting.protocols import per_window_views


def load(path: Path) -> dict[str, Any]:
    file = path / "results.json" if path.is_dir() else path
    if not file.is_file():
        raise SystemExit(f"error: {path}: no results.json there")
    return json.loads(file.read_text())


def windows_of(results: dict[str, Any], protocol: str) -> dict[str, list] | None:
    """The windows a run scored under ``protocol`` (None when the file does not list them:
    a file from before protocols were added, whose windows are the official ones)."""
    scored = results.get("protocols", {}).get(protocol)
    return scored.get("windows") if scored else None


def compare(
    a: dict[str, Any], b: dict[str, Any], protocol: str, metric: str, bootstrap: Bootstrap
) -> tuple[list[int], dict[str, tuple[np.ndarray, np.ndarray]]]:
    """{action or "average": (mean difference b - a, interval (2, ms))}."""
    views_a, views_b = per_window_views(a), per_window_views(b)
    for name, views in (("A", views_a), ("B", views_b)):
        if metric not in views.get(protocol, {}):
            raise SystemExit(f"error: run {name} has no per-window {metric} errors for {protocol}")
    ms = [int(m) for m in a["ms"]]
    if ms != [int(m) for m in b["ms"]]:
        raise SystemExit(f"error: the runs report different horizons: {a['ms']} and {b['ms']}")
    windows_a, windows_b = windows_of(a, protocol), windows_of(b, protocol)
    actions = [x for x in views_a[protocol][metric] if x in views_b[protocol][metric]]
    if not actions:
        raise SystemExit("error: the two runs share no evaluated action")
    differences: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    paired: dict[str, np.ndarray] = {}
    for action in actions:
        if windows_a and windows_b and windows_a.get(action) != windows_b.get(action):
            raise SystemExit(f"error: {action}: the runs scored different windows")
        errors_a, errors_b = views_a[protocol][metric][action], views_b[protocol][metric][action]
        differences[action] = paired_difference(errors_a, errors_b, bootstrap, action)
        paired[action] = errors_b - errors_a
    mean = np.mean([d[0] for d in differences.values()], axis=0)
    differences[f"average ({len(actions)})"] = (mean, average_interval(paired, bootstrap))
    return ms, differences


def format_comparison(
    names: tuple[str, str], ms: list[int], differences: dict, protocol: str, metric: str
) -> str:
    digits = 3 if metric == "euler" else 1
    lines = [
        f"B - A, {protocol}, {metric}: A = {names[0]}, B = {names[1]}",
        "| action | " + " | ".join(f"{m} ms" for m in ms) + " |",
        "|---|" + "---|" * len(ms),
    ]
    for action, (mean, bounds) in differences.items():
        cells = []
        for i in range(len(ms)):
            real = "" if bounds[0, i] <= 0 <= bounds[1, i] else " *"
            cells.append(
                f"{mean[i]:+.{digits}f} [{bounds[0, i]:+.{digits}f}, {bounds[1, i]:+.{digits}f}]"
                + real
            )
        lines.append(f"| {action} | " + " | ".join(cells) + " |")
    lines.append("* the 95% paired interval excludes 0")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run_a", type=Path)
    parser.add_argument("run_b", type=Path)
    parser.add_argument("--protocol", default="srnn8")
    parser.add_argument("--metric", default="euler", choices=["euler", "mm"])
    parser.add_argument("--resamples", type=int, default=1000)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    a, b = load(args.run_a), load(args.run_b)
    bootstrap = Bootstrap(resamples=args.resamples, seed=args.seed)
    ms, differences = compare(a, b, args.protocol, args.metric, bootstrap)
    names = (f"{a['model']} ({args.run_a})", f"{b['model']} ({args.run_b})")
    print(format_comparison(names, ms, differences, args.protocol, args.metric))


if __name__ == "__main__":
    main()
