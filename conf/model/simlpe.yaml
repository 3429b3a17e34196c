# siMLPe (Guo et al. 2023): DCT + 48 temporal-FC/layer-norm blocks on the 22 joints' 3D
# positions (motionlab/models/simlpe.py). Its recipe: experiment=simlpe. Released weights:
#   python -m motionlab.evaluate model=simlpe model.weights=../shared/checkpoints/simlpe/h36m_model_40000.pth
_target_: motionlab.models.simlpe.SiMLPe
observed_frames: 50   # the DCT's length: the frames read
output_frames: 10     # frames per pass; longer forecasts feed the passes back
blocks: 48
impl: fast            # fast (one product per FC over all windows) or reference (the authors' layout)
stack_residual: false  # true (model=simlpe_2023): a skip around the whole block stack
name: siMLPe          # how results and reports call it
weights: null         # a weights file trained elsewhere (torch.save'd state dict or .safetensors)
