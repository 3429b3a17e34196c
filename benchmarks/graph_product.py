"""The space-time graph product in its two forms, side by side, at STS-GCN's and STARS's
layer shapes: forward and backward, as a training step runs it.

    python benchmarks/graph_product.py                # 1 thread
    python benchmarks/graph_product.py --threads 2 --repeats 15

``motionlab.models.space_time.separable_graph`` computes the product either as two mixes
in turn ("separable") or as the one operator they compose ("composed": more
multiply-adds, no layout copies); ``form="auto"`` composes it up to
``COMPOSED_UP_TO`` times the separable work. Each shape's two forms are timed
round-robin (one of each per round, so drift on a shared machine hits both alike); the
table gives the median ms, composed / separable, the extra work and what ``auto`` picks.
"""

from __future__ import annotations

import argparse
import statistics
import time

import torch

from motionlab.models.space_time import COMPOSED_UP_TO, composed_work, separable_graph

#: (name, batch, channels, frames, joints): a 64-channel layer of each model's training
#: step (STS-GCN: batch 256 of 10 frames; STARS: 35 DCT coefficients, batch 64 as scored).
SHAPES = (("STS-GCN", 256, 64, 10, 22), ("STARS", 64, 64, 35, 22))


def timed(form: str, x: torch.Tensor, time_mix: torch.Tensor, joint_mix: torch.Tensor) -> float:
    """Seconds for one forward and backward of the product in ``form``."""
    started = time.perf_counter()
    separable_graph(x, time_mix, joint_mix, form=form).square().sum().backward()  # type: ignore[arg-type]
    return time.perf_counter() - started


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--repeats", type=int, default=9)
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    torch.manual_seed(0)
    print(f"graph product, forward + backward, {args.threads} thread(s), {args.repeats} rounds")
    print(
        "| model | features | separable ms | composed ms | composed / separable |"
        " extra work | auto |"
    )
    print("|---|---|---|---|---|---|---|")
    for name, batch, channels, frames, joints in SHAPES:
        x = torch.randn(batch, channels, frames, joints, requires_grad=True)
        time_mix = torch.randn(joints, frames, frames, requires_grad=True)
        joint_mix = torch.randn(frames, joints, joints, requires_grad=True)
        times: dict[str, list[float]] = {"separable": [], "composed": []}
        for _ in range(args.repeats + 1):  # the first round warms up, untimed
            for form in times:
                times[form].append(timed(form, x, time_mix, joint_mix))
        median = {form: statistics.median(t[1:]) * 1000 for form, t in times.items()}
        work = composed_work(frames, joints)
        auto = "composed" if work <= COMPOSED_UP_TO else "separable"
        print(
            f"| {name} | {batch}x{channels}x{frames}x{joints} | {median['separable']:.1f} | "
            f"{median['composed']:.1f} | {median['composed'] / median['separable']:.2f} | "
            f"{work:.1f}x | {auto} |"
        )


if __name__ == "__main__":
    main()
