# @package _global_
# Table 1 "Running avg. 4": mean of the last 4 observed frames (evaluated, not trained).
defaults:
  - override /model: running_average

row: Running avg. 4
model:
  frames: 4
