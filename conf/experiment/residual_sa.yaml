# @package _global_
# Tables 1/2 "Residual (SA)": residual seq2seq, 400 ms loss, one action.
defaults:
  - override /model: residual
  - override /loss: sampling
  - override /horizon: 400ms
  - override /data: single_action
  - override /optim: single_action

row: Residual (SA)
