"""Train a forecaster, evaluating it on the official protocol as it learns.

    python -m motionlab.train model=residual data=multi_action              # Residual sup. (MA)
    python -m motionlab.train model=residual data=multi_action_unsup        # Residual unsup. (MA)
    python -m motionlab.train weights=untied                                # Untied (MA)
    python -m motionlab.train data=single_action data.action=walking optim=single_action
    python -m motionlab.train model=seq2seq horizon=1s data=single_action optim=single_action
    python -m motionlab.train loss=supervised data=single_action optim=single_action  # zero noise
    python -m motionlab.train data=synthetic trainer.max_steps=300          # no dataset needed
    python -m motionlab.train ckpt_path=outputs/train/.../checkpoints/last.ckpt   # resume

Runs go to outputs/train/<date>/<time>/: TensorBoard logs (`tensorboard --logdir outputs`),
checkpoints (one per evaluation, plus last.ckpt), and results.json of the final model.
"""

from __future__ import annotations

from typing import Any

import hydra
import lightning as L
from hydra.utils import get_class, instantiate, to_absolute_path
from omegaconf import DictConfig, OmegaConf

from motionlab.checkpoint_io import AtomicCheckpointIO
from motionlab.config import actions_of, data_arguments, data_from_config, friendly_errors
from motionlab.datamodule import MotionDataModule
from motionlab.evaluation.results import print_and_write
from motionlab.evaluation.runner import evaluate_model
from motionlab.lit import MotionForecaster


def build(cfg: DictConfig) -> tuple[MotionDataModule, MotionForecaster]:
    """The data module and the LightningModule that ``cfg`` describes."""
    datamodule = MotionDataModule(
        **data_arguments(cfg.data),
        horizon_ms=int(cfg.data.horizon_ms),
        eval_horizon_ms=int(cfg.eval_horizon_ms),
        batch_size=int(cfg.batch_size),
        seed=int(cfg.seed),
        num_workers=int(cfg.num_workers),
    )
    data = datamodule.load()
    module = MotionForecaster(
        model=OmegaConf.to_container(cfg.model, resolve=True),
        input_size=data.width,
        normalization=data.normalization.state_dict(),
        actions=list(data.actions),
        one_hot=data.one_hot,
        row=cfg.row,
        **OmegaConf.to_container(cfg.optim, resolve=True),
    )
    return datamodule, module


def train(cfg: DictConfig) -> dict[str, Any]:
    """Fit, then evaluate the final weights; returns the results (also written to disk).

    Models with nothing to learn (the baselines) are evaluated straight away, so a sweep
    over every row of a table needs no special case.
    """
    L.seed_everything(int(cfg.seed), workers=True)
    if not getattr(get_class(cfg.model._target_), "trainable", True):
        results = evaluate_model(
            instantiate(cfg.model), data_from_config(cfg.data), horizon_ms=int(cfg.eval_horizon_ms)
        )
        return _describe(results, cfg, step=0, checkpoint=None)
    datamodule, module = build(cfg)
    callbacks = [instantiate(c) for c in cfg.callbacks.values()]
    trainer: L.Trainer = instantiate(
        cfg.trainer,
        logger=instantiate(cfg.logger),
        callbacks=callbacks,
        plugins=[AtomicCheckpointIO()],
    )
    ckpt_path = to_absolute_path(str(cfg.ckpt_path)) if cfg.ckpt_path else None
    trainer.fit(module, datamodule=datamodule, ckpt_path=ckpt_path)
    results = evaluate_model(
        module.model.to(module.device), datamodule.load(), horizon_ms=int(cfg.eval_horizon_ms)
    )
    return _describe(results, cfg, step=trainer.global_step, checkpoint="final")


def _describe(
    results: dict[str, Any], cfg: DictConfig, step: int, checkpoint: str | None
) -> dict[str, Any]:
    """Add what the report needs to group runs: row, action trained on, seed, config."""
    results["model"] = _run_name(cfg)
    results["row"] = cfg.row
    results["trained_on"] = actions_of(cfg.data)
    results["seed"] = int(cfg.seed)
    results["step"] = step
    results["checkpoint"] = checkpoint
    results["config"] = OmegaConf.to_container(cfg, resolve=True)
    return results


def _run_name(cfg: DictConfig) -> str:
    model = cfg.model
    if "residual" not in model:  # a baseline
        return instantiate(model).name
    parts = ["residual" if model.residual else "seq2seq"]
    parts.append("tied" if model.tied else "untied")
    parts.append(model.decoding)
    return "_".join(parts)


@hydra.main(version_base="1.3", config_path="../conf", config_name="train")
@friendly_errors
def main(cfg: DictConfig) -> None:
    results = train(cfg)
    print_and_write(results, cfg.paths.run_dir)


if __name__ == "__main__":
    main()
