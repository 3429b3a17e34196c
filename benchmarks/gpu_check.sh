#!/usr/bin/env bash
# The GPU checks in one short run, its figures into one folder:
#   benchmarks/gpu_check.sh [OUT_DIR] [--cpu] [--steps N]
# OUT_DIR defaults to $OUT (the device machine's output folder) or ./gpu_check.
#  1. equality: tests/models/test_device.py (the reference GRU on the device against the float64
#     CPU reference, a torch.compile'd training step with CUDA graphs keeping its
#     gradients, evaluation on the device);
#  2. speed: benchmarks/train_step.py on the device (plain loop vs model vs compiled with
#     mode reduce-overhead), ms/step and ratios;
#  3. a bf16-mixed training run (2,000 steps by default) on the synthetic release, with
#     its wall time and results.
# --cpu runs the same three parts on the CPU (200 steps), to check the script itself.
set -uo pipefail
cd "$(dirname "$0")/.."
out="${OUT:-gpu_check}"; device=cuda; accelerator=gpu; steps=2000
while [ $# -gt 0 ]; do
  case "$1" in
    --cpu) device=cpu; accelerator=cpu; steps=200 ;;
    --steps) shift; steps="$1" ;;
    *) out="$1" ;;
  esac
  shift
done
mkdir -p "$out"
status=0
{ nvidia-smi || true; python -c "import torch; print(torch.__version__, torch.cuda.is_available())"; } \
  > "$out/device.txt" 2>&1

echo "== equality ($device)"
MOTIONLAB_TEST_DEVICE=$device python -m pytest -q -p no:cacheprovider tests/models/test_device.py \
  > "$out/equality.txt" 2>&1 || status=1
tail -n 3 "$out/equality.txt"

echo "== train_step ($device)"
python benchmarks/train_step.py --device "$device" --compile --compile-mode reduce-overhead \
  --repeats 21 > "$out/train_step.txt" 2>&1 || status=1
tail -n 12 "$out/train_step.txt"

echo "== $steps-step bf16-mixed run ($accelerator)"
start=$(date +%s)
python -m motionlab.train data=synthetic trainer.accelerator="$accelerator" \
  trainer.precision=bf16-mixed trainer.max_steps="$steps" trainer.enable_progress_bar=false \
  paths.run_dir="$out/run" > "$out/train.txt" 2>&1 || status=1
echo "wall time: $(( $(date +%s) - start )) s" | tee -a "$out/train.txt"
grep -A 3 "^ms " "$out/train.txt" | head -n 4
exit $status
