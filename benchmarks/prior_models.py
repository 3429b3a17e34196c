"""Training cost of the prior-work architectures at their authors' size, fp32 and bf16.

    python benchmarks/prior_models.py [--repeats 3] [--batch 100] [--frames 150]

One training iteration as their code runs it: a batch of 100 windows of 150 frames, each
frame predicting the next (ERD, LSTM-3LR; 1000-unit peephole LSTMs), squared error,
backward, global-norm clip 25, an SGD step. Prints ms/iteration per model and precision,
side by side in this process, and what the authors' 15,000 iterations would take.
"""

from __future__ import annotations

import argparse
import statistics
import time

import torch

from motionlab.models.erd import ERD
from motionlab.models.lstm3lr import LSTM3LR

ITERATIONS = 15_000


def iteration(model: torch.nn.Module, window: torch.Tensor, bf16: bool) -> None:
    optimizer = torch.optim.SGD(model.parameters(), lr=1e-3, momentum=0.99)
    with torch.autocast("cpu", dtype=torch.bfloat16, enabled=bf16):
        state = model.initial_state(len(window), window)
        predictions = []
        for t in range(window.shape[1] - 1):
            prediction, state = model.step(window[:, t], state)
            predictions.append(prediction)
        predicted = torch.stack(predictions, 1).float()
    loss = ((predicted - window[:, 1:]) ** 2).sum(dim=(1, 2)).mean()
    loss.backward()
    torch.nn.utils.clip_grad_norm_(model.parameters(), 25.0)
    optimizer.step()
    optimizer.zero_grad()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--batch", type=int, default=100)
    parser.add_argument("--frames", type=int, default=150)
    args = parser.parse_args()
    torch.manual_seed(0)
    window = torch.randn(args.batch, args.frames + 1, 54)
    variants = [
        (f"{name}, {'bf16' if bf16 else 'fp32'}", build(54), bf16)
        for name, build in (("ERD", ERD), ("LSTM-3LR", LSTM3LR))
        for bf16 in (False, True)
    ]
    times: dict[str, list[float]] = {name: [] for name, _, _ in variants}
    for _ in range(args.repeats):  # round-robin, so drift hits every variant alike
        for name, model, bf16 in variants:
            start = time.perf_counter()
            iteration(model, window, bf16)
            times[name].append(time.perf_counter() - start)
    print(f"threads {torch.get_num_threads()}, batch {args.batch}, {args.frames} frames")
    print(f"{'model':<18} {'ms/iteration':>13} {'15k iterations (h)':>19}")
    for name, measured in times.items():
        seconds = statistics.median(measured)
        print(f"{name:<18} {seconds * 1e3:>13.0f} {seconds * ITERATIONS / 3600:>19.1f}")


if __name__ == "__main__":
    main()
