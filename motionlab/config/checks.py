"""Checks of the configuration values every command reads, before any work is done.

A bad value stops a command with one line naming the key, the value and what is allowed
(``motionlab.config.friendly.friendly_errors`` prints it), instead of a traceback from
deep inside Lightning or torch minutes later.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from numbers import Real
from typing import Any

from omegaconf import DictConfig, OmegaConf

from motionlab.data.h36m import FRAME_MS, TRAIN_SUBJECTS
from motionlab.data.window_draws import PROTOCOLS
from motionlab.data.windows import MAX_FUTURE_FRAMES
from motionlab.errors import ConfigError

PRECISIONS = ("auto", "32-true", "32", "bf16-mixed", "bf16-true", "16-mixed", "16-true", "64-true")

Rule = tuple[str, Callable[[Any], bool], str]


def _whole(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _positive_whole(value: Any) -> bool:
    return _whole(value) and value > 0


def _positive_number(value: Any) -> bool:
    return isinstance(value, Real) and not isinstance(value, bool) and value > 0


def _horizon(value: Any) -> bool:
    return (
        _positive_whole(value) and value % FRAME_MS == 0 and value // FRAME_MS <= MAX_FUTURE_FRAMES
    )


HORIZON = f"a multiple of {FRAME_MS} ms from {FRAME_MS} to {FRAME_MS * MAX_FUTURE_FRAMES}"

TRAIN_RULES: list[Rule] = [
    ("optim.lr", _positive_number, "a positive number, e.g. optim.lr=0.005"),
    ("trainer.max_steps", _positive_whole, "a positive whole number of steps, e.g. 10000"),
    ("trainer.val_check_interval", _positive_whole, "a positive whole number of steps"),
    (
        "early_eval_step",
        lambda v: v is None or _positive_whole(v),
        "a positive whole number of steps, or null for no early evaluation",
    ),
    ("trainer.precision", lambda v: str(v) in PRECISIONS, "one of " + ", ".join(PRECISIONS)),
    (
        "trainer.gradient_clip_val",
        lambda v: v is None or _positive_number(v),
        "a positive number or null",
    ),
    ("batch_size", _positive_whole, "a positive whole number, e.g. 16"),
    ("seed", _whole, "a whole number"),
    ("num_workers", lambda v: _whole(v) and v >= 0, "0 or a positive whole number"),
    ("eval_horizon_ms", _horizon, HORIZON),
    ("data.horizon_ms", _horizon, HORIZON),
    (
        "data.train_subjects",
        lambda v: (
            OmegaConf.is_list(v)
            and bool(v)
            and all(s in TRAIN_SUBJECTS for s in v)
            and len(set(v)) == len(v)
        ),
        "a list of distinct training subjects from " + ", ".join(map(str, TRAIN_SUBJECTS)),
    ),
]


def _protocols(value: Any) -> bool:
    names = [value] if isinstance(value, str) else list(value or [])
    return bool(names) and all(name in PROTOCOLS for name in names)


EVAL_RULES: list[Rule] = [
    ("eval.protocol", _protocols, "one of " + ", ".join(PROTOCOLS) + ", or a list of them"),
    (
        "eval.stride",
        lambda v: v is None or _positive_whole(v),
        "null or a positive whole number of frames",
    ),
    ("eval.bootstrap.resamples", _positive_whole, "a positive whole number, e.g. 1000"),
    ("eval.bootstrap.seed", _whole, "a whole number"),
    ("eval.bootstrap.level", lambda v: _positive_number(v) and v < 1, "between 0 and 1"),
]
TRAIN_RULES += EVAL_RULES
EVALUATE_RULES: list[Rule] = [("horizon_ms", _horizon, HORIZON), *EVAL_RULES]


def check(cfg: DictConfig, rules: Iterable[Rule]) -> None:
    """Raise :class:`ConfigError` for the first key whose value breaks its rule."""
    for key, allowed, description in rules:
        if OmegaConf.select(cfg, key, default="__absent__") == "__absent__":
            continue
        value = OmegaConf.select(cfg, key)
        if not allowed(value):
            raise ConfigError(f"{key}={value!r} is not allowed: it must be {description}")
