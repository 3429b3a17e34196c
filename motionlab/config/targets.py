"""What the evaluating commands score: a model built from its config, or a checkpoint's,
with the data to score it on."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from hydra.utils import instantiate, to_absolute_path
from omegaconf import DictConfig, OmegaConf
from torch import nn

from motionlab.data import MotionData
from motionlab.models.contract import model_name
from motionlab.training.checkpoints import load_checkpoint
from motionlab.training.forecaster_config import build_forecaster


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
    the test subject's recordings are read, as its run read them: a run that allowed a
    partial copy (``data.allow_missing``) or trained on synthetic data is scored so
    without saying it again.
    """
    if not cfg.ckpt:
        data = instantiate(cfg.data, _convert_="all").load()
        model, _ = build_forecaster(
            OmegaConf.to_container(cfg.model, resolve=True),
            data.width,
            raw_columns=data.normalization.dims_to_use,
        )
        weights = cfg.model.get("weights")  # trained elsewhere: named after its file
        name = f"{model_name(model)} ({Path(str(weights)).name})" if weights else None
        return EvaluationTarget(model.to(cfg.device), data, name=name)
    module = load_checkpoint(to_absolute_path(str(cfg.ckpt)), cfg.device)
    actions = list(module.hparams.actions)
    # a partial, completed with objects (instantiate would turn them into configs)
    datamodule = instantiate(cfg.data, _partial_=True, _convert_="all")
    carried = module.hparams.get("data_settings") or {}
    data = datamodule(
        normalization=module.normalization,
        with_train=False,
        actions=actions,
        action=None,
        one_hot=module.hparams.one_hot,
        allow_missing=bool(cfg.data.allow_missing or carried.get("allow_missing")),
        synthetic=bool(cfg.data.synthetic or carried.get("synthetic")),
    ).load()
    return EvaluationTarget(
        module.model,
        data,
        name=f"{model_name(module.model)} ({Path(str(cfg.ckpt)).name})",
        row=module.hparams.get("row"),
        trained_on=actions[0] if len(actions) == 1 else "all",
    )
