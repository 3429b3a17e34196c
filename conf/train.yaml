# python -m motionlab.train model=residual data=multi_action          # Residual sup. (MA)
# python -m motionlab.train model=residual data=single_action data.action=walking optim=single_action
# python -m motionlab.train data=synthetic trainer.max_steps=200      # try it without the dataset
# python -m motionlab.train ckpt_path=outputs/train/<date>/<time>/checkpoints/last.ckpt  # resume
#
# Each group switches one thing of the paper: model (residual/seq2seq), weights
# (tied/untied), loss (sampling/supervised), horizon (400ms/1s), data (multi_action,
# multi_action_unsup, single_action, synthetic), optim (multi_action/single_action lr).
defaults:
  - _self_
  - data: multi_action
  - model: residual
  - weights: tied
  - loss: sampling
  - horizon: 400ms
  - optim: sgd
  - trainer: default
  - logger: tensorboard
  - callbacks: default
  - eval: default
  - paths: default
  - hydra: default
  - optional experiment: null

row: null             # the paper's row this run reproduces (set by experiment=...; used by report)
seed: 0               # model initialisation and the training-window stream
batch_size: 16        # the paper's
eval_horizon_ms: 1000 # in-training and final evaluation forecast 1 s (80..1000 ms reported)
num_workers: 0        # window sampling is cheap next to the GRU; workers rarely help
ckpt_path: null       # a checkpoint to resume from exactly (step, learning rate, optimiser)
select: auto          # the checkpoint results.json scores: auto (s11 when subject 11 is held out, else last), last, s11, test (an oracle)
record: null          # a folder that also keeps this job's results under its job name (results/)
early_eval_step: 100  # one srnn8 evaluation this early, printed as a line, long before the first validation; null: none
