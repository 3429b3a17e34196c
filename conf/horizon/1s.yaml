# @package data
# Train on 25 future frames (1 s): the "Sampling-based loss (SA)" row.
horizon_ms: 1000
