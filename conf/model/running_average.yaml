# Repeat the mean of the last K observed frames in Euler-angle space (Table 1: K = 2, 4).
_target_: motionlab.models.RunningAverage
frames: 2
