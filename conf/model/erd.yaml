# ERD (Fragkiadaki et al. 2015) as the S-RNN code builds it: encoder FC 500-500, two
# peephole LSTMs of 1000, decoder FC 500-100-54 (motionlab/models/prior_work/erd.py).
_target_: motionlab.models.prior_work.erd.ERD
encoder_size: 500
hidden_size: 1000
decoder_sizes: [500, 100]
state_grad_clip: 25.0   # elementwise clip of the gradient into each LSTM's previous state
