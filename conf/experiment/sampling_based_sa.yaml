# @package _global_
# Table 1 "Sampling-based loss (SA)": seq2seq feeding its own output, 1 s loss, one action.
defaults:
  - override /model: seq2seq
  - override /loss: sampling
  - override /horizon: 1s
  - override /data: single_action
  - override /optim: single_action

row: Sampling-based loss (SA)
