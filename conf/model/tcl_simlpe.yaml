# TCL + siMLPe (Tang et al., NeurIPS 2023): siMLPe trained by temporal continual learning
# with prior compensation, on 10 observed frames. Its forecast is siMLPe's
# (motionlab/models/simlpe.py) with a DCT of 10 frames and passes of 10: the model reads
# the last 10 of the protocol's 50 frames. Its release loads as it is (the adapter keeps
# the forecaster, without the training's prior-compensation head):
#   python -m motionlab.evaluate model=tcl_simlpe model.weights=../shared/checkpoints/tcl_simlpe/model.pth
# Training here runs siMLPe's own objective on 10 frames, not TCL's staged curriculum.
_target_: motionlab.models.simlpe.SiMLPe
observed_frames: 10   # the DCT's length: the last 10 observed frames
output_frames: 10     # frames per pass; longer forecasts feed the passes back
blocks: 48
impl: fast            # fast (one product per FC over all windows) or reference (the authors' layout)
stack_residual: false  # true (model=simlpe_2023): a skip around the whole block stack
name: TCL + siMLPe    # how results and reports call it
weights: null         # TCL's release: ../shared/checkpoints/tcl_simlpe/model.pth
