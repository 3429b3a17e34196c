# S-RNN (Jain et al. 2016) on the simple human graph, as its authors' code builds it: five
# body-part nodes (arms and legs share weights per type), spatial edge RNNs FC 256-256 and
# a peephole LSTM of 512, temporal edges FC 256-256, node RNNs a peephole LSTM of 512 and
# FC 256-100-(the node's columns) (motionlab/models/prior_work/srnn.py).
_target_: motionlab.models.prior_work.srnn.SRNN
fc_size: 256
edge_lstm_size: 512
node_lstm_size: 512
decoder_sizes: [256, 100]
state_grad_clip: 25.0   # elementwise clip of the gradient into each LSTM's previous state
type_grad_clip: 25.0    # each node type's gradient clipped to this norm on its own
