# @package _global_
# Table 1 "Running avg. 2": mean of the last 2 observed frames (evaluated, not trained).
defaults:
  - override /model: running_average

row: Running avg. 2
model:
  frames: 2
