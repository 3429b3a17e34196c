"""Training-step speed: the plain PyTorch loop, the project's model, and its options, side by side.

    python benchmarks/train_step.py                 # CPU, fp32 and bf16, batch 16, 1024 units
    python benchmarks/train_step.py --device cuda   # on a GPU
    python benchmarks/train_step.py --lightning     # also time the LightningModule in a Trainer
    python benchmarks/train_step.py --compile       # also try torch.compile
    python benchmarks/train_step.py --no-bf16       # fp32 only (a CPU without bf16 instructions)

Variants: the plain nn.GRUCell loop a straightforward port writes (the reference for
every ratio); the project's Seq2SeqGRU in fp32 (its default, fused GRU, and
``impl=reference``) and under bf16 autocast; optionally
torch.compile of it and the LightningModule inside a Trainer (timed after the others).
Every variant does one full training step (forward over 49 encoder + 10 decoder steps,
MSE loss, backward, global-norm clip 5, SGD) on the same random windows, in this process,
timed round-robin (one step of each variant per round, so drift hits all alike); the table
gives the median ms/step, the ratio to the plain loop, GFLOP/s achieved and the fraction
of a measured matrix-product peak for that dtype.
"""

from __future__ import annotations

import argparse
import copy
import statistics
import time
from collections.abc import Callable

import torch
from torch import nn

from motionlab.models import Seq2SeqGRU
from motionlab.training.precision import hardware, resolve

SOURCE, TARGET = 50, 10


class PlainSeq2Seq(nn.Module):
    """What a straightforward port writes: nn.GRUCell stepped over the 59 frames."""

    def __init__(self, width: int, hidden: int) -> None:
        super().__init__()
        self.cell = nn.GRUCell(width, hidden)
        self.output = nn.Linear(hidden, width)

    def forward(self, observed: torch.Tensor, frames: int) -> torch.Tensor:
        h = observed.new_zeros(len(observed), self.cell.hidden_size)
        for t in range(observed.shape[1] - 1):
            h = self.cell(observed[:, t], h)
        frame, outputs = observed[:, -1], []
        for _ in range(frames):
            h = self.cell(frame, h)
            frame = frame + self.output(h)
            outputs.append(frame)
        return torch.stack(outputs, 1)


def step_flops(batch: int, width: int, hidden: int) -> float:
    """Matrix-product FLOPs of one training step (backward counted as twice the forward)."""
    gru = 2 * batch * (width + hidden) * 3 * hidden  # one GRU step
    forward = (SOURCE - 1 + TARGET) * gru + TARGET * 2 * batch * hidden * width
    return 3.0 * forward


def matmul_peak(
    device: str, dtype: torch.dtype, rows: int, size: int = 2048, budget_s: float = 3.0
) -> float:
    """GFLOP/s of a (rows x size) by (size x size) product, the best of several runs and of
    both operand orders (x @ W and W @ x.T: at few rows the second is much faster on a CPU).
    Each order gets about ``budget_s`` seconds: where bf16 is emulated (a CPU without bf16
    instructions) one 2048-row product takes seconds, and a fixed count would take an hour.
    """
    a = torch.randn(rows, size, device=device, dtype=dtype)
    b = torch.randn(size, size, device=device, dtype=dtype)
    best = float("inf")
    for product in (lambda: a @ b, lambda: b @ a.T):
        product()
        _sync(device)
        start = time.perf_counter()
        product()
        _sync(device)
        once = time.perf_counter() - start
        inner = max(1, min(10, int(0.05 / once)))  # a timing of ~50 ms or one product
        timings = min(20 if rows < size else 5, int(budget_s / (once * inner)))
        best = min(best, once)
        for _ in range(timings):
            _sync(device)
            start = time.perf_counter()
            for _ in range(inner):
                product()
            _sync(device)
            best = min(best, (time.perf_counter() - start) / inner)
    return 2 * rows * size * size / best / 1e9


def _sync(device: str) -> None:
    if device.startswith("cuda"):
        torch.cuda.synchronize()


def make_step(
    model: nn.Module, window: torch.Tensor, autocast: torch.dtype | None
) -> Callable[[], None]:
    optimizer = torch.optim.SGD(model.parameters(), lr=0.005)
    device_type = window.device.type

    def step() -> None:
        with torch.autocast(
            device_type, dtype=autocast or torch.float32, enabled=autocast is not None
        ):
            predicted = model(window[:, :SOURCE], TARGET)
            loss = ((predicted - window[:, SOURCE:]) ** 2).mean()
        optimizer.zero_grad(set_to_none=True)
        loss.backward()
        torch.nn.utils.clip_grad_norm_(model.parameters(), 5.0)
        optimizer.step()

    return step


