# The worked example of the forecaster contract (motionlab/models/examples.py): an MLP on
# the last `context` velocities predicting all future frames at once. Try it with Adam:
#   python -m motionlab.train model=velocity_mlp optim=adam
_target_: motionlab.models.examples.VelocityMLP
context: 10        # observed velocities read
hidden_size: 256
max_frames: 25     # the longest forecast it can make (evaluation asks for 25)
