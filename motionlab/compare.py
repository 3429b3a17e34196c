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
from pathlib import Path

from motionlab.config.friendly import friendly_errors
from motionlab.data.window_draws import OFFICIAL, PROTOCOLS
from motionlab.evaluation.intervals import Bootstrap
from motionlab.evaluation.metrics import METRIC_REGISTRY
from motionlab.reporting.comparison import compare, format_comparison, load


@friendly_errors
def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run_a", type=Path)
    parser.add_argument("run_b", type=Path)
    parser.add_argument("--protocol", default=OFFICIAL.name, choices=PROTOCOLS)
    parser.add_argument("--metric", default="euler", choices=list(METRIC_REGISTRY))
    parser.add_argument("--resamples", type=int, default=1000)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    a, b = load(args.run_a), load(args.run_b)
    bootstrap = Bootstrap(resamples=args.resamples, seed=args.seed)
    ms, differences = compare(a, b, args.protocol, args.metric, bootstrap)
    names = (f"{a.model} ({args.run_a})", f"{b.model} ({args.run_b})")
    print(format_comparison(names, ms, differences, args.protocol, args.metric))


if __name__ == "__main__":
    main()
