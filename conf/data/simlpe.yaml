# Later work's training data (siMLPe, as its code reads it): subjects 1, 6, 7, 8, 9 (11 left
# out), all actions, no label, every 60-frame window (50 observed + 10) at stride 1 from the
# first frame, reshuffled each epoch with the short last batch dropped, each window played
# backwards with probability 0.5.
defaults:
  - multi_action
  - _self_

one_hot: false
train_subjects: [1, 6, 7, 8, 9]
windows: strided
window_frames: 60
window_stride: 1
first_frame: 0
drop_last: true
time_reversal: 0.5
