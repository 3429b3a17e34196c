# python -m motionlab.predict ckpt=outputs/train/<date>/<time>/checkpoints/last.ckpt input=walking_1.txt
defaults:
  - _self_
  - paths: default
  - hydra: default

ckpt: ???          # a checkpoint motionlab.train wrote
input: ???         # a recording in the release's text format: 99 comma-separated values a line
input_fps: 50      # 50 as the release (every second frame is used); 25 if already at 25 fps
start: null        # the 25 fps frame where the 50 observed frames begin; null: the last 50
frames: 25         # how many 25 fps frames to forecast
action: null       # the action label, for models trained with one (the single action by default)
output: null       # the forecast file (release format, 25 fps); null: forecast.txt in the run folder
strip: false       # also draw the observed and forecast poses as a skeleton strip (PNG)
device: cpu        # or cuda
