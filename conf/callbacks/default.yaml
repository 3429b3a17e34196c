checkpoint:
  _target_: lightning.pytorch.callbacks.ModelCheckpoint
  dirpath: ${paths.run_dir}/checkpoints
  filename: step{step:06d}
  auto_insert_metric_name: false
  every_n_train_steps: ${trainer.val_check_interval}  # one per evaluation ...
  save_top_k: -1                                     # ... all kept
  save_last: true                                    # plus last.ckpt to resume from
  enable_version_counter: false  # last.ckpt is replaced, never set beside as last-v1.ckpt
# last.ckpt also every `minutes` of training, whatever a step costs, so that a run killed
# without warning (SIGKILL, a machine taken back) loses at most that much of its work
resume_point:
  _target_: motionlab.training.checkpoints.ResumePoint
  dirpath: ${paths.run_dir}/checkpoints
  train_time_interval:
    _target_: datetime.timedelta
    minutes: 10
  save_top_k: 0                  # no step file: the kept checkpoints are the one above
  save_last: true
  enable_version_counter: false
lr_monitor:
  _target_: lightning.pytorch.callbacks.LearningRateMonitor
  logging_interval: step
# Ctrl-C / SIGTERM during training: last.ckpt at the end of the step in progress, one line
# with the resume command, exit status 130 / 143 (a second signal stops at once)
interrupts:
  _target_: motionlab.training.interrupts.CheckpointOnInterrupt
  dirpath: ${paths.run_dir}/checkpoints
# validation.csv beside results.json, rewritten after every in-training evaluation
curves:
  _target_: motionlab.training.validation_log.ValidationCurves
  dirpath: ${paths.run_dir}
# one evaluation at step early_eval_step (train.yaml): a line and TensorBoard's val/ curves
early_eval:
  _target_: motionlab.training.early_eval.EarlyEvaluation
  step: ${early_eval_step}
# with the progress bar off (trainer.enable_progress_bar=false: a run in the background,
# its output in a log), a line every `minutes` instead: the step, s/step and the time left
progress_lines:
  _target_: motionlab.training.progress.ProgressLines
  minutes: 10
