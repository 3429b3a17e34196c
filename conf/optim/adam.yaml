# Adam at 1e-3 with the same step schedule; `optim.scheduler=null` for a constant rate.
lr: 0.001
optimizer:
  _target_: torch.optim.Adam
  _partial_: true
  lr: ${..lr}
scheduler:
  _target_: torch.optim.lr_scheduler.StepLR
  _partial_: true
  step_size: 10000
  gamma: 0.95
interval: step
