# @package _global_
# Everything the record (results/, RESULTS.md) should hold, as one plan. One command runs
# what this machine still lacks, cheapest first; a job stopped part-way resumes exactly
# from its last checkpoint in the run root; each finished job lands in results/ at once:
#   python -m motionlab.train +table=campaign hydra.sweeper.dry_run=true   # the plan, nothing run
#   python -m motionlab.train +table=campaign                              # run what is left
#   python -m motionlab.report results --markdown RESULTS.md
# The run root is paths.run_root (MOTIONLAB_RUNS, default ~/.cache/motionlab/runs). Two
# campaign processes on one machine share the plan (each job is locked while it runs);
# with 2 cores, two processes under OMP_NUM_THREADS=1 finish the plan about twice as fast.
# Precision follows the hardware (trainer.precision=auto): docs/sweeps.md, "The campaign".
# With the full release: hydra.sweeper.only_actions=null data.allow_missing=false.
defaults:
  - override /hydra/sweeper: campaign

record: results
data:
  allow_missing: true
trainer:
  precision: auto
  enable_progress_bar: false
hydra:
  mode: MULTIRUN
  sweep:
    dir: ${paths.run_root}
  sweeper:
    # the actions with test recordings in the shared partial release
    only_actions: [walking, eating, smoking, greeting, phoning, posing, purchases, sitting,
                   takingphoto, walkingdog, walkingtogether]
    plan:
      # the paper's Tables 1 and 2 at 10,000 steps, seed 0 (ERD, LSTM-3LR and S-RNN take
      # days on a CPU: they are recorded from a GPU machine with +table=table1)
      - rows: [zero_velocity, running_average_2, running_average_4]
      - rows: [zero_noise_sa, sampling_based_sa]
        actions: [walking, eating, smoking, discussion]
      - rows: [residual_sa]
        actions: [walking, eating, smoking, discussion, directions, greeting, phoning, posing,
                  purchases, sitting, sittingdown, takingphoto, waiting, walkingdog,
                  walkingtogether]
      # the seed spread of the multi-action rows
      - rows: [residual_sup_ma, residual_unsup_ma, untied_ma]
        seeds: [0, 1, 2]
      # the paper's budget, for the headline row and for a row that drifts as it trains
      - rows: [residual_sup_ma]
        steps: 100000
      - rows: [zero_noise_sa]
        actions: [walking]
        steps: 100000
      # later work at its own recipe, three seeds, S11 held out: each is scored at its
      # last, S11-chosen and test-chosen checkpoint (docs/leaderboard.md)
      - rows: [stsgcn]
        seeds: [0, 1, 2]
        steps: 28850
      - rows: [simlpe]
        seeds: [0, 1, 2]
        steps: 40000
