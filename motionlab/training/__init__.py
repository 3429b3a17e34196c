"""Training with Lightning: the LightningModule that trains any forecaster, the data
module that serves its windows, callbacks, optimisers, checkpoints and what a run records
about itself (provenance, job names, validation curves)."""
