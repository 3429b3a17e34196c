# The paper's optimiser: plain SGD, the rate x0.95 every 10k steps (stepped per step).
# `optim.lr=` sets the rate; the optimiser and scheduler are Hydra partials that the
# LightningModule completes with the parameters and the optimiser.
lr: 0.005
optimizer:
  _target_: torch.optim.SGD
  _partial_: true
  lr: ${..lr}
scheduler:
  _target_: torch.optim.lr_scheduler.StepLR
  _partial_: true
  step_size: 10000
  gamma: 0.95
interval: step   # the scheduler steps every training step (or `epoch`)
