# @package _global_
# The reproduction record in results/ (RESULTS.md is its report): every trained row of
# Tables 1 and 2 at 10,000 steps, seed 0, bf16-mixed, on the actions that have test
# recordings in the shared partial release, and the baselines (the committed record keeps
# Residual unsup. (MA) in fp32, scored under every protocol: results/notes.md gives why):
#   python -m motionlab.train +table=record
#   python -m motionlab.report results --markdown RESULTS.md
# Jobs already in results/ are skipped, so the same command completes a record begun on
# another machine; an interrupted job resumes from its last checkpoint in hydra.sweep.dir.
# With the full release: hydra.sweeper.only_actions=null data.allow_missing=false.
defaults:
  - all
  - _self_

record: results
data:
  allow_missing: true
trainer:
  max_steps: 10000
  precision: bf16-mixed
  enable_progress_bar: false
hydra:
  sweep:
    dir: ${paths.output_dir}/record
  sweeper:
    # the table's rows but the prior-work ones (a full-length ERD, LSTM-3LR or S-RNN run takes
    # days on a CPU: they are recorded from a GPU machine with +table=table1)
    skip_rows: [erd, lstm3lr, srnn]
    only_actions: [walking, eating, smoking, greeting, phoning, posing, purchases, sitting,
                   takingphoto, walkingdog, walkingtogether]
