# All 15 actions, without the action label ("Residual unsup. (MA)").
defaults:
  - multi_action
  - _self_

one_hot: false
