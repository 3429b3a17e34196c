"""Evaluate a forecaster on the official protocol and write ``results.json``/``.csv``.

    python -m motionlab.evaluate model=zero_velocity
    python -m motionlab.evaluate model=running_average model.frames=4
    python -m motionlab.evaluate model=zero_velocity data.path=../shared/data/h3.6m.zip \
        data.allow_missing=true

The table goes to the terminal; the files go to the Hydra run folder under outputs/.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import hydra
from hydra.core.hydra_config import HydraConfig
from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf

from motionlab.config import data_from_config, friendly_errors
from motionlab.errors import ConfigError
from motionlab.evaluation.results import format_table, write_results
from motionlab.evaluation.runner import evaluate_model


def evaluate(cfg: DictConfig) -> dict[str, Any]:
    """Build the model and data that ``cfg`` names, evaluate, and return the results."""
    if cfg.ckpt:
        raise ConfigError("evaluating checkpoints needs the training module (not built yet)")
    model = instantiate(cfg.model).to(cfg.device)
    data = data_from_config(cfg.data)
    results = evaluate_model(model, data, horizon_ms=int(cfg.horizon_ms))
    results["config"] = OmegaConf.to_container(cfg, resolve=True)
    return results


@hydra.main(version_base="1.3", config_path="../conf", config_name="evaluate")
@friendly_errors
def main(cfg: DictConfig) -> None:
    results = evaluate(cfg)
    print(format_table(results))
    files = write_results(results, HydraConfig.get().runtime.output_dir)
    print("wrote " + ", ".join(str(Path(f)) for f in files))


if __name__ == "__main__":
    main()
