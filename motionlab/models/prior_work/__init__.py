"""The prior-work rows of the paper's tables, as the S-RNN authors' code trained them:
ERD and LSTM-3LR (Fragkiadaki et al. 2015), S-RNN (Jain et al. 2016), and what they share
(the peephole LSTM, next-frame training with truncated back-propagation)."""