def gradient_difference(eager: nn.Module, other: nn.Module, window: torch.Tensor) -> float:
    """Relative difference of one step's gradients: a speed-up must not change them."""

    def grads(model: nn.Module) -> torch.Tensor:
        model.zero_grad()
        ((model(window[:, :SOURCE], TARGET) - window[:, SOURCE:]) ** 2).mean().backward()
        parameters = getattr(model, "_orig_mod", model).parameters()
        return torch.cat([p.grad.flatten() for p in parameters])  # fails on a missing gradient

    reference = grads(eager)
    return ((grads(other) - reference).norm() / reference.norm()).item()


def time_step(step: Callable[[], None], device: str, warmup: int, repeats: int) -> float:
    for _ in range(warmup):
        step()
    times = []
    for _ in range(repeats):
        _sync(device)
        start = time.perf_counter()
        step()
        _sync(device)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def interleaved(
    steps: list[Callable[[], None]], device: str, warmup: int, repeats: int
) -> list[float]:
    """Median seconds of each step, timed round-robin so that drift on a shared machine
    hits every variant alike."""
    for step in steps:
        for _ in range(warmup):
            step()
    times: list[list[float]] = [[] for _ in steps]
    for _ in range(repeats):
        for step, record in zip(steps, times, strict=True):
            _sync(device)
            start = time.perf_counter()
            step()
            _sync(device)
            record.append(time.perf_counter() - start)
    return [statistics.median(record) for record in times]


