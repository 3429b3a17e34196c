"""Evaluation speed by windows per forward pass: each model's ``eval_batch`` against others.

    python benchmarks/eval_batch.py                  # 1 thread, 1024 windows, 1 s forecasts
    python benchmarks/eval_batch.py --threads 2 --models stsgcn residual

Each model (a ``conf/model`` preset, random weights: the speed does not depend on them)
forecasts the same 1024 random 50-frame windows 25 frames ahead in eval mode, split into
batches of each size in turn, round-robin (one pass of every size per round, so drift on
a shared machine hits all alike); the table gives the median seconds per pass and each
size's speed against the model's own ``eval_batch`` (the batch evaluation uses,
``motionlab/models/contract.py``). A ratio below 1 means that size is slower.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import torch
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from motionlab.models.contract import eval_batch_of, space_of
from motionlab.training.forecaster_config import build_forecaster

CONF = Path(__file__).resolve().parents[1] / "conf"
#: The standardised width of the multi-action data (54 pose columns, 15 label columns).
NORMALIZED_WIDTH = 69


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--windows", type=int, default=1024)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--batches", type=int, nargs="+", default=[2048, 256, 64, 16])
    parser.add_argument("--models", nargs="+", default=["residual", "stsgcn", "stars", "simlpe"])
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    torch.manual_seed(0)
    print(
        f"evaluation forward passes, {args.windows} windows, 25 frames ahead, "
        f"{args.threads} thread(s), median of {args.repeats} round-robin rounds"
    )
    print("| model | eval_batch | windows per pass | s | x eval_batch |")
    print("|---|---|---|---|---|")
    for preset in args.models:
        with initialize_config_dir(str(CONF), version_base=None):
            composed = compose("train", overrides=[f"model={preset}"])
        config = OmegaConf.to_container(composed.model, resolve=True)
        assert isinstance(config, dict)
        model, size = build_forecaster(config, NORMALIZED_WIDTH)
        model.eval()
        scale = 100.0 if space_of(model) == "xyz" else 1.0  # mm, as the data serves them
        observed = torch.randn(args.windows, 50, size) * scale
        own = eval_batch_of(model)
        sizes = sorted({own, *args.batches}, reverse=True)
        seconds = {b: [] for b in sizes}
        with torch.no_grad():
            model(observed[:own], 25)  # warm-up, untimed
            for _ in range(args.repeats):
                for batch in sizes:
                    started = time.perf_counter()
                    for part in observed.split(batch):
                        model(part, 25)
                    seconds[batch].append(time.perf_counter() - started)
        median = {b: statistics.median(s) for b, s in seconds.items()}
        for batch in sizes:
            mark = " (its own)" if batch == own else ""
            ratio = median[own] / median[batch]
            print(f"| {preset} | {own} | {batch}{mark} | {median[batch]:.2f} | {ratio:.2f} |")


if __name__ == "__main__":
    main()
