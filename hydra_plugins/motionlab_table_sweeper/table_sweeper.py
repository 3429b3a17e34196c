"""A Hydra sweeper for the paper's tables: rows x (actions, for single-action rows) x seeds.

Hydra's basic sweeper can only take Cartesian products, which would train every
multi-action row once per action. This sweeper builds the table's job list instead and
then behaves exactly like the basic sweeper (same launchers, same sweep folders, and any
command-line sweep such as ``optim.lr=0.005,0.05`` multiplies the table's jobs).
"""

import logging
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from hydra._internal.core_plugins.basic_sweeper import BasicSweeper
from hydra.core.config_store import ConfigStore
from hydra.core.override_parser.types import Override
from hydra.errors import HydraException

from motionlab.training.jobs import job_name, safe_part

log = logging.getLogger(__name__)


@dataclass
class TableSweeperConf:
    _target_: str = "hydra_plugins.motionlab_table_sweeper.table_sweeper.TableSweeper"
    max_batch_size: int | None = None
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


class TableSweeper(BasicSweeper):
    """The basic sweeper, with the table's jobs as the first factor of the product."""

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
        super().__init__(max_batch_size=max_batch_size, params=params)
        self.limit = limit
        skipped = set(skip_rows or [])
        self.jobs = table_jobs(
            {row: actions for row, actions in (rows or {}).items() if row not in skipped},
            seeds,
            list(unseeded or []),
            None if only_actions is None else list(only_actions),
        )

    def split_arguments(  # type: ignore[override]
        self, overrides: list[Override], max_batch_size: int | None
    ) -> list[list[list[str]]]:
        """Table jobs x the command line's own product, in batches."""
        [others] = BasicSweeper.split_arguments(overrides, None)
        varying = _varying_keys(others)
        combined = [
            _with_varying_in_name(job, [o for o in rest if o.split("=", 1)[0] in varying]) + rest
            for job in self.jobs
            for rest in others
        ]
        if not combined:
            raise HydraException("the table has no jobs: check hydra.sweeper.rows/only_actions")
        combined = self._unrecorded(combined)[: self.limit]
        if not combined:
            return []
        size = len(combined) if max_batch_size in (None, -1) else max_batch_size
        return [combined[i : i + size] for i in range(0, len(combined), size)]

    def _unrecorded(self, jobs: list[list[str]]) -> list[list[str]]:
        """With ``record=DIR``, the jobs whose results are not yet in ``DIR/<job name>``:
        re-running a record's sweep (on any machine) runs only what it still lacks."""
        record = self.config.get("record") if self.config is not None else None
        if not record:
            return jobs
        todo = [job for job in jobs if not (Path(record) / _subdir(job) / "results.json").exists()]
        if len(todo) < len(jobs):
            log.info(
                "record %s: %d of %d jobs already recorded",
                record,
                len(jobs) - len(todo),
                len(jobs),
            )
        return todo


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
    return [*rest, _subdir_override(f"{_subdir([subdir])}/{safe_part(','.join(varying))}")]


def _subdir_override(name: str) -> str:
    return f"hydra.sweep.subdir='{name}'"  # quoted: a name may hold "=" and ","


def _subdir(job: list[str]) -> str:
    return next(o.split("=", 1)[1].strip("'") for o in job if o.startswith("hydra.sweep.subdir="))
