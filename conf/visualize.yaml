# python -m motionlab.visualize model=zero_velocity action=walking
# python -m motionlab.visualize ckpt=outputs/train/<date>/<time>/checkpoints/last.ckpt action=eating
defaults:
  - _self_
  - data: multi_action
  - model: zero_velocity
  - eval: default
  - paths: default
  - hydra: default

ckpt: null         # a trained checkpoint: drawn instead of `model`
action: walking    # which action's test windows
window: 0          # which of its windows under eval.protocol (srnn8: 0..7)
horizon_ms: 1000   # how far to forecast
device: cpu
