# Your own forecaster (see "Your own model" in the README): name its class or factory,
# and give its own options with +model.KEY=VALUE:
#   python -m motionlab.train model=custom model._target_=mypkg.MyModel +model.width=64
_target_: ???
