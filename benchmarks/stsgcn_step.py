"""STS-GCN's training step: the graph products as the authors write them and as one
matrix product, in fp32 and under bf16 autocast, side by side.

    python benchmarks/stsgcn_step.py                 # 1 thread, batch 256, 10 -> 25 frames
    python benchmarks/stsgcn_step.py --threads 2 --repeats 15

One step of its recipe (``conf/experiment/stsgcn.yaml``: batch 256 windows of 35 frames,
the mean per-joint position error over 25 frames, backward, Adam) on the same random
windows, every variant timed round-robin (one step of each per round, so drift on a
shared machine hits all alike); the median ms/step, the ratio to the authors' layout in
fp32 and what the recipe's 28,850 steps take. The authors' layout is each graph layer's
time product then joint product (two einsums, :func:`two_products` below); the model's
own (``GraphLayer.space_time``) is the same operator as one product. Whether bf16 pays
depends on the CPU: without AMX or AVX-512-BF16 it is emulated
(``trainer.precision=auto`` then picks fp32).
"""

from __future__ import annotations

import argparse
import copy
import statistics
import time
import types

import torch

from motionlab.models.stsgcn import STSGCN, GraphLayer

#: The recipe's length in steps (50 epochs of 577 batches on the shared partial release).
RECIPE_STEPS = 28_850


def two_products(layer: GraphLayer, x: torch.Tensor) -> torch.Tensor:
    """The authors' order: the time product, then the joint product."""
    x = torch.einsum("bctv,vts->bcsv", x, layer.time_affinity)
    return torch.einsum("bctv,tvw->bctw", x, layer.joint_affinity)


def authors_layout(model: STSGCN) -> STSGCN:
    """A copy of ``model`` (same weights) whose graph layers take the two products."""
    model = copy.deepcopy(model)
    for layer in model.modules():
        if isinstance(layer, GraphLayer):
            layer.space_time = types.MethodType(two_products, layer)  # type: ignore[method-assign]
    return model


@torch.no_grad()
def forecast_difference(a: STSGCN, b: STSGCN, observed: torch.Tensor) -> float:
    """The largest difference between two models' forecasts (mm), dropout off."""
    a.eval(), b.eval()
    difference = float((a.one_pass(observed) - b.one_pass(observed)).abs().max())
    a.train(), b.train()
    return difference


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--batch", type=int, default=256)
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    torch.manual_seed(0)
    model = STSGCN(input_size=66, observed_frames=10, output_frames=25)
    windows = torch.randn(args.batch, 35, 66) * 100  # mm, as the data serves them
    models = {"authors' layout": authors_layout(model), "one product": model}
    difference = forecast_difference(*models.values(), windows[:, :10])
    optimizers = {
        name: torch.optim.Adam(m.parameters(), lr=0.01, weight_decay=1e-5)
        for name, m in models.items()
    }

    def step(name: str, bf16: bool) -> float:
        started = time.perf_counter()
        optimizers[name].zero_grad()
        with torch.autocast("cpu", dtype=torch.bfloat16, enabled=bf16):
            loss = models[name].training_loss(windows)
        loss.backward()
        optimizers[name].step()
        return time.perf_counter() - started

    variants = [(name, bf16) for bf16 in (False, True) for name in models]
    times: dict[tuple[str, bool], list[float]] = {v: [] for v in variants}
    for _ in range(args.repeats + 1):  # the first round warms up, untimed
        for variant in variants:
            times[variant].append(step(*variant))
    median = {v: statistics.median(t[1:]) for v, t in times.items()}
    reference = median[("authors' layout", False)]
    print(f"STS-GCN step, batch {args.batch}, {args.threads} thread(s), {args.repeats} rounds")
    print(f"largest forecast difference between the layouts: {difference:.2e} mm")
    print("| variant | ms/step | x authors' fp32 | recipe (h) |")
    print("|---|---|---|---|")
    for name, bf16 in variants:
        seconds = median[(name, bf16)]
        shown = f"{name}, {'bf16 autocast' if bf16 else 'fp32'}"
        hours = seconds * RECIPE_STEPS / 3600
        print(f"| {shown} | {seconds * 1000:.0f} | {reference / seconds:.2f} | {hours:.1f} |")


if __name__ == "__main__":
    main()
