#!/usr/bin/env bash
# siMLPe's full recipe (experiment=simlpe: 40,000 iterations at batch 256, seed 0) into the
# record, results/simlpe/40k_fp32/seed0: hours on a CPU (the campaign, +table=campaign, runs
# its seeds 0-2 in the machine's precision). Run it again after any stop: it resumes
# from the run folder's last checkpoint when there is one and starts the run when not.
#   SIMLPE_RUN=/somewhere/outside/the/tree bash benchmarks/record_simlpe.sh
set -euo pipefail
cd "$(dirname "$0")/.."
run=${SIMLPE_RUN:-outputs/record/simlpe}
if [ -f "$run/checkpoints/last.ckpt" ]; then
  exec python -m motionlab.train ckpt_path="$run"
fi
exec python -m motionlab.train experiment=simlpe data.allow_missing=true record=results \
  hydra.run.dir="$run" callbacks.checkpoint.every_n_train_steps=1000
