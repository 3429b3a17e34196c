# How the final evaluation (and motionlab.evaluate / visualize) scores a model; the
# in-training validation every 1000 steps is always the official srnn8.
protocol: srnn8   # srnn8 (official, 8 windows), random256 (later work), all; or a list: [srnn8,random256,all]
stride: 10        # `all`: 25 fps frames between window starts (10 = 400 ms)
bootstrap:        # the 95% intervals over windows
  resamples: 1000
  seed: 0
  level: 0.95
