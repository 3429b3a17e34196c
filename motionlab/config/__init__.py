"""From Hydra's configuration to the library's objects, checked before any work: what the
commands share (building, value checks, one-line errors). The libraries below never
import it."""
