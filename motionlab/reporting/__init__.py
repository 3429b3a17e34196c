"""Reports over finished runs: the paper's tables against the published numbers, the
protocols' intervals and rankings, the in-training curves, and their figures. It reads
results files only."""
