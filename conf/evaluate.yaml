# python -m motionlab.evaluate model=zero_velocity
# python -m motionlab.evaluate model=running_average model.frames=4
# python -m motionlab.evaluate ckpt=outputs/train/.../checkpoints/last.ckpt
defaults:
  - _self_
  - data: multi_action
  - model: zero_velocity
  - eval: default
  - paths: default
  - hydra: default

ckpt: null         # a trained checkpoint: evaluated instead of `model`, with its own statistics
horizon_ms: 1000   # forecast length; 400 for the paper's tables, 1000 adds 560 and 1000 ms
device: cpu        # or cuda
