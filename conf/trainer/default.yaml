_target_: lightning.pytorch.Trainer
max_steps: 100000            # the official default
val_check_interval: 1000     # the protocol on the test windows every 1000 steps, as the official loop
check_val_every_n_epoch: null  # the training stream is endless: count steps, not epochs
num_sanity_val_steps: 0
gradient_clip_val: 5.0       # global gradient-norm clip, as the paper
gradient_clip_algorithm: norm
accelerator: auto            # cpu here; gpu when there is one (trainer.accelerator=gpu)
devices: 1
strategy: auto               # ddp for one run over several GPUs (not inside a multirun)
use_distributed_sampler: false  # DDP: the training stream shards itself; every process scores every test window
precision: 32-true           # bf16-mixed for mixed precision; auto: bf16-mixed where bf16 is native (motionlab.training.precision)
log_every_n_steps: 50
enable_progress_bar: true
