# Plain SGD, as the paper: lr 0.005 for multi-action models.
lr: 0.005
lr_decay: 0.95           # multiplied in ...
lr_decay_steps: 10000    # ... every 10k steps
