# The prior-work models' training data (ERD, LSTM-3LR, S-RNN, as the S-RNN code trained
# them): one action (data.action=...), no label, both 25 fps phases of every training
# recording, every 150-frame window (plus its next-frame target) from frame 16 at a stride
# of 100, reshuffled each epoch.
defaults:
  - single_action
  - _self_

one_hot: false
both_phases: true
windows: strided
window_frames: 151
window_stride: 100
