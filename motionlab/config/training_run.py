"""The train command's work, from its configuration to the record.

:func:`train_and_select` fits a forecaster (continuing exactly from a ``last.ckpt`` left in
its run folder), scores the final weights by ``cfg.eval`` and, for a run that holds
subject 11 out, scores every kept checkpoint on subjects 11 and 5 and applies each
checkpoint rule (:mod:`motionlab.training.selection`). :func:`run_and_record` adds what
``python -m motionlab.train`` does around it: skip a finished run, keep the results of a
run continued past its end, and write the run folder's and the record's files.
"""

from __future__ import annotations

import json
import shutil
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import lightning as L
from hydra.utils import instantiate, to_absolute_path
from omegaconf import DictConfig, OmegaConf

from motionlab.config.checks import TRAIN_RULES, check
from motionlab.config.resume import checkpoint_and_run, resumed, started_as
from motionlab.config.rows import row_of
from motionlab.evaluation.results import SCORES_FILE, SELECTION_FOLDER, print_and_write
from motionlab.evaluation.runner import Evaluation
from motionlab.evaluation.schema import Results
from motionlab.evaluation.validation_file import FILE as VALIDATION_FILE
from motionlab.models.contract import is_trainable
from motionlab.models.weights import read_state_dict
from motionlab.run_state import choice, sweep_subdir
from motionlab.training.build import build
from motionlab.training.campaign import Job
from motionlab.training.checkpoints import AtomicCheckpointIO, check_checkpoint
from motionlab.training.datamodule import MotionDataModule
from motionlab.training.module import MotionForecaster
from motionlab.training.precision import hardware
from motionlab.training.precision import resolve as resolve_precision
from motionlab.training.progress import StepProgressBar
from motionlab.training.provenance import describe_device, git_commit, provenance
from motionlab.training.quiet import quiet_lightning
from motionlab.training.segments import RunSegments
from motionlab.training.selection import (
    CRITERION,
    RULES,
    TITLES,
    chosen,
    kept_checkpoints,
    resolve_rule,
    score_checkpoints,
    write_scores,
)


def train(cfg: DictConfig) -> Results | None:
    """Fit, then evaluate; returns the results of the checkpoint ``select=`` names (the
    final weights unless the run holds subject 11 out, :mod:`motionlab.training.selection`).

    Models with nothing to learn (the baselines) are evaluated straight away, so a sweep
    over every row of a table needs no special case. A run folder that holds
    ``checkpoints/last.ckpt`` (a sweep run again into the same ``hydra.sweep.dir``)
    continues from it exactly.
    """
    return train_and_select(cfg)[0]


def train_and_select(cfg: DictConfig) -> tuple[Results | None, dict[str, Results]]:
    """:func:`train`, and for a run that holds subject 11 out the results under the other
    checkpoint rules too, by rule (empty otherwise); None in a data-parallel run's other
    processes."""
    check(cfg, TRAIN_RULES)
    ckpt_path = str(checkpoint_and_run(str(cfg.ckpt_path))[0]) if cfg.ckpt_path else None
    if ckpt_path:
        check_checkpoint("ckpt_path", ckpt_path)
    started, code = datetime.now(timezone.utc), git_commit()
    run_dir = Path(str(cfg.paths.run_dir))
    L.seed_everything(int(cfg.seed), workers=True, verbose=False)
    datamodule, module = build(cfg, row_of(cfg))
    trainable = is_trainable(module.model)
    rule = resolve_rule(str(cfg.select), datamodule.holds_out) if trainable else "last"
    # named once the configuration is accepted: a rejected value prints its line only
    print(f"run folder: {run_dir}\ncurves: tensorboard --logdir {run_dir}", flush=True)
    if not trainable:
        made = provenance("cpu", None, started, code)
        return _final_results(module, datamodule, cfg, made, step=0, checkpoint=None), {}
    machine = hardware(str(cfg.trainer.accelerator))
    precision, reason = resolve_precision(str(cfg.trainer.precision), machine)
    print(reason, flush=True)
    callbacks = [instantiate(c) for c in cfg.callbacks.values()]
    if cfg.trainer.get("enable_progress_bar", True):  # Lightning refuses a bar otherwise
        callbacks.append(StepProgressBar())
    segment = {
        "started": started.isoformat(timespec="seconds"),
        "precision": precision,
        **machine.as_provenance(),
        "commit": code["commit"],
        "dirty": code["dirty"],
    }
    segments = RunSegments(segment, describe_device)
    trainer: L.Trainer = instantiate(
        cfg.trainer,
        precision=precision,
        logger=instantiate(cfg.logger),
        callbacks=[*callbacks, segments],
        plugins=[AtomicCheckpointIO()],
    )
    interrupted = run_dir / "checkpoints" / "last.ckpt"
    if ckpt_path is None and interrupted.exists():
        print(f"resuming from {interrupted}")
        ckpt_path = str(interrupted)
    trainer.fit(module, datamodule=datamodule, ckpt_path=ckpt_path, weights_only=True)
    if not trainer.is_global_zero:  # data-parallel: one process evaluates and writes
        return None, {}
    first = started_as(cfg)  # a resumed run folder: the command the run began with
    made = provenance(
        module.device,
        str(trainer.precision),
        started,
        code,
        began_with=first.overrides if first else None,
        machine={**machine.as_provenance(), "precision_reason": reason},
        segments=segments.segments(trainer.global_step),
        resumed_from=ckpt_path,
    )
    final = _final_results(
        module, datamodule, cfg, made, step=trainer.global_step, checkpoint="final"
    )
    if not datamodule.holds_out:
        return final, {}
    return _select(module, datamodule, cfg, final, rule)


