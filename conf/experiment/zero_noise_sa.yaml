# @package _global_
# Table 1 "Zero noise (SA)": seq2seq fed ground truth while training, 1 s loss, one action.
defaults:
  - override /model: seq2seq
  - override /loss: supervised
  - override /horizon: 1s
  - override /data: single_action
  - override /optim: single_action

row: Zero noise (SA)
