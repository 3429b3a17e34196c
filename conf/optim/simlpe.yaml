# siMLPe's optimiser: Adam with L2 weight decay 1e-4, 3e-4 for 30,000 iterations, then 1e-5.
lr: 0.0003
optimizer:
  _target_: torch.optim.Adam
  _partial_: true
  lr: ${..lr}
  weight_decay: 0.0001
scheduler:
  _target_: torch.optim.lr_scheduler.MultiStepLR
  _partial_: true
  milestones: [30000]
  gamma: 0.0333333333333333  # 3e-4 -> 1e-5
interval: step
