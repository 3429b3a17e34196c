# One model per action (the paper's "SA" rows): data.action=walking picks it.
defaults:
  - multi_action
  - _self_

action: walking
actions: ${.action}
one_hot: true  # as the official single-action commands: a one-column label, always 1
