# @package data
# Train on 10 future frames (400 ms): the residual rows of the paper.
horizon_ms: 400
