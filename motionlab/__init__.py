"""motionlab: human motion prediction on Human3.6M (Martinez, Black & Romero, CVPR 2017)."""

__version__ = "0.1.0"
