# The paper's model: seq2seq GRU whose output adds to its input (it models velocities).
_target_: motionlab.models.Seq2SeqGRU
hidden_size: 1024     # the paper's single 1024-unit GRU
num_layers: 1
residual: true
tied: ${weights.tied}   # weights=tied|untied
decoding: ${loss.decoding}  # loss=sampling|supervised
init: tensorflow      # the official TF 1.x initialisation; `pytorch` for PyTorch's defaults
impl: auto            # the GRU's implementation: auto (fused on a CPU in fp32), fused, reference
