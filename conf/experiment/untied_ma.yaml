# @package _global_
# Tables 1/2 "Untied (MA)": Residual sup. (MA) with separate encoder and decoder weights.
defaults:
  - residual_sup_ma
  - override /weights: untied

row: Untied (MA)
