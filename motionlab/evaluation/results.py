"""Printing and saving evaluation results (``results.json``, ``results.csv``)."""

from __future__ import annotations

import csv
import json
from pathlib import Path
from typing import Any


def format_table(results: dict[str, Any], metric: str = "actions") -> str:
    """Actions x milliseconds, then the average; missing actions say so in their row."""
    ms = results["ms"]
    rows = results[metric]
    width = max([len(a) for a in [*rows, *results["missing_actions"], "average"]])
    header = f"{'ms':<{width}} | " + " | ".join(f"{m:>5}" for m in ms)
    lines = [f"{results['model']} ({results['protocol']['name']})", header, "-" * len(header)]
    for action, values in rows.items():
        lines.append(f"{action:<{width}} | " + " | ".join(f"{values[str(m)]:5.2f}" for m in ms))
    for action in results["missing_actions"]:
        lines.append(
            f"{action:<{width}} | "
            + " | ".join(f"{'-':>5}" for _ in ms)
            + "   (no test recordings)"
        )
    lines.append("-" * len(header))
    average = results["average"]
    if average:
        label = f"average ({len(rows)})" if results["missing_actions"] else "average"
        lines.append(f"{label:<{width}} | " + " | ".join(f"{average[str(m)]:5.2f}" for m in ms))
    return "\n".join(lines)


def write_results(results: dict[str, Any], folder: str | Path) -> list[Path]:
    """Write ``results.json`` and ``results.csv`` (one row per action, then the average)."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    json_file = folder / "results.json"
    json_file.write_text(json.dumps(results, indent=2) + "\n")
    csv_file = folder / "results.csv"
    ms = results["ms"]
    with csv_file.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["model", "metric", "action", *ms])
        for action, values in results["actions"].items():
            writer.writerow(
                [results["model"], "euler", action, *(f"{values[str(m)]:.6f}" for m in ms)]
            )
        for action in results["missing_actions"]:
            writer.writerow([results["model"], "euler", action, *([""] * len(ms))])
        if results["average"]:
            writer.writerow(
                [
                    results["model"],
                    "euler",
                    "average",
                    *(f"{results['average'][str(m)]:.6f}" for m in ms),
                ]
            )
    return [json_file, csv_file]
