# @package _global_
# Tables 1/2 "Residual unsup. (MA)": residual seq2seq on all actions, no action label.
defaults:
  - override /model: residual
  - override /horizon: 400ms
  - override /data: multi_action_unsup
  - override /optim: multi_action

row: Residual unsup. (MA)
