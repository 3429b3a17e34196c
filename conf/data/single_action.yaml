# One model per action (the paper's "SA" rows): data.action=walking picks it.
defaults:
  - multi_action
  - _self_

action: walking
actions: ${.action}
one_hot: false
