"""Printing and saving evaluation results (``results.json``, ``results.csv``)."""

from __future__ import annotations

import csv
import json
from pathlib import Path
from typing import Any

from motionlab.evaluation.protocol import METRICS

#: Paper rows of runs made without an experiment preset (e.g. ``motionlab.evaluate``).
#: Beside results.json, a training run's in-training evaluation (step, action, ms, error).
VALIDATION_FILE = "validation.csv"

ROW_OF_MODEL = {
    "zero_velocity": "Zero-velocity",
    "running_average_2": "Running avg. 2",
    "running_average_4": "Running avg. 4",
}


def paper_row(results: dict[str, Any]) -> str:
    """The table row a results file belongs to: its own ``row``, a baseline's paper row,
    or else the model's name."""
    return results.get("row") or ROW_OF_MODEL.get(results["model"], results["model"])


def counts_for(results: dict[str, Any], action: str) -> bool:
    """Whether a run's numbers for ``action`` belong in the tables: a single-action model
    counts only for the action it was trained on."""
    trained_on = results.get("trained_on", "all")
    return not isinstance(trained_on, str) or trained_on in ("all", action)


#: How each metric is shown: title and number format.
SHOWN = {"euler": ("Euler-angle error", "5.2f"), "mm": ("3D joint position error (mm)", "5.1f")}


def format_tables(results: dict[str, Any]) -> str:
    """Every protocol's tables (every metric's, one after the other)."""
    return "\n\n".join(
        format_table({**results, **scored}, metric)
        for scored in protocol_views(results)
        for metric, suffix in METRICS.items()
        if "actions" + suffix in scored
    )


def protocol_views(results: dict[str, Any]) -> list[dict[str, Any]]:
    """Each protocol's part of a results file; a file from before protocols were added
    holds one, the official protocol's, at its top level."""
    return list(results.get("protocols", {}).values()) or [results]


def compact_json(value: Any, indent: int = 2, depth: int = 0) -> str:
    """JSON with objects indented and lists of numbers (or of lists of numbers, e.g.
    each window's errors) on one line each: readable, and a tenth of ``indent=2``'s size."""
    pad, inner = " " * indent * depth, " " * indent * (depth + 1)
    if isinstance(value, dict) and value:
        items = [
            f"{inner}{json.dumps(str(k))}: {compact_json(v, indent, depth + 1)}"
            for k, v in value.items()
        ]
        return "{\n" + ",\n".join(items) + "\n" + pad + "}"
    if isinstance(value, list) and value and not _numeric(value):
        items = [f"{inner}{compact_json(v, indent, depth + 1)}" for v in value]
        return "[\n" + ",\n".join(items) + "\n" + pad + "]"
    return json.dumps(value, separators=(", ", ": "))


def _numeric(values: list) -> bool:
    return all(isinstance(v, (int, float)) or (isinstance(v, list) and _numeric(v)) for v in values)


def format_table(results: dict[str, Any], metric: str = "euler") -> str:
    """Actions x milliseconds, then the average; missing actions say so in their row."""
    suffix, (title, number) = METRICS[metric], SHOWN[metric]
    ms = results["ms"]
    rows = results["actions" + suffix]
    width = max([len(a) for a in [*rows, *results["missing_actions"], "average (15)"]])
    header = f"{'ms':<{width}} | " + " | ".join(f"{m:>5}" for m in ms)
    windows = results["protocol"].get("windows")
    count = f", {sum(windows.values())} windows" if isinstance(windows, dict) else ""
    lines = [
        f"{results['model']}: {title} ({results['protocol']['name']}{count})",
        header,
        "-" * len(header),
    ]
    for action, values in rows.items():
        lines.append(f"{action:<{width}} | " + " | ".join(f"{values[str(m)]:{number}}" for m in ms))
    for action in results["missing_actions"]:
        lines.append(
            f"{action:<{width}} | "
            + " | ".join(f"{'-':>5}" for _ in ms)
            + "   (no test recordings)"
        )
    lines.append("-" * len(header))
    average = results["average" + suffix]
    if average:
        label = f"average ({len(rows)})" if results["missing_actions"] else "average"
        lines.append(f"{label:<{width}} | " + " | ".join(f"{average[str(m)]:{number}}" for m in ms))
    return "\n".join(lines)


def write_results(results: dict[str, Any], folder: str | Path) -> list[Path]:
    """Write ``results.json`` and ``results.csv`` (per metric: each action, then the average)."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    json_file = folder / "results.json"
    json_file.write_text(compact_json(results) + "\n")
    csv_file = folder / "results.csv"
    ms = results["ms"]
    with csv_file.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["model", "protocol", "metric", "action", "bound", *ms])
        for scored in protocol_views(results):
            protocol = scored["protocol"]["name"]
            for metric, suffix in METRICS.items():
                if "actions" + suffix not in scored:
                    continue
                intervals = scored.get("intervals", {}).get(metric, {})
                rows = {**scored["actions" + suffix]}
                if scored["average" + suffix]:
                    rows["average"] = scored["average" + suffix]
                for action, values in rows.items():
                    lead = [results["model"], protocol, metric, action]
                    writer.writerow([*lead, "mean", *(f"{values[str(m)]:.6f}" for m in ms)])
                    for i, bound in enumerate(("low", "high")):
                        if action in intervals:
                            cells = (f"{intervals[action][str(m)][i]:.6f}" for m in ms)
                            writer.writerow([*lead, bound, *cells])
                for action in results["missing_actions"]:
                    writer.writerow(
                        [results["model"], protocol, metric, action, "mean", *([""] * len(ms))]
                    )
    return [json_file, csv_file]


def print_and_write(results: dict[str, Any], folder: str | Path, quiet: bool = False) -> list[Path]:
    """What every command ends with: the tables on the terminal, the files in its run folder."""
    if not quiet:
        print(format_tables(results))
    files = write_results(results, folder)
    print("wrote " + ", ".join(str(f) for f in files))
    return files
