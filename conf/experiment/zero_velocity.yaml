# @package _global_
# Table 1/2 "Zero-velocity": repeat the last observed frame (evaluated, not trained).
defaults:
  - override /model: zero_velocity

row: Zero-velocity
