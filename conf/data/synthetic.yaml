# Generated sequences in the release's exact format (written once to the cache folder and
# read by the same reader): try every command, and test, without Human3.6M.
defaults:
  - multi_action
  - _self_

synthetic: true
