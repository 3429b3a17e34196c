# The paper's multi-action rate: plain SGD at 0.005 (the `sgd` preset as it is).
defaults:
  - sgd
  - _self_

lr: 0.005
