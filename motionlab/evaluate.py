"""Evaluate a forecaster on the official protocol and write ``results.json``/``.csv``.

    python -m motionlab.evaluate model=zero_velocity
    python -m motionlab.evaluate model=running_average model.frames=4
    python -m motionlab.evaluate ckpt=outputs/train/<date>/<time>/checkpoints/last.ckpt
    python -m motionlab.evaluate model=zero_velocity data.path=../shared/data/h3.6m.zip \
        data.allow_missing=true
    python -m motionlab.evaluate model=simlpe model.weights=h36m_model_40000.pth \
        'eval.protocol=[srnn8,random256,all]'   # weights trained elsewhere

The table goes to the terminal; the files go to the Hydra run folder under outputs/.
"""

from __future__ import annotations

from datetime import datetime, timezone

import hydra
from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf

from motionlab.config.checks import EVALUATE_RULES, check
from motionlab.config.friendly import friendly_errors
from motionlab.config.overrides import hydra_command
from motionlab.config.targets import load_forecaster
from motionlab.evaluation.results import print_and_write
from motionlab.evaluation.runner import Evaluation
from motionlab.evaluation.schema import Results
from motionlab.models.contract import device_of
from motionlab.training.provenance import git_commit, provenance


def evaluate(cfg: DictConfig) -> Results:
    """Evaluate what ``cfg`` names on the protocol; return the results."""
    check(cfg, EVALUATE_RULES)
    started, code = datetime.now(timezone.utc), git_commit()
    forecaster = load_forecaster(cfg)
    evaluation: Evaluation = instantiate(cfg.eval, _convert_="all")
    results = evaluation(
        forecaster.model, forecaster.data, horizon_ms=int(cfg.horizon_ms), name=forecaster.name
    )
    results.provenance = provenance(device_of(forecaster.model), None, started, code)
    results.row, results.trained_on = forecaster.row, forecaster.trained_on
    results.config = OmegaConf.to_container(cfg, resolve=True)
    return results


@hydra.main(version_base="1.3", config_path="../conf", config_name="evaluate")
@friendly_errors
def main(cfg: DictConfig) -> None:
    results = evaluate(cfg)
    print_and_write(results, cfg.paths.run_dir)


if __name__ == "__main__":
    hydra_command(main, "evaluate")
