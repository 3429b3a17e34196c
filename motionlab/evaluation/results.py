"""Printing and saving evaluation results (``results.json``, ``results.csv``)."""

from __future__ import annotations

import csv
import json
from pathlib import Path
from typing import Any

from motionlab.evaluation.protocol import METRICS

#: How each metric is shown: title and number format.
SHOWN = {"euler": ("Euler-angle error", "5.2f"), "mm": ("3D joint position error (mm)", "5.1f")}


def format_tables(results: dict[str, Any]) -> str:
    """Every metric's table, one after the other."""
    return "\n\n".join(
        format_table(results, metric)
        for metric, suffix in METRICS.items()
        if "actions" + suffix in results
    )


def format_table(results: dict[str, Any], metric: str = "euler") -> str:
    """Actions x milliseconds, then the average; missing actions say so in their row."""
    suffix, (title, number) = METRICS[metric], SHOWN[metric]
    ms = results["ms"]
    rows = results["actions" + suffix]
    width = max([len(a) for a in [*rows, *results["missing_actions"], "average (15)"]])
    header = f"{'ms':<{width}} | " + " | ".join(f"{m:>5}" for m in ms)
    lines = [
        f"{results['model']}: {title} ({results['protocol']['name']})",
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
    json_file.write_text(json.dumps(results, indent=2) + "\n")
    csv_file = folder / "results.csv"
    ms = results["ms"]
    with csv_file.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["model", "metric", "action", *ms])
        for metric, suffix in METRICS.items():
            if "actions" + suffix not in results:
                continue
            for action, values in results["actions" + suffix].items():
                writer.writerow(
                    [results["model"], metric, action, *(f"{values[str(m)]:.6f}" for m in ms)]
                )
            for action in results["missing_actions"]:
                writer.writerow([results["model"], metric, action, *([""] * len(ms))])
            average = results["average" + suffix]
            if average:
                writer.writerow(
                    [results["model"], metric, "average", *(f"{average[str(m)]:.6f}" for m in ms)]
                )
    return [json_file, csv_file]


def print_and_write(results: dict[str, Any], folder: str | Path, quiet: bool = False) -> list[Path]:
    """What every command ends with: the tables on the terminal, the files in its run folder."""
    if not quiet:
        print(format_tables(results))
    files = write_results(results, folder)
    print("wrote " + ", ".join(str(f) for f in files))
    return files
