output_dir: outputs                      # every run and sweep writes below this folder (git-ignored)
run_dir: ${hydra:runtime.output_dir}     # this run's folder: logs, checkpoints, results
