"""Load and evaluation times of the foundation: cold parse, cached load, three baselines.

    python benchmarks/load_and_evaluate.py [--data PATH]

Cold: a fresh, empty cache (the text of every recording is parsed). Cached: the same
load again. Then the protocol for zero-velocity and running averages of 2 and 4 frames,
all 1000 ms, from the cached data - the cost of `python -m motionlab.evaluate` after
start-up; and the protocol for a 1024-unit seq2seq GRU on every test window (1000 ms),
of the data given and of a small synthetic release with all 15 actions (120 windows,
the full protocol; the shared copy has test recordings for 11).
Each timing is the median of --repeats runs.
"""

from __future__ import annotations

import argparse
import logging
import os
import statistics
import tempfile
import time
from pathlib import Path

from motionlab.data import load_motion_data
from motionlab.data.synthetic import write_synthetic_release
from motionlab.evaluation.runner import evaluate_model
from motionlab.models import RunningAverage, Seq2SeqGRU

DEFAULT_DATA = Path(__file__).resolve().parents[2] / "shared/data/h3.6m.zip"


def timed(function, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", default=os.environ.get("MOTIONLAB_H36M") or DEFAULT_DATA)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    logging.disable(logging.WARNING)  # the missing-file warning, once per load

    with tempfile.TemporaryDirectory() as cache:

        def load():
            return load_motion_data(args.data, one_hot=False, allow_missing=True, cache_dir=cache)

        cold = timed(load, 1)
        cached = timed(load, args.repeats)
        data = load()
        baselines = [RunningAverage(k) for k in (1, 2, 4)]
        evaluation = timed(lambda: [evaluate_model(m, data, 1000) for m in baselines], args.repeats)

        def load_and_evaluate_all():
            loaded = load()
            return [evaluate_model(m, loaded, 1000) for m in baselines]

        together = timed(load_and_evaluate_all, args.repeats)
        # a trained model costs what an untrained one of the same size costs
        network = Seq2SeqGRU(data.width, 1024)
        learned = timed(lambda: evaluate_model(network, data, 1000), args.repeats)
        full = load_motion_data(
            write_synthetic_release(Path(cache) / "synthetic", subjects=(1, 5)),
            one_hot=False,
            allow_missing=True,
            cache_dir=cache,
        )
        network_full = Seq2SeqGRU(full.width, 1024)  # its own never-moving columns
        learned_full = timed(lambda: evaluate_model(network_full, full, 1000), args.repeats)

    print(f"data: {args.data} ({len(data.evaluable_actions)} evaluable actions)")
    print(f"{'step':<44} {'seconds':>8}")
    print(f"{'cold load (parse every recording)':<44} {cold:8.2f}")
    print(f"{'cached load':<44} {cached:8.2f}")
    print(f"{'evaluate 3 baselines (data in memory)':<44} {evaluation:8.2f}")
    print(f"{'cached load + evaluate 3 baselines':<44} {together:8.2f}")
    windows = len(data.evaluable_actions) * 8
    print(f"{f'evaluate 1024-unit seq2seq ({windows} windows x 25)':<44} {learned:8.2f}")
    full_windows = len(full.evaluable_actions) * 8
    label = f"same, synthetic release ({full_windows} windows x 25)"
    print(f"{label:<44} {learned_full:8.2f}")
    print(
        f"cold / cached load: {cold / cached:.1f}x; target for cached load + 3 baselines: < 5 s "
        f"({'met' if together < 5 else 'NOT met'}); target for the full protocol of a "
        f"trained model: < 1 s ({'met' if learned_full < 1 else 'NOT met'})"
    )


if __name__ == "__main__":
    main()
