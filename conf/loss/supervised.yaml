# Supervised decoding: ground truth fed back during training (the paper's "zero noise").
decoding: supervised
