# @package _global_
# Table 1 "ERD": the architecture and training regime of the S-RNN authors' code, one
# action (data.action=...): next-frame training on 150-frame windows of both phases with
# scheduled input noise, momentum 0.99 in their form, lr 1e-3 x0.1 past 1500 and 4500,
# global clip 25 and state-gradient clip 25, truncated back-propagation 100, batch 100,
# 15,000 iterations (days on a 2-core CPU: see benchmarks/README.md; a GPU job).
defaults:
  - override /model: erd
  - override /data: prior_work
  - override /optim: prior_work

row: ERD
batch_size: 100
trainer:
  max_steps: 15000
  gradient_clip_val: 25.0
callbacks:
  noise:
    _target_: motionlab.training.callbacks.InputNoiseSchedule
