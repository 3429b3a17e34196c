# The prior-work (ERD, LSTM-3LR, S-RNN) optimiser: v = 0.99 v - lr g, p += v (VelocitySGD,
# not torch's momentum form); lr 1e-3, x0.1 past iterations 1500 and 4500. Their global
# gradient-norm clip was 25: add trainer.gradient_clip_val=25.
lr: 0.001
optimizer:
  _target_: motionlab.training.optim.VelocitySGD
  _partial_: true
  lr: ${..lr}
  momentum: 0.99
scheduler:
  _target_: torch.optim.lr_scheduler.MultiStepLR
  _partial_: true
  milestones: [1500, 4500]
  gamma: 0.1
interval: step
