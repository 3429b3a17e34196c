# AdamW at 1e-3, weight decay 0.01, cosine decay over the run's steps.
lr: 0.001
optimizer:
  _target_: torch.optim.AdamW
  _partial_: true
  lr: ${..lr}
  weight_decay: 0.01
scheduler:
  _target_: torch.optim.lr_scheduler.CosineAnnealingLR
  _partial_: true
  T_max: ${trainer.max_steps}
interval: step
