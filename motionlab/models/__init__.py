"""Forecasting models: plain ``nn.Module`` s, free of Lightning and Hydra."""

from motionlab.models.baselines import RunningAverage, ZeroVelocity

__all__ = ["RunningAverage", "ZeroVelocity"]
