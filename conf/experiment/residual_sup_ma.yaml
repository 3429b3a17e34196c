# @package _global_
# Tables 1/2 "Residual sup. (MA)": residual seq2seq on all actions with the one-hot label.
defaults:
  - override /model: residual
  - override /horizon: 400ms
  - override /data: multi_action
  - override /optim: multi_action

row: Residual sup. (MA)
