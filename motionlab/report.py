"""Gather finished runs into the paper's tables, with the published numbers beside ours.

    python -m motionlab.report outputs/multirun/<date>/<time>      # a sweep
    python -m motionlab.report outputs                              # everything run so far
    python -m motionlab.report results                              # the record: RESULTS.md

Writes report.md, report.csv and figure3.png (error vs time) into the folder (or --out)
and prints the tables. Several seeds of a row give mean +- std; a row or action that was
not run (or could not be evaluated) shows as missing, never dropped.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from motionlab.config.friendly import friendly_errors
from motionlab.evaluation.schema import ResultsError
from motionlab.reporting.paper import write_report


def record_markdown(args: argparse.Namespace) -> Path | None:
    """The record's own markdown when ``folder`` is the record (a ``results/`` folder beside
    a ``RESULTS.md``) and no other output was asked for: regenerating the record rewrites
    its files and writes nothing else into ``results/``."""
    record = args.folder.resolve().parent / "RESULTS.md"
    if args.out is None and args.folder.resolve().name == "results" and record.is_file():
        return record
    return None


@friendly_errors
def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", type=Path, help="a run or multirun folder (searched recursively)")
    parser.add_argument("--out", type=Path, default=None, help="where to write (default: folder)")
    parser.add_argument(
        "--markdown", type=Path, default=None, help="the markdown file (default: OUT/report.md)"
    )
    args = parser.parse_args(argv)
    if not args.folder.is_dir():
        raise ResultsError(f"{args.folder}: no such folder; give a run or multirun folder")
    files = write_report(args.folder, args.out, args.markdown or record_markdown(args))
    print("wrote " + ", ".join(map(str, files)))


if __name__ == "__main__":
    main()
