# Repeat the last observed frame (Table 1, "Zero-velocity").
_target_: motionlab.models.ZeroVelocity
