"""Resuming is the run's: ``ckpt_path=`` (a checkpoint, or the run folder holding it)
continues that run with the configuration it saved, in its own folder.

Hydra keeps each run's composed configuration in ``<run>/.hydra/config.yaml``. A resume
rebuilds the run from it, so the model, data and optimiser are the run's whatever the new
command line says; the same TensorBoard run and checkpoints folder go on. Only overrides
that cannot change what is trained are taken (more steps, other devices, workers, where
the data or cache is); any other is refused with one line naming it. An override that
repeats the run's own value is no change and is accepted.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from hydra.utils import to_absolute_path
from omegaconf import DictConfig, OmegaConf, open_dict

from motionlab.config.friendly import remove_empty_run_folder
from motionlab.errors import ConfigError
from motionlab.run_state import task_overrides

#: Keys a resume may change: how long and where it runs, not what it trains.
RESUMABLE = (
    "ckpt_path",
    "trainer.max_steps",
    "trainer.accelerator",
    "trainer.devices",
    "trainer.num_nodes",
    "trainer.strategy",
    "trainer.enable_progress_bar",
    "trainer.log_every_n_steps",
    "num_workers",
    "data.path",
    "data.cache_dir",
    "data.allow_missing",
    "record",
    "early_eval_step",
)


def checkpoint_and_run(ckpt_path: str) -> tuple[Path, Path | None]:
    """The checkpoint ``ckpt_path`` names (a run folder means its ``last.ckpt``) and the
    run folder it belongs to (None for a checkpoint outside a run folder)."""
    path = Path(to_absolute_path(ckpt_path))
    if path.is_dir():
        path = path / "checkpoints" / "last.ckpt"
    run = path.parent.parent if path.parent.name == "checkpoints" else None
    if run is not None and not (run / ".hydra" / "config.yaml").is_file():
        run = None
    return path, run


def resumed(cfg: DictConfig) -> DictConfig:
    """``cfg`` itself unless it resumes a run folder; then the run's saved configuration,
    with this command line's resumable overrides, set to continue in the run's folder."""
    if not cfg.ckpt_path:
        return cfg
    checkpoint, run = checkpoint_and_run(str(cfg.ckpt_path))
    if run is None:  # a bare checkpoint: the command line says what it is
        return cfg
    saved = OmegaConf.load(run / ".hydra" / "config.yaml")
    typed = []  # the resumable keys this command line sets: only these change
    for override in task_overrides():
        key = override.split("=", 1)[0].lstrip("+~")
        if key in RESUMABLE:
            typed.append(key)
            continue
        if key.startswith("hydra."):
            continue
        if _value(cfg, key) != _value(saved, key):
            raise ConfigError(
                f"{override}: resuming {run} continues that run as it was configured, so "
                f"{key} cannot change; what may: {', '.join(RESUMABLE)}"
            )
    with open_dict(saved):
        for key in typed:
            OmegaConf.update(saved, key, OmegaConf.select(cfg, key), merge=False)
        saved.ckpt_path = str(checkpoint)
        saved.paths.run_dir = str(run)
    remove_empty_run_folder()  # this command's own folder: the run goes on in ``run``
    return saved


def _value(cfg: DictConfig, key: str) -> object:
    """The resolved value at ``key`` (a group's whole node for a group choice)."""
    node = OmegaConf.select(cfg, key, default=None, throw_on_resolution_failure=False)
    return OmegaConf.to_container(node, resolve=True) if OmegaConf.is_config(node) else node


@dataclass(frozen=True)
class RunStart:
    """How a run folder's run began, from Hydra's saved ``.hydra``: what a resumed run's
    record and provenance name (the resume's own command line names no preset)."""

    overrides: list[str]
    experiment: str | None
    sweep_job: str | None  # the job's folder in its sweep, for a job of a multirun


def started_as(cfg: DictConfig) -> RunStart | None:
    """How the run that ``cfg`` resumes (``ckpt_path=`` a run folder or a checkpoint in
    one) began; None for a fresh run or a bare checkpoint."""
    if not cfg.get("ckpt_path"):
        return None
    run = checkpoint_and_run(str(cfg.ckpt_path))[1]
    if run is None:
        return None
    hydra_file, overrides_file = run / ".hydra" / "hydra.yaml", run / ".hydra" / "overrides.yaml"
    if not (hydra_file.is_file() and overrides_file.is_file()):  # e.g. only config.yaml kept
        return None
    saved = OmegaConf.load(hydra_file).hydra
    experiment = saved.runtime.choices.get("experiment")
    return RunStart(
        overrides=[str(o) for o in OmegaConf.load(overrides_file)],
        experiment=None if experiment is None else str(experiment),
        sweep_job=str(saved.sweep.subdir) if saved.get("mode") == "MULTIRUN" else None,
    )
