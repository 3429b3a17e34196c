# @package _global_
# Table 1 "SRNN": the architecture and training regime of its authors' code, one action
# (data.action=...): next-frame training on 150-frame windows of both phases with
# scheduled input noise, momentum 0.99 in their form, lr 1e-3 x0.1 past 1500 and 4500,
# each node type's gradient clipped to norm 25 on its own (in the model: no global clip)
# and the state-gradient clip 25, truncated back-propagation 100, batch 100, 15,000
# iterations (days on a 2-core CPU: see benchmarks/README.md; a GPU job).
defaults:
  - override /model: srnn
  - override /data: prior_work
  - override /optim: prior_work

row: SRNN
batch_size: 100
trainer:
  max_steps: 15000
  gradient_clip_val: null
callbacks:
  noise:
    _target_: motionlab.training.callbacks.InputNoiseSchedule
