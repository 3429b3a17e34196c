"""Evaluate a forecaster on the official protocol and write ``results.json``/``.csv``.

    python -m motionlab.evaluate model=zero_velocity
    python -m motionlab.evaluate model=running_average model.frames=4
    python -m motionlab.evaluate ckpt=outputs/train/<date>/<time>/checkpoints/last.ckpt
    python -m motionlab.evaluate model=zero_velocity data.path=../shared/data/h3.6m.zip \
        data.allow_missing=true

The table goes to the terminal; the files go to the Hydra run folder under outputs/.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import hydra
from hydra.utils import to_absolute_path
from omegaconf import DictConfig, OmegaConf
from torch import nn

from motionlab.config import data_from_config, eval_arguments, friendly_errors
from motionlab.data import MotionData
from motionlab.errors import ConfigError
from motionlab.evaluation.results import print_and_write
from motionlab.evaluation.runner import evaluate_model
from motionlab.lit import MotionForecaster
from motionlab.models.contract import build_forecaster, model_name
from motionlab.validate import EVALUATE_RULES, check, check_checkpoint


@dataclass
class EvaluationTarget:
    """A model to evaluate, the data to evaluate it on, and what the report groups it by."""

    model: nn.Module
    data: MotionData
    name: str | None = None
    row: str | None = None  # the paper row a checkpoint was trained for
    trained_on: str = "all"  # "all" or the one action a single-action model knows


def load_forecaster(cfg: DictConfig) -> EvaluationTarget:
    """The model (``ckpt=...`` or ``model=...``) and the data to evaluate it on.

    A checkpoint brings its own model, statistics, actions and one-hot setting, so only
    the test subject's recordings are read.
    """
    if not cfg.ckpt:
        data = data_from_config(cfg.data)
        model, _ = build_forecaster(
            OmegaConf.to_container(cfg.model, resolve=True),
            data.width,
            raw_columns=data.normalization.dims_to_use,
        )
        return EvaluationTarget(model.to(cfg.device), data)
    module = load_checkpoint(to_absolute_path(str(cfg.ckpt)), cfg.device)
    actions = list(module.hparams.actions)
    data = data_from_config(
        cfg.data,
        normalization=module.normalization,
        with_train=False,
        actions=actions,
        one_hot=module.hparams.one_hot,
    )
    return EvaluationTarget(
        module.model,
        data,
        name=f"{model_name(module.model)} ({Path(str(cfg.ckpt)).name})",
        row=module.hparams.get("row"),
        trained_on=actions[0] if len(actions) == 1 else "all",
    )


def evaluate(cfg: DictConfig) -> dict[str, Any]:
    """Evaluate what ``cfg`` names on the protocol; return the results."""
    check(cfg, EVALUATE_RULES)
    forecaster = load_forecaster(cfg)
    results = evaluate_model(
        forecaster.model,
        forecaster.data,
        horizon_ms=int(cfg.horizon_ms),
        name=forecaster.name,
        **eval_arguments(cfg.eval),
    )
    results["row"], results["trained_on"] = forecaster.row, forecaster.trained_on
    results["config"] = OmegaConf.to_container(cfg, resolve=True)
    return results


def load_checkpoint(path: str, device: str) -> MotionForecaster:
    """A training checkpoint as its LightningModule, in evaluation mode."""
    check_checkpoint("ckpt", path)
    try:
        return MotionForecaster.load_from_checkpoint(path, map_location=device).eval()
    except TypeError as error:  # hyperparameters this version's LightningModule lacks
        raise ConfigError(
            f"ckpt={path}: written by another version of motionlab ({error}); evaluate it "
            "with the commit that trained it (its results.json names the commit)"
        ) from None


@hydra.main(version_base="1.3", config_path="../conf", config_name="evaluate")
@friendly_errors
def main(cfg: DictConfig) -> None:
    results = evaluate(cfg)
    print_and_write(results, cfg.paths.run_dir)


if __name__ == "__main__":
    main()
