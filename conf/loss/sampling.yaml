# Sampling-based loss: the decoder always feeds back its own prediction.
decoding: sampling
