# @package _global_
# siMLPe's recipe (its authors' script): batch 256, 40,000 iterations, no gradient clip,
# trained on 10 output frames; scored on the 3D error under every protocol.
defaults:
  - override /model: simlpe
  - override /horizon: 400ms
  - override /data: simlpe
  - override /optim: simlpe

batch_size: 256
trainer:
  max_steps: 40000
  gradient_clip_val: null
  val_check_interval: 5000   # as their script tests every 5,000 iterations
eval:
  protocol: [srnn8, random256, all]
