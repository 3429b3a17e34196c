"""The forecaster a model config names, built with Hydra's ``instantiate``.

The contract itself (:mod:`motionlab.models.contract`) knows nothing of configs; this is
where a ``model=`` config (its ``_target_``, keys and optional ``weights``) becomes a
model that follows it, and where Hydra's errors about a wrong target or argument become
one line for the user. Training builds its model here (so that a checkpoint rebuilds it),
and so do the evaluating commands for a model given by its config.
"""

from __future__ import annotations

import inspect
import logging
from collections.abc import Sequence
from typing import Any

from hydra.errors import InstantiationException
from hydra.utils import get_object, instantiate
from torch import nn

from motionlab.data.h36m import NUM_COLUMNS
from motionlab.errors import ConfigError
from motionlab.models.contract import input_size_for, space_of
from motionlab.models.weights import load_weights


def _accepts(factory: Any, parameter: str) -> bool:
    try:
        return parameter in inspect.signature(factory).parameters
    except (TypeError, ValueError):  # a callable without a signature
        return False


def build_forecaster(
    config: dict[str, Any], normalized_width: int, raw_columns: Sequence[int] | None = None
) -> tuple[nn.Module, int]:
    """The model a config describes, and the ``input_size`` it was given.

    The space is read from the ``_target_`` before building (a class attribute, or an
    attribute of a factory function), so that ``input_size`` can be that space's width.
    ``raw_columns``: the raw column of each standardised pose column (the normalisation's
    ``dims_to_use``), passed on to a constructor that asks for it.
    """
    target = config.get("_target_")
    if not target:
        raise ConfigError("model._target_ is not set: name the forecaster's class or factory")
    config = dict(config)
    weights = config.pop("weights", None)
    hydra_log = logging.getLogger("hydra.utils")  # it logs the failure we report in one line
    was_disabled, hydra_log.disabled = hydra_log.disabled, True
    try:
        factory = get_object(str(target))
    except (ImportError, AttributeError) as error:
        cause = error.__cause__ or error
        raise ConfigError(
            f"model._target_={target}: cannot import it ({type(cause).__name__}: {cause}); "
            "is its module on PYTHONPATH?"
        ) from None
    finally:
        hydra_log.disabled = was_disabled
    declared = space_of(factory)
    input_size = input_size_for(declared, normalized_width)
    extra: dict[str, Any] = {}
    if _accepts(factory, "raw_columns"):
        if declared == "xyz":
            raise ConfigError(f"model={target} asks for raw_columns, which xyz frames lack")
        if declared != "normalized":
            raw_columns = range(NUM_COLUMNS)
        elif raw_columns is None:
            raise ConfigError(f"model={target} needs the normalisation's raw columns")
        extra["raw_columns"] = [int(c) for c in raw_columns]
    try:
        model = instantiate(config, input_size=input_size, **extra, _convert_="all")
    except InstantiationException as error:
        cause = error.__cause__
        if isinstance(cause, ConfigError):
            raise cause from None
        if isinstance(cause, (TypeError, ValueError)):  # a wrong or missing argument
            raise ConfigError(f"model={target}: {cause}") from None
        raise
    if not isinstance(model, nn.Module):
        raise ConfigError(
            f"model._target_={target} built a {type(model).__name__}, not an nn.Module"
        )
    if not hasattr(model, "space"):  # a factory's plain module: the factory says its space
        model.space = declared
    if space_of(model) != declared:
        raise ConfigError(
            f"model._target_={target} declares space {declared!r} but built a model in "
            f"{space_of(model)!r}: set the same `space` on the factory as on the model"
        )
    if weights:
        load_weights(model, weights)
    return model, input_size
