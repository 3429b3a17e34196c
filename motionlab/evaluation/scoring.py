"""Scoring a forecast on windows: every registered metric
(:mod:`motionlab.evaluation.metrics`) per window and predicted frame, their means, and
the reported milliseconds picked from them."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import torch

from motionlab.data.h36m import FRAME_MS
from motionlab.data.normalization import Normalization
from motionlab.errors import ConfigError
from motionlab.evaluation.angles import poses_to_euler
from motionlab.evaluation.metrics import METRIC_REGISTRY, ScoredFrames
from motionlab.models.contract import EVAL_BATCH

#: Milliseconds reported by the paper (80-400) and by later work (560, 1000).
REPORT_MS: tuple[int, ...] = (80, 160, 320, 400, 560, 1000)


def frame_of_ms(ms: int) -> int:
    """Index of the predicted frame that lies ``ms`` after the last observed one."""
    if ms % FRAME_MS or ms <= 0:
        raise ConfigError(f"{ms} ms is not a positive multiple of {FRAME_MS} ms")
    return ms // FRAME_MS - 1


def to_euler(normalized: torch.Tensor, normalization: Normalization) -> torch.Tensor:
    """Standardised model-space frames (label columns ignored) -> raw Euler poses."""
    return poses_to_euler(normalization.denormalize(normalized[..., : normalization.width]))


@dataclass(frozen=True)
class Forecast:
    """A model seen through the protocol: observed standardised frames and a frame count
    -> its forecast, as Euler poses (N, T, 99) when ``angles``, else as the 22 moving
    joints' positions (N, T, 22, 3) in mm (a model in 3D, scored by position errors only).
    """

    predict: Callable[[torch.Tensor, int], torch.Tensor]
    angles: bool = True
    batch: int = EVAL_BATCH  # windows per call: the model's ``eval_batch``

    def __call__(self, observed: torch.Tensor, frames: int) -> torch.Tensor:
        return self.predict(observed, frames)


def window_errors(
    forecast: Forecast,
    windows: Mapping[str, torch.Tensor],
    normalization: Normalization,
    source_frames: int = 50,
) -> dict[str, dict[str, torch.Tensor]]:
    """Each window's error per predicted frame: {metric: {action: (windows, T)}}.

    ``windows[action]`` is (N, source_frames + T, width) standardised. The metrics are
    every one in :data:`~motionlab.evaluation.metrics.METRIC_REGISTRY` that applies to
    the forecast (the Euler-angle error needs a forecast in angles). Kept per window so
    that two models can be compared on the same windows (paired).
    """
    scored = [m for m in METRIC_REGISTRY.values() if m.applies_to(forecast.angles)]
    errors: dict[str, dict[str, torch.Tensor]] = {metric.name: {} for metric in scored}
    if not windows:
        return errors
    # every action's windows forecast together, ``forecast.batch`` windows a call (the
    # model's eval_batch: the batch it runs fastest at, which also bounds memory)
    actions = list(windows)
    stacked = torch.cat([windows[a] for a in actions])
    observed, future = stacked[:, :source_frames], stacked[:, source_frames:]
    predicted = torch.cat(
        [forecast(part, future.shape[1]) for part in observed.split(forecast.batch)]
    )
    target = to_euler(future, normalization)
    sizes = [len(windows[a]) for a in actions]
    pairs = zip(actions, predicted.split(sizes), target.split(sizes), strict=True)
    for action, action_predicted, action_target in pairs:
        # each space computed once per action, whichever metrics read it
        frames = ScoredFrames(action_predicted, action_target, forecast.angles)
        for metric in scored:
            errors[metric.name][action] = metric.compute(frames)
    return errors


def evaluate_windows(
    forecast: Forecast,
    windows: Mapping[str, torch.Tensor],
    normalization: Normalization,
    source_frames: int = 50,
) -> dict[str, dict[str, torch.Tensor]]:
    """The protocol's numbers: the mean over windows of :func:`window_errors`,
    {metric: {action: (T,)}}."""
    return mean_over_windows(window_errors(forecast, windows, normalization, source_frames))


def mean_over_windows(
    per_window: dict[str, dict[str, torch.Tensor]],
) -> dict[str, dict[str, torch.Tensor]]:
    """{metric: {action: (windows, T)}} -> {metric: {action: (T,)}}."""
    return {
        metric: {action: e.mean(dim=0) for action, e in per_action.items()}
        for metric, per_action in per_window.items()
    }


def pick_ms(per_frame: torch.Tensor, ms: Sequence[int] = REPORT_MS) -> dict[int, float]:
    """The errors at the reported milliseconds that the prediction reaches."""
    return {m: float(per_frame[frame_of_ms(m)]) for m in ms if frame_of_ms(m) < len(per_frame)}
