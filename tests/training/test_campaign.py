"""The campaign's plan: job names, states on this machine, precision groups, the order
and the dry run's table, on folders made here (no training)."""

from __future__ import annotations

import multiprocessing
from pathlib import Path

import torch

from motionlab.training.campaign import (
    Job,
    JobState,
    Speeds,
    cheapest_first,
    describe,
    in_precision_held,
    job_lock,
    job_states,
    plan_jobs,
    speed_from_segments,
)

PLAN = [
    {"rows": ["zero_velocity"]},
    {"rows": ["residual_sa"], "actions": ["walking", "discussion"]},
    {"rows": ["residual_sup_ma", "residual_unsup_ma"], "seeds": [0, 1, 2]},
    {"rows": ["residual_sup_ma"], "steps": 100_000},
]


def test_the_plan_names_each_job_after_its_row_action_budget_precision_and_seed() -> None:
    jobs = plan_jobs(PLAN, "bf16-mixed", unseeded=["zero_velocity"], only_actions=["walking"])
    assert [j.name for j in jobs] == [
        "zero_velocity",
        "residual_sa/walking/10k_bf16/seed0",
        *(f"residual_sup_ma/10k_bf16/seed{s}" for s in range(3)),
        *(f"residual_unsup_ma/10k_bf16/seed{s}" for s in range(3)),
        "residual_sup_ma/100k_bf16/seed0",
    ]
    overrides = jobs[-1].overrides()
    assert overrides == [
        "experiment=residual_sup_ma",
        "seed=0",
        "trainer.max_steps=100000",
        "hydra.sweep.subdir='residual_sup_ma/100k_bf16/seed0'",
    ]


def fake_result(record: Path, name: str) -> None:
    (record / name).mkdir(parents=True)
    (record / name / "results.json").write_text("{}")


def fake_checkpoint(run_root: Path, name: str, step: int, segments: list | None = None) -> None:
    folder = run_root / name / "checkpoints"
    folder.mkdir(parents=True)
    state = {"global_step": step, "motionlab_segments": segments or []}
    torch.save(state, folder / "last.ckpt")


def test_a_group_held_whole_in_another_precision_is_not_run_again(tmp_path: Path) -> None:
    """On an fp32 machine: sup. (MA) has all three seeds in bf16, so its jobs are the bf16
    ones (done); unsup. (MA) has only seed 0 in bf16, so its three are run in fp32."""
    record = tmp_path / "record"
    for seed in range(3):
        fake_result(record, f"residual_sup_ma/10k_bf16/seed{seed}")
    fake_result(record, "residual_unsup_ma/10k_bf16/seed0")
    jobs = in_precision_held(plan_jobs(PLAN[2:3], "32-true"), record)
    assert [j.name for j in jobs] == [
        *(f"residual_sup_ma/10k_bf16/seed{s}" for s in range(3)),
        *(f"residual_unsup_ma/10k_fp32/seed{s}" for s in range(3)),
    ]
    states = job_states(jobs, record, tmp_path / "runs")
    assert [s.state for s in states] == ["done"] * 3 + ["missing"] * 3


def test_states_read_the_record_and_the_run_root(tmp_path: Path) -> None:
    record, runs = tmp_path / "record", tmp_path / "runs"
    jobs = plan_jobs(PLAN[2:3], "bf16-mixed")[:3]
    fake_result(record, jobs[0].name)
    fake_checkpoint(runs, jobs[1].name, 2392)
    fake_checkpoint(runs, jobs[0].name, 10_000)  # finished: the record decides
    states = job_states(jobs, record, runs)
    assert [(s.state, s.step, s.steps_left) for s in states] == [
        ("done", 10_000, 0),
        ("partial", 2392, 7608),
        ("missing", 0, 10_000),
    ]


def _hold(run: str, ready, release) -> None:
    with job_lock(Path(run)) as mine:
        assert mine
        ready.set()
        release.wait(30)


def test_a_job_held_by_another_process_is_running_and_cannot_be_taken(tmp_path: Path) -> None:
    job = plan_jobs(PLAN[2:3], "bf16-mixed")[0]
    runs = tmp_path / "runs"
    context = multiprocessing.get_context("spawn")
    ready, release = context.Event(), context.Event()
    holder = context.Process(target=_hold, args=(str(runs / job.name), ready, release))
    holder.start()
    try:
        assert ready.wait(60)
        [state] = job_states([job], tmp_path / "record", runs)
        assert state.state == "running"
        with job_lock(runs / job.name) as mine:
            assert not mine
    finally:
        release.set()
        holder.join(60)
    with job_lock(runs / job.name) as mine:
        assert mine  # released with its holder


