# @package _global_
# Every row of the paper's Table 1 (walking, eating, smoking, discussion):
#   python -m motionlab.train +table=table1
#   python -m motionlab.report outputs/multirun/<date>/<time>
defaults:
  - override /hydra/sweeper: table

hydra:
  mode: MULTIRUN
  sweeper:
    rows:  # experiment preset -> actions of single-action rows (null: one model for all)
      erd: [walking, eating, smoking, discussion]
      lstm3lr: [walking, eating, smoking, discussion]
      srnn: [walking, eating, smoking, discussion]
      zero_velocity: null
      running_average_2: null
      running_average_4: null
      zero_noise_sa: [walking, eating, smoking, discussion]
      sampling_based_sa: [walking, eating, smoking, discussion]
      residual_sa: [walking, eating, smoking, discussion]
      residual_unsup_ma: null
      residual_sup_ma: null
      untied_ma: null
    seeds: 1  # hydra.sweeper.seeds=3 for mean +- std
