"""Forecasting models: plain ``nn.Module`` s, free of Lightning and Hydra.

Every model follows the forecaster contract (:mod:`motionlab.models.contract`).
"""

from motionlab.models.baselines import RunningAverage, ZeroVelocity
from motionlab.models.contract import Forecaster
from motionlab.models.gru import GRUStack
from motionlab.models.gru_cell import TFGRUCell
from motionlab.models.seq2seq import Seq2SeqGRU

__all__ = ["Forecaster", "GRUStack", "RunningAverage", "Seq2SeqGRU", "TFGRUCell", "ZeroVelocity"]
