"""STS-GCN's training step in fp32 and under bf16 autocast, side by side.

    python benchmarks/stsgcn_step.py                 # 1 thread, batch 256, 10 -> 25 frames
    python benchmarks/stsgcn_step.py --threads 2 --repeats 15

One step of its recipe (``conf/experiment/stsgcn.yaml``: batch 256 windows of 35 frames,
the mean per-joint position error over 25 frames, backward, Adam) on the same random
windows, the two precisions timed round-robin (one step of each per round, so drift on a
shared machine hits both alike); the median ms/step, the ratio and what the recipe's
28,850 steps take at each. Whether bf16 pays depends on the CPU: without AMX or
AVX-512-BF16 it is emulated (``trainer.precision=auto`` then picks fp32).
"""

from __future__ import annotations

import argparse
import statistics
import time

import torch

from motionlab.models.stsgcn import STSGCN

#: The recipe's length in steps (50 epochs of 577 batches on the shared partial release).
RECIPE_STEPS = 28_850


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--batch", type=int, default=256)
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    torch.manual_seed(0)
    model = STSGCN(input_size=66, observed_frames=10, output_frames=25)
    optimizer = torch.optim.Adam(model.parameters(), lr=0.01, weight_decay=1e-5)
    windows = torch.randn(args.batch, 35, 66) * 100  # mm, as the data serves them

    def step(bf16: bool) -> float:
        started = time.perf_counter()
        optimizer.zero_grad()
        with torch.autocast("cpu", dtype=torch.bfloat16, enabled=bf16):
            loss = model.training_loss(windows)
        loss.backward()
        optimizer.step()
        return time.perf_counter() - started

    times: dict[bool, list[float]] = {False: [], True: []}
    for _ in range(args.repeats + 1):  # the first round warms up, untimed
        for bf16 in times:
            times[bf16].append(step(bf16))
    median = {bf16: statistics.median(t[1:]) for bf16, t in times.items()}
    print(f"STS-GCN step, batch {args.batch}, {args.threads} thread(s), {args.repeats} rounds")
    print("| precision | ms/step | x fp32 | recipe (h) |")
    print("|---|---|---|---|")
    for bf16, name in ((False, "fp32"), (True, "bf16 autocast")):
        hours = median[bf16] * RECIPE_STEPS / 3600
        ratio = median[False] / median[bf16]
        print(f"| {name} | {median[bf16] * 1000:.0f} | {ratio:.2f} | {hours:.1f} |")


if __name__ == "__main__":
    main()