def test_speed_comes_from_the_latest_segments_of_this_device_and_precision() -> None:
    here = "cpu: AMD EPYC (x86_64), 1 threads"
    segments = [
        {
            "device": here,
            "precision": "bf16-mixed",
            "steps_from": 0,
            "steps_to": 1000,
            "wall_s": 220,
        },
        {
            "device": here,
            "precision": "32-true",
            "steps_from": 1000,
            "steps_to": 2000,
            "wall_s": 340,
        },
        {
            "device": "cpu: Intel Xeon (x86_64), 2 threads",
            "precision": "bf16-mixed",
            "steps_from": 2000,
            "steps_to": 3000,
            "wall_s": 80,
        },
        {"steps_from": 3000, "steps_to": 4000, "recorded": False},
        {
            "device": here,
            "precision": "bf16-mixed",
            "steps_from": 4000,
            "steps_to": 5000,
            "wall_s": 260,
        },
    ]
    assert speed_from_segments(segments, here, "bf16-mixed") == 260 / 1000  # the latest
    assert speed_from_segments(segments, here, "32-true") == 0.34
    assert speed_from_segments(segments, "cuda: H100", "bf16-mixed") is None
    # a latest segment shorter than RECENT_STEPS reaches back to the one before it
    short = {**segments[-1], "steps_from": 5000, "steps_to": 5400, "wall_s": 60}
    assert speed_from_segments([*segments, short], here, "bf16-mixed") == (260 + 60) / 1400


def test_a_running_job_goes_on_at_its_own_speed_and_a_partial_one_at_this_process() -> None:
    """The dry run (2 threads) sees a job another process trains on 1 thread: its time left
    is at that process's speed; a partial job resumes here, at the row's speed here."""
    one = "cpu: AMD EPYC (x86_64), 1 thread"
    job = plan_jobs(PLAN[3:], "32-true")[0]
    segment = {"device": one, "precision": "32-true", "steps_from": 0, "steps_to": 2000}
    running = JobState(job, "running", 2000, segments=[{**segment, "wall_s": 660}])
    partial = JobState(job, "partial", 2000, segments=[{**segment, "wall_s": 660}])
    speeds = Speeds("cpu: AMD EPYC (x86_64), 2 threads")
    speeds.known[(job.row, "32-true")] = (0.2, "measured now")
    speeds.apply([running, partial])
    assert running.seconds_per_step == 0.33 and running.speed_source.endswith("(running)")
    assert partial.seconds_per_step == 0.2 and partial.speed_source == "measured now"


def test_cheapest_first_and_the_dry_runs_table() -> None:
    def state(name: str, kind: str, step: int, speed: float | None, steps: int = 10_000):
        row, _, seed = name.partition("/")
        job = Job(row, None, int(seed), steps, "bf16-mixed")
        return JobState(job, kind, step, seconds_per_step=speed, speed_source="test")

    states = [
        state("simlpe/0", "missing", 0, 2.0, 40_000),
        state("residual_sup_ma/1", "partial", 5000, 0.2),
        state("residual_sup_ma/2", "missing", 0, 0.2),
        state("zero_noise_sa/0", "missing", 0, None, 100_000),
        state("untied_ma/0", "done", 10_000, None),
    ]
    order = [s.job.name for s in cheapest_first(states)]
    assert order == [
        "residual_sup_ma/10k_bf16/seed1",  # 1000 s left
        "residual_sup_ma/10k_bf16/seed2",  # 2000 s
        "simlpe/40k_bf16/seed0",  # 80,000 s
        "zero_noise_sa/100k_bf16/seed0",  # speed unknown: last
    ]
    table = describe(states, "cpu: test").splitlines()
    assert "partial at step 5000" in next(line for line in table if "sup_ma/10k_bf16/seed1" in line)
    assert table[-1] == (
        "time left on this machine, one job at a time: 23h03m (+ 1 job of unknown speed)"
    )  # 1000 + 2000 + 80,000 s = 1383 min
