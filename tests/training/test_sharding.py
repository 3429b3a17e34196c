"""Data-parallel training shards the global batch: each of two processes draws its own
half of every step's windows, through the data module as training wires it (the two
together are the one-process batch), so an unsharded stream cannot pass as DDP."""

from __future__ import annotations

from types import SimpleNamespace

import torch
from conftest import compose_config

from motionlab.training.build import build


def first_batches(datamodule, rank: int, world_size: int, step: int = 7) -> list[torch.Tensor]:
    """The first two batches the training loader of process ``rank`` serves from ``step``."""
    datamodule.trainer = SimpleNamespace(global_step=step, global_rank=rank, world_size=world_size)
    stream = iter(datamodule.train_dataloader())
    return [next(stream), next(stream)]


def test_each_of_two_processes_sees_its_own_half_of_the_global_batch() -> None:
    cfg = compose_config("train", "data=synthetic", "model.hidden_size=8", "batch_size=16")
    datamodule, _ = build(cfg)
    whole = first_batches(datamodule, 0, 1)
    halves = [first_batches(datamodule, rank, 2) for rank in (0, 1)]
    for step in range(2):
        first, second = halves[0][step], halves[1][step]
        assert first.shape[0] == second.shape[0] == whole[step].shape[0] // 2 == 8
        assert not torch.equal(first, second)  # different windows, not the same half twice
        assert torch.equal(torch.cat([first, second]), whole[step])  # together: the batch
    assert not torch.equal(whole[0], whole[1])  # and each step a new batch