def _select(
    module: MotionForecaster,
    datamodule: MotionDataModule,
    cfg: DictConfig,
    final: Results,
    rule: str,
) -> tuple[Results, dict[str, Results]]:
    """Every kept checkpoint scored on subjects 11 and 5 (``selection.csv``), then the
    results under each rule: ``rule``'s, and the others' by rule. ``last`` is the final
    weights (``final``, already scored)."""
    run_dir = Path(str(cfg.paths.run_dir))
    horizon_ms = int(cfg.eval_horizon_ms)
    model = module.model.to(module.device)
    scores = score_checkpoints(
        model, datamodule.load(), kept_checkpoints(run_dir / "checkpoints"), horizon_ms
    )
    write_scores(scores, run_dir)
    by_rule: dict[str, Results] = {}
    for name in RULES:
        pick = chosen(scores, name)
        if name == "last":
            results, step = final, int(final.step or 0)
        else:
            model.load_state_dict(read_state_dict(pick.path))
            results = _final_results(
                module, datamodule, cfg, final.provenance or {}, pick.step, pick.path.name
            )
            step = pick.step
        results.selection = {
            "rule": name,
            "title": TITLES[name],
            "headline": name == rule,  # the one the run's own results.json carries
            "step": step,
            "criterion": CRITERION,
            **({"s11": pick.held_out, "s5": pick.test} if pick.step == step else {}),
            "steps_scored": [s.step for s in scores],
        }
        by_rule[name] = results
    return by_rule.pop(rule), by_rule


def _final_results(
    module: MotionForecaster,
    datamodule: MotionDataModule,
    cfg: DictConfig,
    made: dict[str, Any],
    step: int,
    checkpoint: str | None,
) -> Results:
    """The final weights scored by ``cfg.eval``, with what the report needs to group runs
    (row, action trained on, seed, config) and how the run was made."""
    evaluation: Evaluation = instantiate(cfg.eval, _convert_="all")
    results = evaluation(
        module.model.to(module.device), datamodule.load(), horizon_ms=int(cfg.eval_horizon_ms)
    )
    results.provenance = made
    results.row = module.hparams.row
    results.trained_on = datamodule.trained_on
    results.seed = int(cfg.seed)
    results.step = step
    results.checkpoint = checkpoint
    results.config = OmegaConf.to_container(cfg, resolve=True)
    return results


def record_folder(cfg: DictConfig, results: Results) -> Path | None:
    """Where ``record=DIR`` keeps this job's results: ``DIR/<job name>``, the name a sweep
    gives the job's folder, or for a single run the name the campaign gives the same job
    (``residual_sup_ma/10k_bf16/seed1``; a baseline: its row)."""
    if not cfg.get("record"):
        return None
    first = started_as(cfg)  # a resumed run is recorded as the run it continues
    subdir = sweep_subdir()
    if subdir is not None:
        name = subdir
    elif first is not None and first.sweep_job is not None:
        name = first.sweep_job
    else:
        trained_on = results.trained_on or "all"
        experiment = first.experiment if first else choice("experiment")
        step = results.trained_steps  # not an S11-chosen checkpoint's earlier step
        name = Job(
            experiment or "run",
            trained_on if isinstance(trained_on, str) and trained_on != "all" else None,
            int(cfg.seed) if step else None,  # baselines have no seed
            step,
            (results.provenance or {}).get("precision"),
        ).name
    return Path(to_absolute_path(str(cfg.record))) / name


def _keep_earlier_results(run_dir: Path) -> None:
    """``results.json``/``.csv`` of a run continued past its end, renamed after their step
    (``results-step10000.json``), so that the continued run's own do not replace them."""
    step = json.loads((run_dir / "results.json").read_text()).get("step")
    for name in ("results.json", "results.csv"):
        if (run_dir / name).exists():
            (run_dir / name).rename(run_dir / name.replace("results", f"results-step{step}"))


def run_and_record(cfg: DictConfig) -> None:
    """``python -m motionlab.train``: train and score the run ``cfg`` describes (a run
    folder that has finished is left as it is), then write its results, those of the
    other checkpoint rules, and, with ``record=DIR``, the same files and the run's
    ``validation.csv`` and ``selection.csv`` into the record."""
    resuming = bool(cfg.ckpt_path)
    cfg = resumed(cfg)
    run_dir = Path(str(cfg.paths.run_dir))
    finished = run_dir / "results.json"
    if finished.exists() and not resuming:  # a sweep run again into its folder
        print(f"{run_dir}: finished (its results.json is there), nothing to do")
        return
    if finished.exists():  # continued past its end: the earlier results are kept beside
        _keep_earlier_results(run_dir)
    quiet_lightning()
    results, other_rules = train_and_select(cfg)
    if not results:  # a data-parallel run's other processes
        return
    print_and_write(results, cfg.paths.run_dir)
    for rule, scored in other_rules.items():
        print_and_write(scored, run_dir / SELECTION_FOLDER / rule, quiet=True)
    curves = run_dir / VALIDATION_FILE if (run_dir / VALIDATION_FILE).is_file() else None
    record = record_folder(cfg, results)
    if record is not None:
        print_and_write(results, record, quiet=True)
        for rule, scored in other_rules.items():
            print_and_write(scored, record / SELECTION_FOLDER / rule, quiet=True)
        for kept in (curves, run_dir / SCORES_FILE if other_rules else None):
            if kept is not None:
                shutil.copyfile(kept, record / kept.name)
