"""A Hydra sweeper for the paper's tables: rows x (actions, for single-action rows) x seeds.

Hydra's basic sweeper can only take Cartesian products, which would train every
multi-action row once per action. This sweeper builds the table's job list instead and
then behaves like the basic sweeper (same launchers, same sweep folders and multirun.yaml,
and any command-line sweep such as ``optim.lr=0.005,0.05`` multiplies the table's jobs).

It is written on Hydra's public plugin API only (:class:`hydra.plugins.sweeper.Sweeper`,
the override parser, the launcher plugins) so that it keeps working across Hydra releases
rather than depending on the basic sweeper's private implementation.
"""

import itertools
import logging
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from hydra.core.config_store import ConfigStore
from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.core.override_parser.types import Override
from hydra.core.plugins import Plugins
from hydra.core.utils import JobReturn
from hydra.errors import HydraException
from hydra.plugins.launcher import Launcher
from hydra.plugins.sweeper import Sweeper
from hydra.types import HydraContext, TaskFunction
from omegaconf import DictConfig, OmegaConf

from motionlab.training.jobs import job_name, safe_part

log = logging.getLogger(__name__)


@dataclass
class TableSweeperConf:
    _target_: str = "hydra_plugins.motionlab_table_sweeper.table_sweeper.TableSweeper"
    #: launch at most this many jobs at a time (null or -1: all in one batch)
    max_batch_size: int | None = None
    #: overrides applied before the command line's (as the basic sweeper's ``params``)
    params: dict[str, str] | None = None
    #: experiment preset -> actions to train one model each on; null: one job for all actions
    rows: dict[str, Any] = field(default_factory=dict)
    #: how many seeds (0, 1, ...) each trained row is run with
    seeds: int = 1
    #: rows that are deterministic (nothing trained): run once, whatever ``seeds`` says
    unseeded: list[str] = field(
        default_factory=lambda: ["zero_velocity", "running_average_2", "running_average_4"]
    )
    #: restrict single-action rows to these actions (e.g. [walking] for a quick check)
    only_actions: list[str] | None = None
    #: launch at most this many jobs (after skipping recorded ones); null: all
    limit: int | None = None
    #: rows of the table to leave out
    skip_rows: list[str] = field(default_factory=list)


ConfigStore.instance().store(group="hydra/sweeper", name="table", node=TableSweeperConf)


def table_jobs(
    rows: dict[str, Any], seeds: int, unseeded: list[str], only_actions: list[str] | None
) -> list[list[str]]:
    """The override list of every job of the table, rows in the order given; each job's
    folder is named after its cell (``residual_sa/walking/seed0``), see
    :func:`motionlab.training.jobs.job_name`."""
    if seeds < 1:
        raise HydraException(f"hydra.sweeper.seeds must be at least 1, got {seeds}")
    jobs = []
    for row, actions in rows.items():
        per_action = (
            [None]
            if actions is None
            else [a for a in actions if only_actions is None or a in only_actions]
        )
        for action in per_action:
            for seed in range(1 if row in unseeded else seeds):
                job = [f"experiment={row}"]
                if action is not None:
                    job.append(f"data.action={action}")
                if row not in unseeded:
                    job.append(f"seed={seed}")
                name = job_name(row, action, None if row in unseeded else seed)
                jobs.append([*job, _subdir_override(name)])
    return jobs


def command_line_products(overrides: Sequence[Override]) -> list[list[str]]:
    """The Cartesian product of the command line's overrides, as the basic sweeper makes
    it: a key given twice keeps its first place and its last value, and only discrete
    sweeps (``a=1,2``, ``range``, ``choice``, globs) are taken, since a table has no
    search space to sample an interval from."""
    choices: dict[str, list[str]] = {}
    for override in overrides:
        key = override.get_key_element()
        if not override.is_sweep_override():
            choices[key] = [f"{key}={override.get_value_element_as_str()}"]
        elif override.is_discrete_sweep():
            choices[key] = [f"{key}={value}" for value in override.sweep_string_iterator()]
        else:
            assert override.value_type is not None
            raise HydraException(
                f"{TableSweeper.__name__} does not support sweep type : {override.value_type.name}"
            )
    return [list(job) for job in itertools.product(*choices.values())]


def combine(jobs: list[list[str]], products: list[list[str]]) -> list[list[str]]:
    """Every table job with every command-line combination, table jobs first; where the
    command line sweeps a key over several values, the job's folder name carries the
    values, so ``optim.lr=0.005,0.05`` gives ``residual_sa/walking/seed0/optim.lr=0.005``
    and its twin rather than two jobs writing one folder."""
    varying = _varying_keys(products)
    return [
        _with_varying_in_name(job, [o for o in rest if o.split("=", 1)[0] in varying]) + rest
        for job in jobs
        for rest in products
    ]


def in_batches(jobs: list[list[str]], max_batch_size: int | None) -> list[list[list[str]]]:
    """``jobs`` in consecutive batches of ``max_batch_size`` (null or -1: one batch)."""
    if max_batch_size is not None and max_batch_size != -1 and max_batch_size < 1:
        raise HydraException(
            f"hydra.sweeper.max_batch_size must be at least 1 (or null), got {max_batch_size}"
        )
    if not jobs:
        return []
    size = len(jobs) if max_batch_size in (None, -1) else max_batch_size
    return [jobs[i : i + size] for i in range(0, len(jobs), size)]


