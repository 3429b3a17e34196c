output_dir: outputs                      # every run and sweep writes below this folder (git-ignored)
run_dir: ${hydra:runtime.output_dir}     # this run's folder: logs, checkpoints, results
# the campaign's run folders (+table=campaign): outside the work tree, kept until the jobs finish
run_root: ${oc.env:MOTIONLAB_RUNS,${oc.env:XDG_CACHE_HOME,${oc.env:HOME}/.cache}/motionlab/runs}
