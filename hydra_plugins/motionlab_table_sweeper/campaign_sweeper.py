"""A Hydra sweeper that completes the record: the plan's jobs that are missing on this
machine, cheapest first, each resumed from its last checkpoint in the run root.

``python -m motionlab.train +table=campaign`` runs it; ``hydra.sweeper.dry_run=true``
lists every job with its state, seconds per step on this machine and the time left, and
changes nothing. What a job is and how its state is read: :mod:`motionlab.training.campaign`.

After each job the plan is read again, so two campaign processes on one machine (one per
core, say) share the work: each takes the cheapest job nobody holds, under a lock in the
job's run folder. Written on Hydra's public plugin API, as the table sweeper.
"""

import logging
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from hydra.core.config_store import ConfigStore
from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.core.plugins import Plugins
from hydra.core.utils import JobReturn
from hydra.errors import HydraException
from hydra.plugins.launcher import Launcher
from hydra.plugins.sweeper import Sweeper
from hydra.types import HydraContext, TaskFunction
from hydra.utils import to_absolute_path
from omegaconf import DictConfig, OmegaConf

from hydra_plugins.motionlab_table_sweeper.table_sweeper import save_sweep_config
from motionlab.training import campaign
from motionlab.training.precision import hardware, resolve
from motionlab.training.provenance import describe_device

log = logging.getLogger(__name__)


@dataclass
class CampaignSweeperConf:
    _target_: str = "hydra_plugins.motionlab_table_sweeper.campaign_sweeper.CampaignSweeper"
    #: the record's jobs: entries of rows (required), actions, seeds, steps
    plan: list[Any] = field(default_factory=list)
    #: rows with nothing to train (one job each, no seed)
    unseeded: list[str] = field(
        default_factory=lambda: ["zero_velocity", "running_average_2", "running_average_4"]
    )
    #: restrict single-action rows to these actions (those with test recordings)
    only_actions: list[str] | None = None
    #: list the plan and its time left, run nothing
    dry_run: bool = False
    #: run at most this many jobs, then stop; null: all
    limit: int | None = None
    #: training steps timed for a job that has never run on this machine (0: none; such
    #: jobs then go after those of known speed, fewest steps first)
    measure_steps: int = 5


ConfigStore.instance().store(group="hydra/sweeper", name="campaign", node=CampaignSweeperConf)


