"""Forecasting models: plain ``nn.Module`` s, free of Lightning and Hydra."""

from motionlab.models.baselines import RunningAverage, ZeroVelocity
from motionlab.models.seq2seq import Seq2SeqGRU, TFGRUCell

__all__ = ["RunningAverage", "Seq2SeqGRU", "TFGRUCell", "ZeroVelocity"]
