"""Hydra sweeper that expands a paper table into its jobs (found by Hydra's plugin scan)."""
