"""Time of each protocol for the paper's 1024-unit model, and of the bootstrap intervals.

    python benchmarks/protocols.py [--data PATH] [--repeats 3]

On the data given (every action with test recordings; the shared copy has 11), with a
1024-unit Seq2SeqGRU in fp32 (weights as initialised: the cost does not depend on them),
1000 ms forecasts: ``srnn8`` (88 windows there), ``random256`` (2,816) and ``all`` at the
default stride of 10 frames; then the bootstrap intervals of a whole results file (all
three protocols, every action and the average, both metrics) recomputed from its
per-window errors. Targets: random256 under 10 s, all under 60 s, the bootstrap under 2 s.
Each timing is the median of --repeats runs, measured one after another in this process.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np
import torch

from motionlab.data import load_motion_data
from motionlab.evaluation.intervals import Bootstrap
from motionlab.evaluation.runner import evaluate_model, window_intervals
from motionlab.models import Seq2SeqGRU

DEFAULT_DATA = Path(__file__).resolve().parents[2] / "shared/data/h3.6m.zip"


def timed(function, repeats: int) -> tuple[float, object]:
    times, value = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        value = function()
        times.append(time.perf_counter() - start)
    return statistics.median(times), value


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", type=Path, default=DEFAULT_DATA)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    data = load_motion_data(args.data, actions="all", one_hot=False, allow_missing=True)
    torch.manual_seed(0)
    model = Seq2SeqGRU(data.width, 1024).eval()
    print(f"threads: {torch.get_num_threads()}, actions: {len(data.evaluable_actions)}")
    print(f"{'protocol':<12} {'windows':>8} {'s':>8}")
    results = None
    for protocol in ("srnn8", "random256", "all"):
        seconds, results = timed(
            lambda p=protocol: evaluate_model(model, data, 1000, protocols=(p,)), args.repeats
        )
        windows = sum(results["protocol"]["windows"].values())
        print(f"{protocol:<12} {windows:>8} {seconds:>8.2f}")
    seconds, everything = timed(
        lambda: evaluate_model(model, data, 1000, protocols=("srnn8", "random256", "all")), 1
    )
    print(f"{'all three':<12} {'':>8} {seconds:>8.2f}")

    def intervals() -> int:
        count = 0
        for scored in everything["protocols"].values():
            for metric in ("", "_mm"):
                at_ms = {a: np.asarray(v) for a, v in scored[f"per_window{metric}"].items()}
                count += len(window_intervals(at_ms, everything["ms"], Bootstrap()))
        return count

    seconds, cells = timed(intervals, args.repeats)
    print(f"bootstrap of a whole results file ({cells} action rows x 6 ms): {seconds:.2f} s")


if __name__ == "__main__":
    main()