class CampaignSweeper(Sweeper):
    """Runs the plan's jobs left on this machine one at a time, cheapest first."""

    def __init__(
        self,
        plan: list[Any] | None = None,
        unseeded: list[str] | None = None,
        only_actions: list[str] | None = None,
        dry_run: bool = False,
        limit: int | None = None,
        measure_steps: int = 5,
    ) -> None:
        super().__init__()
        self.plan = [OmegaConf.to_container(e) if OmegaConf.is_config(e) else e for e in plan or []]
        self.unseeded = list(unseeded or [])
        self.only_actions = None if only_actions is None else list(only_actions)
        self.dry_run, self.limit, self.measure_steps = dry_run, limit, measure_steps
        self.hydra_context: HydraContext | None = None
        self.config: DictConfig | None = None
        self.launcher: Launcher | None = None
        #: speeds learnt or measured, kept while this process plans (measured once)
        self.speeds = campaign.Speeds(describe_device("cpu"))

    def setup(
        self, *, hydra_context: HydraContext, task_function: TaskFunction, config: DictConfig
    ) -> None:
        self.hydra_context, self.config = hydra_context, config
        self.launcher = Plugins.instance().instantiate_launcher(
            hydra_context=hydra_context, task_function=task_function, config=config
        )

    # -- the plan on this machine -------------------------------------------------------

    @property
    def record(self) -> Path:
        assert self.config is not None
        if not self.config.get("record"):
            raise HydraException("the campaign needs record=DIR, the record it completes")
        return Path(to_absolute_path(str(self.config.record)))

    @property
    def run_root(self) -> Path:
        assert self.config is not None
        return Path(to_absolute_path(str(self.config.hydra.sweep.dir)))

    def jobs(self) -> list[campaign.Job]:
        """The plan's jobs in this machine's precision (or the one a group is held in)."""
        assert self.config is not None
        machine = hardware(str(self.config.trainer.accelerator))
        precision, reason = resolve(str(self.config.trainer.precision), machine)
        log.info("campaign: %s", reason)
        try:
            jobs = campaign.plan_jobs(self.plan, precision, self.unseeded, self.only_actions)
        except ValueError as error:
            raise HydraException(str(error)) from None
        if not jobs:
            raise HydraException("the campaign's plan has no jobs: check hydra.sweeper.plan")
        return campaign.in_precision_held(jobs, self.record)

    def states(self, jobs: list[campaign.Job], arguments: list[str]) -> list[campaign.JobState]:
        """Each job's state and, for those left, its seconds per step on this machine."""
        states = campaign.job_states(jobs, self.record, self.run_root)
        speeds = self.speeds
        for state in states:
            if state.segments:  # a partial or running job's own checkpoint
                speed = (state.job.row, str(state.job.precision), state.segments)
                speeds.learn(*speed, "its own segments")
        for state in states:
            made = self.record / state.job.name / "results.json"
            if state.state == "done" and made.is_file():
                segments = _segments_of(made)
                speeds.learn(state.job.row, str(state.job.precision), segments, "a finished run")
        for state in states:
            if state.state in ("done", "running"):
                continue
            if state.job.seed is None:
                state.seconds_per_step, state.speed_source = 0.0, "nothing to train"
            elif self.measure_steps > 0 and (state.job.row, str(state.job.precision)) not in (
                speeds.known
            ):
                self._measure(state, arguments, speeds)
        speeds.apply(states)
        return states

    def _measure(
        self, state: campaign.JobState, arguments: list[str], speeds: campaign.Speeds
    ) -> None:
        """Times a few steps of the job here; every job of its row and precision shares it."""
        from motionlab.training.speed import seconds_per_step

        assert self.hydra_context is not None and self.config is not None
        overrides = [o for o in state.job.overrides() if not o.startswith("hydra.")]
        cfg = self.hydra_context.config_loader.load_sweep_config(
            self.config, [*overrides, *arguments]
        )
        measured = seconds_per_step(cfg, str(state.job.precision), steps=self.measure_steps)
        busy = os.getloadavg()[0] if hasattr(os, "getloadavg") else 0.0
        source = "measured now" + (f" (load {busy:.1f}: slower)" if busy >= 1.0 else "")
        speeds.known[(state.job.row, str(state.job.precision))] = (measured, source)

    # -- running it -------------------------------------------------------------------

    def sweep(self, arguments: list[str]) -> list[Sequence[JobReturn]]:
        assert self.config is not None and self.launcher is not None
        parsed = OverridesParser.create().parse_overrides(list(arguments))
        if any(o.is_sweep_override() for o in parsed):
            raise HydraException(
                "the campaign runs its plan's jobs: give single values, not sweeps "
                f"({' '.join(arguments)})"
            )
        jobs = self.jobs()
        if self.dry_run:
            print(campaign.describe(self.states(jobs, arguments), describe_device("cpu")))
            return []
        save_sweep_config(self.config)
        returns: list[Sequence[JobReturn]] = []
        while self.limit is None or len(returns) < self.limit:
            left = campaign.cheapest_first(self.states(jobs, arguments))
            if not left:
                log.info("campaign: every job of the plan is done or running elsewhere")
                break
            ran = self._run_first_free(left, arguments, len(returns))
            if ran is None:
                break
            returns.append(ran)
        return returns

    def _run_first_free(
        self, left: list[campaign.JobState], arguments: list[str], index: int
    ) -> Sequence[JobReturn] | None:
        """The first job of ``left`` no other process holds, run under its lock."""
        assert self.launcher is not None
        for state in left:
            with campaign.job_lock(self.run_root / state.job.name) as mine:
                if not mine:
                    continue
                eta = state.seconds_left
                log.info(
                    "campaign: %s (%s%s)",
                    state.job.name,
                    f"from step {state.step}" if state.step else "from the start",
                    "" if eta is None else f", about {campaign.hours(eta)}",
                )
                batch = [[*state.job.overrides(), *arguments]]
                self.validate_batch_is_legal(batch)
                results = self.launcher.launch(batch, initial_job_idx=index)
                for result in results:
                    _ = result.return_value  # raises if the job failed
                return results
        return None


def _segments_of(results_file: Path) -> list[dict[str, Any]]:
    import json

    made = json.loads(results_file.read_text()).get("provenance") or {}
    return list(made.get("segments") or [])
