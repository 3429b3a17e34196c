output_dir: outputs  # every run and sweep writes below this folder (git-ignored)
