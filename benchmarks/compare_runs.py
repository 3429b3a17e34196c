"""Two training runs' errors side by side: e.g. the same seed in fp32 and in bf16-mixed.

    python benchmarks/compare_runs.py RUN_A RUN_B [--metric euler|mm|mpjpe]

Each RUN is a run folder (with results.json) or a results.json. Prints a markdown table
per action and the average: A, B and B - A at every evaluated horizon, then the largest
absolute difference, and each run's precision, seed, steps and wall time when known.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from motionlab.evaluation.metrics import METRIC_REGISTRY
from motionlab.evaluation.schema import Results, read_results


def load(path: str) -> tuple[Path, Results]:
    file = Path(path)
    if file.is_dir():
        file = file / "results.json"
    return file.parent, read_results(file)


def wall_time(run: Path) -> str:
    """From the Hydra config written at the start to results.json written at the end."""
    start, end = run / ".hydra" / "config.yaml", run / "results.json"
    if not (start.is_file() and end.is_file()):
        return "?"
    return f"{(end.stat().st_mtime - start.stat().st_mtime) / 60:.1f} min"


def describe(run: Path, results: Results) -> str:
    trainer = (results.config or {}).get("trainer", {})
    seed, step = "?" if results.seed is None else results.seed, results.step or "?"
    return (
        f"{run}: precision {trainer.get('precision', '?')}, seed {seed}, "
        f"{step} steps, wall {wall_time(run)}"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run_a")
    parser.add_argument("run_b")
    parser.add_argument("--metric", choices=list(METRIC_REGISTRY), default="euler")
    args = parser.parse_args()
    (run_a, a), (run_b, b) = load(args.run_a), load(args.run_b)
    actions_a = a.first.actions_of(args.metric) or {}
    actions_b = b.first.actions_of(args.metric) or {}
    ms = [m for m in a.ms if m in b.ms]
    rows = {
        action: (actions_a[action], actions_b[action])
        for action in actions_a
        if action in actions_b
    }
    rows[f"average ({len(rows)})"] = (
        a.first.average_of(args.metric) or {},
        b.first.average_of(args.metric) or {},
    )
    number = f".{METRIC_REGISTRY[args.metric].digits + 1}f"
    print("A = " + describe(run_a, a))
    print("B = " + describe(run_b, b))
    print()
    print("| action | " + " | ".join(f"A {m} | B {m} | B-A {m}" for m in ms) + " |")
    print("|---" * (1 + 3 * len(ms)) + "|")
    largest = 0.0
    for action, (row_a, row_b) in rows.items():
        cells = []
        for m in ms:
            x, y = row_a[str(m)], row_b[str(m)]
            largest = max(largest, abs(y - x))
            difference = f"{y - x:+{number}}"
            if float(difference) == 0:  # no "-0.000"
                difference = difference.replace("-", "+")
            cells += [f"{x:{number}}", f"{y:{number}}", difference]
        print(f"| {action} | " + " | ".join(cells) + " |")
    print()
    print(f"largest |B - A|: {largest:{number}}")


if __name__ == "__main__":
    main()
