# @package _global_
# Both tables in one sweep, each model trained once:
#   python -m motionlab.train +table=all
defaults:
  - override /hydra/sweeper: table

hydra:
  mode: MULTIRUN
  sweeper:
    rows:
      erd: [walking, eating, smoking, discussion]
      lstm3lr: [walking, eating, smoking, discussion]
      srnn: [walking, eating, smoking, discussion]
      zero_velocity: null
      running_average_2: null
      running_average_4: null
      zero_noise_sa: [walking, eating, smoking, discussion]
      sampling_based_sa: [walking, eating, smoking, discussion]
      residual_sa: [walking, eating, smoking, discussion, directions, greeting, phoning, posing,
                    purchases, sitting, sittingdown, takingphoto, waiting, walkingdog,
                    walkingtogether]
      residual_unsup_ma: null
      residual_sup_ma: null
      untied_ma: null
    seeds: 1
