# LSTM-3LR (Fragkiadaki et al. 2015) as the S-RNN code builds it: three peephole LSTMs of
# 1000 with skip inputs, a linear read-out of all three (motionlab/models/prior_work/lstm3lr.py).
_target_: motionlab.models.prior_work.lstm3lr.LSTM3LR
hidden_size: 1000
layers: 3
state_grad_clip: 25.0   # elementwise clip of the gradient into each LSTM's previous state
