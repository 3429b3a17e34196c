"""The house's rule that a default lives in one place, checked on ``conf/``: every keyword
with a default that a motionlab class takes from a config group is set in that group's
yaml, so no Python default decides a run launched from the command line. Library classes
(Lightning's, torch's) keep their own defaults, which motionlab does not restate."""

from __future__ import annotations

import inspect
from collections.abc import Iterator
from pathlib import Path

import yaml
from hydra.utils import get_object

REPO = Path(__file__).resolve().parents[1]
CONF = REPO / "conf"

#: Keywords the code fills in when it builds the object, never a yaml's to set: the data's
#: column count, what the data module is given from the run's top-level keys, a test clock.
FILLED_BY_CODE = {
    "motionlab.models.ZeroVelocity": {"input_size"},
    "motionlab.models.RunningAverage": {"input_size"},
    "motionlab.training.datamodule.MotionDataModule": {
        "horizon_ms",
        "eval_horizon_ms",
        "action",
        "batch_size",
        "seed",
        "num_workers",
        "normalization",
        "with_train",
    },
    "motionlab.training.progress.ProgressLines": {"clock"},
    # the prior work's noise table (PRIOR_WORK_NOISE), kept beside the source it cites
    "motionlab.training.callbacks.InputNoiseSchedule": {"schedule"},
}


def targets() -> Iterator[tuple[str, str, dict]]:
    """(yaml file, key path, node) of every motionlab ``_target_`` in ``conf/``."""
    for file in sorted(CONF.rglob("*.yaml")):
        name = str(file.relative_to(REPO))
        yield from _targets_in(yaml.safe_load(file.read_text()) or {}, name, "")


def _targets_in(node: object, file: str, where: str) -> Iterator[tuple[str, str, dict]]:
    if isinstance(node, dict):
        target = node.get("_target_")
        if isinstance(target, str) and target.startswith("motionlab."):
            yield file, where, node
        for key, value in node.items():
            yield from _targets_in(value, file, f"{where}.{key}")
    elif isinstance(node, list):
        for i, value in enumerate(node):
            yield from _targets_in(value, file, f"{where}[{i}]")


def unset_defaults(target: str, node: dict) -> list[str]:
    """The keywords with a Python default that ``node`` leaves to that default (none for
    a motionlab class whose constructor is a library's, as a Lightning callback's)."""
    built = get_object(target)
    constructor = built.__init__ if inspect.isclass(built) else built
    if not constructor.__module__.startswith("motionlab."):
        return []
    parameters = inspect.signature(built).parameters.values()
    filled = FILLED_BY_CODE.get(target, set())
    return [
        p.name
        for p in parameters
        if p.default is not inspect.Parameter.empty
        and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)
        and p.name not in node
        and p.name not in filled
    ]


def test_conf_holds_motionlab_targets() -> None:
    found = {node["_target_"] for _, _, node in targets()}
    assert {"motionlab.models.simlpe.SiMLPe", "motionlab.models.stsgcn.STSGCN"} <= found


def test_every_default_a_motionlab_class_takes_from_conf_is_in_its_yaml() -> None:
    unset = {
        f"{file}{where or ':'} {node['_target_']}": missing
        for file, where, node in targets()
        if (missing := unset_defaults(node["_target_"], node))
    }
    assert not unset, unset
