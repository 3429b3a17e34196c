# How the final evaluation (and motionlab.evaluate / visualize) scores a model
# (motionlab.evaluation.runner.Evaluation); the in-training validation every 1000 steps is
# always the official srnn8.
_target_: motionlab.evaluation.runner.Evaluation
protocol: srnn8   # srnn8 (official, 8 windows), random256 (later work), all; or a list: [srnn8,random256,all]
stride: null      # `all`: 25 fps frames between window starts; null: the protocol's own (10 = 400 ms)
bootstrap:        # the 95% intervals over windows
  _target_: motionlab.evaluation.intervals.Bootstrap
  resamples: 1000
  seed: 0
  level: 0.95
