# @package _global_
# Every row of the paper's Table 2 (the other 11 actions and the average):
#   python -m motionlab.train +table=table2
defaults:
  - override /hydra/sweeper: table

hydra:
  mode: MULTIRUN
  sweeper:
    rows:
      zero_velocity: null
      residual_sa: [directions, greeting, phoning, posing, purchases, sitting, sittingdown,
                    takingphoto, waiting, walkingdog, walkingtogether]
      residual_unsup_ma: null
      residual_sup_ma: null
      untied_ma: null
    seeds: 1
