# All 15 actions in one model (the paper's "MA" rows). The group builds the data module
# (motionlab/training/datamodule.py); these are its options and their only defaults.
_target_: motionlab.training.datamodule.MotionDataModule
path: ${oc.env:MOTIONLAB_H36M,data/h3.6m.zip}  # h3.6m.zip itself, or the folder holding S1/
actions: all
one_hot: true          # supervised multi-action: append the action label; false = unsupervised
allow_missing: false   # true: skip absent recordings with one warning, list unevaluable actions
cache_dir: null        # parsed-array cache; null: $MOTIONLAB_CACHE, $XDG_CACHE_HOME/motionlab or ~/.cache/motionlab
synthetic: false       # true: generated sequences in the release format instead (see data=synthetic)
windows: random        # training windows: random (the paper's endless stream) or strided (epochs, prior work)
window_frames: null    # frames per training window; null: 50 observed + the loss horizon
window_stride: 100     # strided: frames between window starts
first_frame: 16        # strided: where the first window starts (the official code skips 16)
drop_last: false       # strided: true drops each epoch's short last batch
time_reversal: 0.0     # probability of playing a training window backwards (siMLPe: 0.5)
both_phases: false     # true: also train on each recording's other 25 fps phase (prior work)
train_subjects: [1, 6, 7, 8, 9, 11]  # the subjects trained on (5 is the test subject)