def time_lightning(width: int, hidden: int, batch: int, steps: int, precision: str) -> float:
    """ms/step of the LightningModule inside a Trainer (its own loop, clip and logging)."""
    import lightning as L
    from torch.utils.data import DataLoader, IterableDataset

    from motionlab.training.module import MotionForecaster

    class Windows(IterableDataset):
        def __iter__(self):
            while True:
                yield torch.randn(batch, SOURCE + TARGET, width)

    class Clock(L.Callback):
        def __init__(self) -> None:
            self.times: list[float] = []

        def on_train_batch_start(self, *args) -> None:
            self.start = time.perf_counter()

        def on_train_batch_end(self, *args) -> None:
            self.times.append(time.perf_counter() - self.start)

    normalization = {"mean": [0.0] * 99, "std": [1.0] * 99, "dims_to_use": list(range(width))}
    module = MotionForecaster(
        model={"_target_": "motionlab.models.Seq2SeqGRU", "hidden_size": hidden},
        data_width=width,
        normalization=normalization,
        actions=["walking"],
        one_hot=False,
        log_strip=False,
        optim={"optimizer": {"_target_": "torch.optim.SGD", "_partial_": True, "lr": 0.005}},
    )
    clock = Clock()
    trainer = L.Trainer(
        max_steps=steps,
        accelerator="cpu",
        precision=precision,
        logger=False,
        enable_checkpointing=False,
        enable_progress_bar=False,
        enable_model_summary=False,
        gradient_clip_val=5.0,
        limit_val_batches=0,
        callbacks=[clock],
    )
    trainer.fit(module, DataLoader(Windows(), batch_size=None))
    return statistics.median(clock.times[3:])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--hidden", type=int, default=1024)
    parser.add_argument("--width", type=int, default=54 + 15, help="54 pose + 15 label columns")
    parser.add_argument("--batch", type=int, default=16)
    parser.add_argument("--repeats", type=int, default=11)
    parser.add_argument("--warmup", type=int, default=2)
    parser.add_argument("--lightning", action="store_true", help="also time the Trainer loop")
    parser.add_argument("--compile", action="store_true", help="also try torch.compile")
    parser.add_argument(
        "--no-bf16",
        action="store_true",
        help="fp32 only (a CPU without bf16 instructions emulates bf16, 20x slower)",
    )
    parser.add_argument(
        "--compile-mode",
        default=None,
        help="torch.compile mode, e.g. reduce-overhead (CUDA graphs on a GPU)",
    )
    args = parser.parse_args()
    device, width, hidden = args.device, args.width, args.hidden
    torch.manual_seed(0)
    window = torch.randn(args.batch, SOURCE + TARGET, width, device=device)
    bf16 = torch.bfloat16

    variants: list[tuple[str, nn.Module, torch.dtype | None]] = [
        ("plain loop (nn.GRUCell), fp32", PlainSeq2Seq(width, hidden), None),
        ("motionlab Seq2SeqGRU, fp32", Seq2SeqGRU(width, hidden), None),
        (
            "motionlab Seq2SeqGRU impl=reference, fp32",
            Seq2SeqGRU(width, hidden, impl="reference"),
            None,
        ),
        ("motionlab Seq2SeqGRU, bf16 autocast", Seq2SeqGRU(width, hidden), bf16),
    ]
    if args.no_bf16:
        variants = [v for v in variants if v[2] is None]
    if args.compile:
        eager = Seq2SeqGRU(width, hidden).to(device)
        compiled = torch.compile(copy.deepcopy(eager), mode=args.compile_mode)
        difference = gradient_difference(eager, compiled, window)
        print(f"torch.compile: gradients differ from eager by {difference:.1e} (relative)")
        if difference > 1e-4:
            raise SystemExit("torch.compile changes the gradients: not timing a wrong model")
        label = f"motionlab + torch.compile({args.compile_mode or 'default'}), fp32"
        variants.append((label, compiled, None))
    steps = [make_step(model.to(device), window, autocast) for _, model, autocast in variants]
    times = interleaved(steps, device, args.warmup, args.repeats)
    rows = [
        (name, seconds, autocast or torch.float32)
        for (name, _, autocast), seconds in zip(variants, times, strict=True)
    ]
    if args.lightning and device == "cpu":
        precisions = [("32-true", torch.float32), *([] if args.no_bf16 else [("bf16-mixed", bf16)])]
        for precision, dtype in precisions:
            seconds = time_lightning(width, hidden, args.batch, args.repeats + 5, precision)
            rows.append((f"MotionForecaster in a Trainer, {precision}", seconds, dtype))

    flops = step_flops(args.batch, width, hidden)
    peaks = {
        dtype: (matmul_peak(device, dtype, 2048), matmul_peak(device, dtype, args.batch))
        for dtype in {r[2] for r in rows}
    }
    plain = rows[0][1]
    print(
        f"device: {device}, threads: {torch.get_num_threads()}, batch {args.batch}, "
        f"{hidden} units, {SOURCE - 1}+{TARGET} steps, {flops / 1e9:.1f} GFLOP/step"
    )
    machine = hardware("gpu" if device.startswith("cuda") else "cpu")
    print(resolve("auto", machine)[1])  # what trainer.precision=auto picks here, and why
    by_dtype = {dtype: seconds for name, seconds, dtype in rows if "Seq2SeqGRU, " in name}
    if torch.float32 in by_dtype and bf16 in by_dtype:
        print(f"bf16 / fp32 step time (Seq2SeqGRU): {by_dtype[bf16] / by_dtype[torch.float32]:.2f}")
    for dtype, (big, small) in peaks.items():
        print(
            f"matmul peak {str(dtype).replace('torch.', '')}: {big:.0f} GFLOP/s (2048 rows), "
            f"{small:.0f} GFLOP/s ({args.batch} rows)"
        )
    print(
        f"{'variant':<44} {'ms/step':>8} {'x plain':>8} {'GFLOP/s':>8} {'% peak':>7} "
        f"{'% 16-row':>8}"
    )
    for name, seconds, dtype in rows:
        rate = flops / seconds / 1e9
        big, small = peaks[dtype]
        print(
            f"{name:<44} {seconds * 1e3:8.1f} {plain / seconds:8.2f} {rate:8.1f} "
            f"{100 * rate / big:6.0f}% {100 * rate / small:7.0f}%"
        )

    model = Seq2SeqGRU(width, hidden).to(device).eval()
    one = window[:1, :SOURCE]
    with torch.no_grad():
        # interleaved, so the per-frame figure is a difference of like-for-like timings
        t1, t10, t25 = interleaved(
            [lambda n=n: model(one, n) for n in (1, TARGET, 25)],
            device,
            args.warmup,
            max(args.repeats, 21),
        )
    per_frame = (t25 - t1) / 24
    print(
        f"inference, one window: encode {SOURCE - 1} frames and forecast {TARGET}: "
        f"{t10 * 1e3:.1f} ms; the decoder alone ~{per_frame * 1e3:.2f} ms per frame "
        f"({TARGET * per_frame * 1e3:.1f} ms for {TARGET} frames)"
    )


if __name__ == "__main__":
    main()