def unrecorded(jobs: list[list[str]], record: str | None) -> list[list[str]]:
    """With ``record=DIR``, the jobs whose results are not yet in ``DIR/<job name>``:
    re-running a record's sweep (on any machine) runs only what it still lacks. Says how
    many were skipped, in one line; when none is left, that the table is complete."""
    if not record:
        return jobs
    todo = [job for job in jobs if not (Path(record) / job_subdir(job) / "results.json").exists()]
    if not todo:
        log.info(
            "record %s: all %d jobs already recorded: the table is complete, nothing to launch",
            record,
            len(jobs),
        )
    elif len(todo) < len(jobs):
        log.info(
            "record %s: %d of %d jobs already recorded", record, len(jobs) - len(todo), len(jobs)
        )
    return todo


def save_sweep_config(config: DictConfig) -> Path:
    """The sweep's config as ``multirun.yaml`` in the sweep folder, where the basic sweeper
    keeps it: the report and a later re-run of the sweep find it there."""
    sweep_dir = Path(config.hydra.sweep.dir)
    sweep_dir.mkdir(parents=True, exist_ok=True)
    OmegaConf.save(config, sweep_dir / "multirun.yaml")
    return sweep_dir


class TableSweeper(Sweeper):
    """The table's jobs times the command line's own product, launched in batches by the
    configured launcher, without the jobs a ``record=DIR`` already holds."""

    def __init__(
        self,
        max_batch_size: int | None = None,
        params: dict[str, str] | None = None,
        rows: dict[str, Any] | None = None,
        seeds: int = 1,
        unseeded: list[str] | None = None,
        only_actions: list[str] | None = None,
        limit: int | None = None,
        skip_rows: list[str] | None = None,
    ) -> None:
        super().__init__()
        self.max_batch_size = max_batch_size
        self.params = dict(params or {})
        self.limit = limit
        skipped = set(skip_rows or [])
        self.jobs = table_jobs(
            {row: actions for row, actions in (rows or {}).items() if row not in skipped},
            seeds,
            list(unseeded or []),
            None if only_actions is None else list(only_actions),
        )
        self.hydra_context: HydraContext | None = None
        self.config: DictConfig | None = None
        self.launcher: Launcher | None = None

    def setup(
        self, *, hydra_context: HydraContext, task_function: TaskFunction, config: DictConfig
    ) -> None:
        """Keeps the context and config and makes the configured launcher (basic, joblib,
        submitit...), which runs the jobs."""
        self.hydra_context = hydra_context
        self.config = config
        self.launcher = Plugins.instance().instantiate_launcher(
            hydra_context=hydra_context, task_function=task_function, config=config
        )

    def sweep(self, arguments: list[str]) -> list[Sequence[JobReturn]]:
        """Launches the table's jobs, batch by batch; returns each batch's job returns
        (nothing when every job is already recorded)."""
        assert self.config is not None and self.launcher is not None
        batches = self.job_batches(arguments)
        save_sweep_config(self.config)
        returns: list[Sequence[JobReturn]] = []
        launched = 0
        for batch in batches:
            # compose every job here first: a typo fails now, not on a cluster node later
            self.validate_batch_is_legal(batch)
            results = self.launcher.launch(batch, initial_job_idx=launched)
            for result in results:
                _ = result.return_value  # raises if the job failed, as the basic sweeper does
            launched += len(batch)
            returns.append(results)
        return returns

    def job_batches(self, arguments: list[str]) -> list[list[list[str]]]:
        """The jobs to launch, in batches: table x command line, less the recorded ones,
        at most ``limit`` of them."""
        jobs = combine(self.jobs, command_line_products(self._parse(arguments)))
        if not jobs:
            raise HydraException("the table has no jobs: check hydra.sweeper.rows/only_actions")
        record = self.config.get("record") if self.config is not None else None
        return in_batches(unrecorded(jobs, record)[: self.limit], self.max_batch_size)

    def _parse(self, arguments: list[str]) -> list[Override]:
        """``params`` and then the command line, parsed as Hydra parses overrides (with the
        config loader, so config-group sweeps such as ``glob(*)`` expand)."""
        loader = self.hydra_context.config_loader if self.hydra_context is not None else None
        parser = OverridesParser.create(config_loader=loader)
        return parser.parse_overrides([*(f"{k}={v}" for k, v in self.params.items()), *arguments])


def _varying_keys(products: list[list[str]]) -> set[str]:
    """Keys of the command line's own sweep that take more than one value."""
    values: dict[str, set[str]] = {}
    for overrides in products:
        for override in overrides:
            key, _, value = override.partition("=")
            values.setdefault(key, set()).add(value)
    return {key for key, seen in values.items() if len(seen) > 1}


def _with_varying_in_name(job: list[str], varying: list[str]) -> list[str]:
    """A job whose folder name also carries the command-line overrides that vary."""
    if not varying:
        return job
    *rest, subdir = job
    return [*rest, _subdir_override(f"{job_subdir([subdir])}/{safe_part(','.join(varying))}")]


def _subdir_override(name: str) -> str:
    return f"hydra.sweep.subdir='{name}'"  # quoted: a name may hold "=" and ","


def job_subdir(job: list[str]) -> str:
    """The job's folder name (its job name), from its ``hydra.sweep.subdir`` override."""
    return next(o.split("=", 1)[1].strip("'") for o in job if o.startswith("hydra.sweep.subdir="))
