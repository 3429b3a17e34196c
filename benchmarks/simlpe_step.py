"""siMLPe's training step: the authors' layout and motionlab's fast layout, side by side.

    python benchmarks/simlpe_step.py                 # 1 thread, fp32, batch 256
    python benchmarks/simlpe_step.py --threads 2 --compile --bf16

Every variant does one full step of the recipe (batch 256: forward to 10 frames, the
position + velocity loss, backward, Adam with weight decay) on the same random windows, in
this process, timed round-robin (one step of each variant per round, so drift on a shared
machine hits all alike); the table gives the median ms/step and the ratio to the
authors' layout (``SiMLPe(impl="reference")``, the plain eager baseline). Before timing,
each variant's loss is checked against the baseline's on the same weights.
"""

from __future__ import annotations

import argparse
import copy
import statistics
import time
from collections.abc import Callable

import torch

from motionlab.models.simlpe import SiMLPe


def make_step(
    model: SiMLPe, observed: torch.Tensor, targets: torch.Tensor, bf16: bool = False
) -> Callable[[], float]:
    optimizer = torch.optim.Adam(model.parameters(), lr=3e-4, weight_decay=1e-4)

    def step() -> float:
        with torch.autocast("cpu", dtype=torch.bfloat16, enabled=bf16):
            predicted = model(observed, targets.shape[1])
        loss = model.loss(predicted.float(), targets)
        optimizer.zero_grad(set_to_none=True)
        loss.backward()
        optimizer.step()
        return float(loss.detach())

    return step


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--batch", type=int, default=256)
    parser.add_argument("--repeats", type=int, default=9, help="timed rounds")
    parser.add_argument("--compile", action="store_true", help="also torch.compile the fast one")
    parser.add_argument("--bf16", action="store_true", help="also the fast one under bf16 autocast")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    torch.manual_seed(0)
    observed = 300 * torch.randn(args.batch, 50, 66).cumsum(1) / 10
    targets = observed[:, -10:] + torch.randn(args.batch, 10, 66)

    base = SiMLPe(66, impl="reference")
    variants: dict[str, Callable[[], float]] = {}
    models: dict[str, SiMLPe] = {}
    for name, impl in (("authors' layout (reference), fp32", "reference"), ("fast, fp32", "fast")):
        models[name] = copy.deepcopy(base)
        models[name].impl = impl
    if args.compile:
        compiled = copy.deepcopy(base)
        compiled.impl = "fast"
        compiled.forward = torch.compile(compiled.forward)
        models["fast + torch.compile, fp32"] = compiled
    for name, model in models.items():
        variants[name] = make_step(model, observed, targets)
    if args.bf16:
        fast_bf16 = copy.deepcopy(base)
        fast_bf16.impl = "fast"
        variants["fast, bf16 autocast"] = make_step(fast_bf16, observed, targets, bf16=True)

    first = {name: step() for name, step in variants.items()}  # also the warm-up
    reference = first["authors' layout (reference), fp32"]
    for name, loss in first.items():
        tolerance = 5e-2 if "bf16" in name else 1e-3
        if abs(loss - reference) > tolerance * abs(reference):
            raise SystemExit(f"{name}: first loss {loss} differs from the reference {reference}")
    times: dict[str, list[float]] = {name: [] for name in variants}
    for _ in range(args.repeats):
        for name, step in variants.items():
            start = time.perf_counter()
            step()
            times[name].append(time.perf_counter() - start)
    plain = statistics.median(times["authors' layout (reference), fp32"])
    print(f"siMLPe training step, batch {args.batch}, {args.threads} thread(s), ")
    print(f"median of {args.repeats} round-robin rounds")
    print("| variant | ms/step | x the authors' layout |")
    print("|---|---|---|")
    for name, measured in times.items():
        median = statistics.median(measured)
        print(f"| {name} | {1000 * median:.0f} | {plain / median:.2f} |")


if __name__ == "__main__":
    main()
