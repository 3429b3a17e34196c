"""Training cost of the prior-work architectures at their authors' size, fp32 and bf16.

    python benchmarks/prior_models.py [--repeats 3] [--batch 100] [--frames 150]
                                      [--models erd lstm3lr srnn]

One training iteration as ``experiment=erd|lstm3lr|srnn`` runs it: a batch of 100 windows
of 150 frames, each frame predicting the next through the model's own ``training_loss``
(truncated back-propagation over the last 100 steps; S-RNN's per-node-type clipping),
backward, the global-norm clip 25 of ERD and LSTM-3LR, a momentum step. Prints
ms/iteration per model and precision, measured side by side in this process (round-robin,
so drift hits every variant alike), and what the authors' 15,000 iterations would take.
"""

from __future__ import annotations

import argparse
import statistics
import time

import torch

from motionlab.data.synthetic import STILL_COLUMNS
from motionlab.models.prior_work.erd import ERD
from motionlab.models.prior_work.lstm3lr import LSTM3LR
from motionlab.models.prior_work.srnn import SRNN
from motionlab.training.optim import VelocitySGD

ITERATIONS = 15_000
#: the release's standardised columns (all but the constant ones): 54
RAW_COLUMNS = [c for c in range(99) if c not in STILL_COLUMNS]
MODELS = {
    "erd": ("ERD", lambda: ERD(54), 25.0),
    "lstm3lr": ("LSTM-3LR", lambda: LSTM3LR(54), 25.0),
    "srnn": ("S-RNN", lambda: SRNN(54, RAW_COLUMNS), None),  # clips per node type itself
}


def iteration(model: torch.nn.Module, optimizer, window: torch.Tensor, bf16: bool, clip) -> None:
    with torch.autocast("cpu", dtype=torch.bfloat16, enabled=bf16):
        loss = model.training_loss(window)
    loss.backward()
    if clip is not None:
        torch.nn.utils.clip_grad_norm_(model.parameters(), clip)
    optimizer.step()
    optimizer.zero_grad()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--batch", type=int, default=100)
    parser.add_argument("--frames", type=int, default=150)
    parser.add_argument("--models", nargs="+", choices=list(MODELS), default=list(MODELS))
    args = parser.parse_args()
    torch.manual_seed(0)
    window = torch.randn(args.batch, args.frames + 1, 54)
    variants = []
    for key in args.models:
        name, build, clip = MODELS[key]
        for bf16 in (False, True):
            model = build()
            optimizer = VelocitySGD(model.parameters(), lr=1e-3, momentum=0.99)
            variants.append((f"{name}, {'bf16' if bf16 else 'fp32'}", model, optimizer, bf16, clip))
    times: dict[str, list[float]] = {v[0]: [] for v in variants}
    for _, model, optimizer, bf16, clip in variants:  # untimed: one-time loading (the C++
        iteration(model, optimizer, window[:, :12], bf16, clip)  # extension) and allocation
    for _ in range(args.repeats):
        for name, model, optimizer, bf16, clip in variants:
            start = time.perf_counter()
            iteration(model, optimizer, window, bf16, clip)
            times[name].append(time.perf_counter() - start)
    print(f"threads {torch.get_num_threads()}, batch {args.batch}, {args.frames} frames")
    print(f"{'model':<18} {'ms/iteration':>13} {'15k iterations (h)':>19}")
    for name, measured in times.items():
        seconds = statistics.median(measured)
        print(f"{name:<18} {seconds * 1e3:>13.0f} {seconds * ITERATIONS / 3600:>19.1f}")


if __name__ == "__main__":
    main()
