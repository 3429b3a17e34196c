# @package _global_
# The record's multi-action rows (Residual sup. (MA), Residual unsup. (MA), Untied (MA)) at
# three seeds, into results/ as the record's other jobs (10,000 steps, bf16):
#   python -m motionlab.train +table=seeds
# Seeds already in results/ are skipped; hydra.sweeper.seeds=5 asks for more.
defaults:
  - record
  - _self_

hydra:
  sweeper:
    seeds: 3
    # the record's table without its single-action rows and baselines
    skip_rows: [erd, lstm3lr, srnn, zero_velocity, running_average_2, running_average_4,
                zero_noise_sa, sampling_based_sa, residual_sa]
