"""Reading the Human3.6M exp-map release and turning it into model-ready sequences."""

from motionlab.data.dataset import MotionData, load_motion_data
from motionlab.data.h36m import ACTIONS, SequenceId
from motionlab.data.normalization import Normalization
from motionlab.data.reader import DataError

__all__ = [
    "ACTIONS",
    "DataError",
    "MotionData",
    "Normalization",
    "SequenceId",
    "load_motion_data",
]
