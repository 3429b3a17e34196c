# The same seq2seq GRU without the residual connection (it predicts poses directly).
defaults:
  - residual
  - _self_

residual: false
