# The paper's text: lr 0.05 for single-action models (the official README's SA commands
# leave it at 0.005: `optim=multi_action` or `optim.lr=0.005` gives that).
defaults:
  - sgd
  - _self_

lr: 0.05
