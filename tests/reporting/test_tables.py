"""Paper-row presets, table sweeps, and the report against the published numbers."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest
from conftest import TINY_SWEEP
from hydra import compose, initialize_config_dir

from hydra_plugins.motionlab_table_sweeper.table_sweeper import table_jobs
from motionlab.config.training_run import train
from motionlab.reference import PAPER_MS, published, table_layout
from motionlab.reporting.markdown import markdown_table
from motionlab.reporting.paper import write_report

CONF = Path(__file__).resolve().parents[2] / "conf"
PRESETS = sorted(p.stem for p in (CONF / "experiment").glob("*.yaml"))
#: Presets of later work: no paper row (siMLPe's runs in tests/reporting/test_field3d.py).
LATER_WORK = {"simlpe", "stsgcn"}
PAPER_PRESETS = [p for p in PRESETS if p not in LATER_WORK]


def compose_train(*overrides: str, hydra: bool = False):
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return compose("train", overrides=list(overrides), return_hydra_config=hydra)


def test_every_paper_row_has_a_preset() -> None:
    rows = {compose_train(f"experiment={p}").row for p in PAPER_PRESETS}
    assert rows == set(table_layout()["Table 1"][0])
    assert all(compose_train(f"experiment={p}").row is None for p in LATER_WORK)


@pytest.mark.parametrize(
    ("preset", "expected"),
    [
        ("zero_noise_sa", dict(residual=False, decoding="supervised", horizon=1000, lr=0.05)),
        ("sampling_based_sa", dict(residual=False, decoding="sampling", horizon=1000, lr=0.05)),
        ("residual_sa", dict(residual=True, decoding="sampling", horizon=400, lr=0.05)),
        ("residual_unsup_ma", dict(residual=True, one_hot=False, horizon=400, lr=0.005)),
        ("residual_sup_ma", dict(residual=True, one_hot=True, tied=True, lr=0.005)),
        ("untied_ma", dict(residual=True, one_hot=True, tied=False, lr=0.005)),
    ],
)
def test_presets_set_what_the_paper_sets(preset: str, expected: dict) -> None:
    cfg = compose_train(f"experiment={preset}")
    seen = dict(
        residual=cfg.model.residual,
        decoding=cfg.model.decoding,
        tied=cfg.model.tied,
        horizon=cfg.data.horizon_ms,
        lr=cfg.optim.lr,
        one_hot=cfg.data.one_hot,
    )
    assert {k: seen[k] for k in expected} == expected
    single = preset.endswith("_sa")
    assert (cfg.data.actions == cfg.data.action) if single else cfg.data.actions == "all"


@pytest.mark.parametrize("preset", PAPER_PRESETS)
def test_every_preset_runs_a_few_steps(tmp_path: Path, preset: str) -> None:
    overrides = [
        f"experiment={preset}",
        "data.synthetic=true",
        f"paths.run_dir={tmp_path}",
        "trainer.max_steps=2",
        "trainer.enable_progress_bar=false",
    ]
    if preset == "srnn":
        overrides += ["model.fc_size=16", "model.edge_lstm_size=16", "model.node_lstm_size=16"]
    elif "running_average" not in preset and "zero_velocity" not in preset:
        overrides.append("model.hidden_size=16")
    results = train(compose_train(*overrides))
    # on synthetic data: the preset's row, marked so that it is never set beside the paper
    assert results.row == compose_train(f"experiment={preset}").row + " (synthetic data)"
    assert results.first.actions_of("euler")


@pytest.mark.parametrize(("table", "jobs"), [("table1", 30), ("table2", 15), ("all", 41)])
def test_sweeps_expand_to_the_tables_jobs(table: str, jobs: int) -> None:
    sweeper = compose_train(f"+table={table}", hydra=True).hydra.sweeper
    assert sweeper._target_.endswith("TableSweeper")
    assert len(table_jobs(sweeper.rows, 1, list(sweeper.unseeded), None)) == jobs


def test_seeds_multiply_trained_rows_only() -> None:
    sweeper = compose_train("+table=table1", hydra=True).hydra.sweeper
    jobs = table_jobs(sweeper.rows, 3, list(sweeper.unseeded), None)
    assert len(jobs) == 3 + 3 * (6 * 4 + 3)
    assert ["experiment=zero_velocity", "hydra.sweep.subdir='zero_velocity'"] in jobs
    assert [
        "experiment=residual_sa",
        "data.action=eating",
        "seed=2",
        "hydra.sweep.subdir='residual_sa/eating/seed2'",
    ] in jobs
    walking = table_jobs(sweeper.rows, 1, list(sweeper.unseeded), ["walking"])
    assert len(walking) == 6 + 3 + 3


def report_of(folder: Path, *runs: dict) -> str:
    """report.md as ``python -m motionlab.report folder`` writes it of ``runs`` (each a
    results file's content)."""
    for k, run in enumerate(runs):
        (folder / str(k)).mkdir(parents=True)
        (folder / str(k) / "results.json").write_text(json.dumps(run))
    write_report(folder)
    return (folder / "report.md").read_text()


def section(report: str, heading: str) -> list[str]:
    """The lines of the report's section whose heading begins with ``heading``."""
    return report.split(f"\n## {heading}", 1)[1].split("\n## ", 1)[0].splitlines()[1:]


def fake_results(folder: Path, row: str, trained_on: str, values: dict[str, float], seed=0):
    folder.mkdir(parents=True)
    results = {
        "model": "m",
        "row": row,
        "trained_on": trained_on,
        "seed": seed,
        "ms": list(PAPER_MS),
        "actions": {
            a: {str(m): v + 0.01 * i for i, m in enumerate(PAPER_MS)} for a, v in values.items()
        },
        "per_frame": {a: [v] * 10 for a, v in values.items()},
    }
    (folder / "results.json").write_text(json.dumps(results))


def test_report_tables_missing_cells_and_seeds(tmp_path: Path) -> None:
    fake_results(tmp_path / "0", "Residual sup. (MA)", "all", {"walking": 0.30, "eating": 0.20})
    fake_results(
        tmp_path / "1", "Residual sup. (MA)", "all", {"walking": 0.40, "eating": 0.20}, seed=1
    )
    fake_results(tmp_path / "2", "Residual (SA)", "walking", {"walking": 0.50})
    fake_results(tmp_path / "3", "Residual (SA)", "eating", {"eating": 0.60, "walking": 9.0})
    fake_results(tmp_path / "4", "my study", "walking", {"walking": 0.45})
    write_report(tmp_path)  # what python -m motionlab.report writes: report.md and .csv
    markdown = (tmp_path / "report.md").read_text()
    # walking's two seeds: mean 0.35 + 0.01 per horizon, std 0.07; the paper's cells
    # 0.28, 0.49, 0.72, 0.81: the first two far cells are within 2 std, the last two not
    [seeds] = [x for x in markdown.splitlines() if x.startswith("Of the ")]
    within = seeds.split("explain them: ")[1].split(";")[0]
    assert (
        "Table 1 Residual sup. (MA) walking 80 ms, Table 1 Residual sup. (MA) walking 160 ms"
        in within
    )
    assert "walking 320 ms" not in within and "walking 400 ms" not in within
    with (tmp_path / "report.csv").open(newline="") as handle:
        rows = list(csv.reader(handle))
    tables = markdown.split("\n## Cells more than")[0]  # Table 1 and Table 2
    # a row of our own shows in the tables it has numbers for, and only there
    assert "| my study | 0.45 |" in tables.split("## Table 1 — walking")[1].split("##")[0]
    assert "my study" not in tables.split("## Table 1 — eating")[1]  # nor Table 2's
    walking = markdown.split("## Table 1 — walking")[1].split("##")[0]
    paper = published()[("Residual sup. (MA)", "walking")]
    line = next(x for x in walking.splitlines() if x.startswith("| Residual sup. (MA) |"))
    assert "0.35 ± 0.07" in line  # mean and sample std of 0.30 and 0.40
    assert f"{paper[80]:.2f}" in line and f"{0.35 - paper[80]:+.2f}" in line
    sa = next(x for x in walking.splitlines() if x.startswith("| Residual (SA) |"))
    assert "0.50" in sa and "9.00" not in sa  # an eating model does not count for walking
    erd = next(x for x in walking.splitlines() if x.startswith("| ERD |"))
    assert erd.count("—") == 8 and "0.93" in erd  # never run: ours and diff missing
    table = {(r[1], r[2], r[3]): r for r in rows[1:]}
    assert table[("Residual sup. (MA)", "walking", "80")][6] == "2"
    # an average over 2 of the 15 actions sits beside the paper's mean of the same 2
    average = next(
        x
        for x in markdown.split("## Table 2 — average")[1].splitlines()
        if x.startswith("| Residual sup. (MA) (2 of 15 actions) |")
    )
    same_two = (paper[80] + published()[("Residual sup. (MA)", "eating")][80]) / 2
    assert float(table[("Residual sup. (MA)", "average", "80")][7]) == pytest.approx(
        same_two, abs=0.006
    )
    assert f"{(0.35 + 0.20) / 2 - same_two:+.2f}" in average
    assert table[("Untied (MA)", "smoking", "400")][4] == ""
    assert float(table[("Residual (SA)", "eating", "80")][4]) == pytest.approx(0.60)


def test_far_cells_name_the_papers_own_zero_velocity_when_it_is_off_the_same_way(
    tmp_path: Path,
) -> None:
    """A trained cell far from the paper shares its cause with the paper's zero-velocity
    cell for that action and horizon only where that cell is off too, and the same way."""
    paper = published()

    def run(row: str, shift: dict[str, float]) -> dict:
        actions = {
            a: {str(ms): paper[(row, a)][ms] + d for ms in PAPER_MS} for a, d in shift.items()
        }
        fields = {"row": row, "trained_on": "all", "step": 100, "actions": actions}
        return {"model": "m", "ms": list(PAPER_MS), **fields}

    # sitting: the printed zero-velocity is 0.3 above ours; posing: printed exactly
    zero = run("Zero-velocity", {"sitting": -0.3, "posing": 0.0})
    trained = run("Residual sup. (MA)", {"sitting": -0.2, "posing": -0.1})

    def far_cells(folder: str, *runs: dict) -> list[str]:
        return section(report_of(tmp_path / folder, *runs), "Cells more than")

    far = far_cells("near", zero, trained)
    sitting = next(x for x in far if "Residual sup. (MA), sitting" in x)
    assert "own zero-velocity cell is off the same way: 80 ms -0.30" in sitting
    assert "400 ms -0.30" in sitting
    posing = next(x for x in far if "Residual sup. (MA), posing" in x)
    assert "zero-velocity" not in posing
    summary = next(x for x in far if x.startswith("Table 2's trained cells"))
    assert "median 0.10 from the paper's (4 cells); where it is not, 0.20 (4 cells)" in summary
    # off the other way: not the same cause
    far = far_cells("other_way", zero, run("Residual sup. (MA)", {"sitting": 0.2}))
    assert "zero-velocity" not in next(x for x in far if "(MA), sitting" in x)


def test_report_command_writes_files(tmp_path: Path, caplog: pytest.LogCaptureFixture) -> None:
    fake_results(tmp_path / "run", "Zero-velocity", "all", {"walking": 0.39, "smoking": 0.26})
    (tmp_path / "broken").mkdir()
    (tmp_path / "broken" / "results.json").write_text("{broken")
    files = write_report(tmp_path)  # the broken file is skipped with a warning, not fatal
    assert f"skipping {tmp_path / 'broken' / 'results.json'}: not JSON" in caplog.text
    report = (tmp_path / "report.md").read_text()
    assert "1 runs." in report
    assert "| run | Zero-velocity | all | complete | 0 |" in report  # the runs table names the job
    assert [f.name for f in files] == ["report.md", "report.csv", "figure3.png"]
    assert all(f.stat().st_size > 0 for f in files)
    header = next(csv.reader((tmp_path / "report.csv").open()))
    assert header[:4] == ["table", "row", "action", "ms"]


def test_a_table_sweep_runs_and_reports(tmp_path: Path, command, tiny_table) -> None:
    """The real multirun: Hydra launches the sweeper's jobs, the report reads them."""
    done = command(
        "motionlab.train",
        *tiny_table("{residual_sa: [walking, eating], residual_sup_ma: null}"),
        "hydra.sweeper.only_actions=[walking]",
        f"paths.output_dir={tmp_path}",
        *TINY_SWEEP,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    found = sorted(tmp_path.rglob("results.json"))
    assert len(found) == 2
    rows = {json.loads(f.read_text())["row"] for f in found}
    assert rows == {"Residual (SA) (synthetic data)", "Residual sup. (MA) (synthetic data)"}
    [sweep_dir] = {f.parent for f in tmp_path.rglob("multirun.yaml")}
    # job folders named after the table's cells
    assert {str(f.parent.relative_to(sweep_dir)) for f in found} == {
        "residual_sa/walking/seed0",
        "residual_sup_ma/seed0",
    }
    write_report(sweep_dir)
    walking = next(json.loads(f.read_text()) for f in found if "residual_sa" in str(f))["actions"][
        "walking"
    ]
    ours = " | ".join(f"{walking[str(ms)]:.2f}" for ms in PAPER_MS)
    report = (sweep_dir / "report.md").read_text()
    assert f"| Residual (SA) (synthetic data) | {ours} |" in report
    # the paper's own row has no number of ours
    assert "| Residual (SA) | — | — | — | — |" in report


def test_a_record_is_completed_job_by_job(tmp_path: Path, command, tiny_table) -> None:
    """record=DIR keeps each job's results by name; a re-run launches only the jobs the
    record lacks, ``limit`` at a time."""
    record = tmp_path / "record"
    table = tiny_table("{residual_sa: [walking, eating]}")

    def sweep() -> set[str]:
        done = command(
            "motionlab.train",
            *table,
            "hydra.sweeper.limit=1",
            f"record={record}",
            f"hydra.sweep.dir={tmp_path / 'sweep'}",
            *TINY_SWEEP,
        )
        assert done.returncode == 0, done.stderr[-3000:]
        return {str(f.parent.relative_to(record)) for f in record.rglob("results.json")}

    assert sweep() == {"residual_sa/walking/seed0"}
    made = json.loads((record / "residual_sa/walking/seed0/results.json").read_text())["provenance"]
    assert made["job"] == "residual_sa/walking/seed0" and "+table=tiny" in made["sweep_command"]
    assert sweep() == {"residual_sa/walking/seed0", "residual_sa/eating/seed0"}
    launched_before = len(list((tmp_path / "sweep").rglob("results.json")))
    assert sweep() == {"residual_sa/walking/seed0", "residual_sa/eating/seed0"}
    assert len(list((tmp_path / "sweep").rglob("results.json"))) == launched_before == 2


def test_absent_training_recordings_are_counted_for_the_actions_they_belong_to(
    tmp_path: Path,
) -> None:
    """One single-action run lacks two of its recordings, another none: only the first's
    far cells name them."""
    paper = published()

    def run(action: str, missing: list[str]) -> dict:
        values = {str(ms): paper[("Residual (SA)", action)][ms] + 0.3 for ms in PAPER_MS}
        return {
            "model": "m",
            "ms": list(PAPER_MS),
            "row": "Residual (SA)",
            "trained_on": action,
            "step": 100,
            "actions": {action: values},
            "missing_recordings": missing,
        }

    runs = [run("smoking", ["S7/smoking_1.txt", "S9/smoking_2.txt"]), run("eating", [])]
    far = section(report_of(tmp_path, *runs), "Cells more than")
    assert "trained without 2 absent training recordings" in next(x for x in far if "smoking" in x)
    assert "absent" not in next(x for x in far if "Residual (SA), eating" in x)


def test_a_markdown_table_is_a_header_a_rule_and_a_line_per_row() -> None:
    lines = markdown_table(["row", "80 ms"], [["ERD", "0.93"], ["SRNN", "0.81"]])
    assert lines == ["| row | 80 ms |", "|---|---|", "| ERD | 0.93 |", "| SRNN | 0.81 |"]


def test_entries_of_other_budgets_and_precisions_stand_apart(tmp_path: Path) -> None:
    """Seeds of one budget and precision are averaged; a 100k-step run and an fp32 run of
    the same row are entries of their own beside the same paper cells, never averaged in,
    and the opening table and the budget section say what moved."""
    paper = published()[("Residual sup. (MA)", "walking")]
    made = [
        ("a", 0, 10_000, "bf16-mixed", 0.30),
        ("b", 1, 10_000, "bf16-mixed", 0.40),
        ("c", 0, 10_000, "32-true", 0.90),
        ("d", 0, 100_000, "bf16-mixed", paper[80] + 0.01),
    ]
    for name, seed, steps, precision, value in made:
        fake_results(tmp_path / name, "Residual sup. (MA)", "all", {"walking": value}, seed=seed)
        file = tmp_path / name / "results.json"
        data = json.loads(file.read_text())
        data.update(step=steps, checkpoint="final", provenance={"precision": precision})
        if steps == 100_000:  # trained on a partial copy
            data["missing_recordings"] = ["S7/walking_1.txt", "S8/walking_2.txt"]
        file.write_text(json.dumps(data))
    write_report(tmp_path)
    report = (tmp_path / "report.md").read_text()
    walking = report.split("## Table 1 — walking")[1].split("##")[0]
    lines = {
        x.split(" | ")[0][2:]: x for x in walking.splitlines() if x.startswith("| Residual sup.")
    }
    assert "0.35 ± 0.07" in lines["Residual sup. (MA)"]  # seeds 0 and 1 in bf16 only
    assert "0.90" in lines["Residual sup. (MA) [10k steps, fp32]"]
    hundred = lines["Residual sup. (MA) [100k steps, bf16]"]
    assert f"{paper[80] + 0.01:.2f}" in hundred and f"{paper[80]:.2f}" in hundred
    glance = report.split("## The record at a glance")[1].split("##")[0]
    assert (
        "| Residual sup. (MA) (1 action) | 10,000 | bf16 | 0, 1 | complete | 0.35 ± 0.07" in glance
    )
    # every entry says its steps and whether its data were complete
    assert "| 100,000 | bf16 | 0 | 2 absent |" in glance
    budget = report.split("## The paper's budget")[1].split("##")[0]
    assert f"walking 80 ms {0.35 - paper[80]:+.3f} -> +0.010" in budget
    # the paper's 0.28: a move from +0.07 to +0.01, under twice the seeds' std (0.071)
    assert (
        "- Residual sup. (MA), 10,000 steps (bf16) -> 100,000 (bf16): 1 cell moved towards "
        "the paper, 0 of them by more than twice the 10,000-step seeds' spread"
    ) in budget
    assert "precisions differ" not in budget
    assert report.index("## The record at a glance") < report.index("## Table 1 — walking")
    both = report.split("## One seed in both precisions")[1].split("##")[0]
    assert "Residual sup. (MA), 10,000 steps, seed 0: fp32 - bf16" in both
    assert "walking 80 ms +0.600, seed std 0.071" in both  # 0.90 - 0.30; std of 0.30, 0.40


def test_seeds_whose_chosen_checkpoints_differ_in_step_are_one_entry(tmp_path: Path) -> None:
    """A run that held S11 out carries the step of the checkpoint S11 chose; its seeds
    trained the same 28,850 steps and are averaged as one entry named by that budget."""
    for seed, chosen, value in ((0, 20_195, 0.30), (1, 23_080, 0.40), (2, 28_850, 0.50)):
        name = f"seed{seed}"
        fake_results(tmp_path / name, "Residual sup. (MA)", "all", {"walking": value}, seed=seed)
        file = tmp_path / name / "results.json"
        data = json.loads(file.read_text())
        segments = [{"steps_from": 0, "steps_to": 9_000}, {"steps_from": 9_000, "steps_to": 28_850}]
        made = {"precision": "32-true", "segments": segments}
        data.update(step=chosen, checkpoint=f"step{chosen}.ckpt", provenance=made)
        file.write_text(json.dumps(data))
    write_report(tmp_path)
    glance = section((tmp_path / "report.md").read_text(), "The record at a glance")
    [line] = [x for x in glance if x.startswith("| Residual sup. (MA)")]
    assert "| 28,850 | fp32 | 0, 1, 2 | complete | 0.40 ± 0.10" in line


def test_a_move_towards_the_paper_larger_than_the_seed_spread_is_counted(
    tmp_path: Path,
) -> None:
    """Seeds at 0.50 and 0.52 (std 0.014), the 100k run at the paper's walking 80 ms
    (0.28) + 0.01: a move of 0.22, beyond twice the spread; the 160 ms cell, at 0.50 for
    every run, moves away."""
    for name, seed, steps, value in (
        ("a", 0, 10_000, 0.50),
        ("b", 1, 10_000, 0.52),
        ("c", 0, 100_000, 0.29),
    ):
        fake_results(tmp_path / name, "Residual sup. (MA)", "all", {"walking": value}, seed=seed)
        file = tmp_path / name / "results.json"
        data = json.loads(file.read_text())
        data["actions"]["walking"]["160"] = 0.50
        data.update(step=steps, checkpoint="final", provenance={"precision": "bf16-mixed"})
        file.write_text(json.dumps(data))
    write_report(tmp_path)
    [line] = section((tmp_path / "report.md").read_text(), "The paper's budget")[3:4]
    assert "1 cell moved towards the paper, 1 of them by more than twice" in line
    assert "(walking 80 ms +0.230 -> +0.010)" in line
    assert "did not (walking 160 ms +0.010 -> +0.010," in line  # the paper's 0.49


def test_a_budget_trained_in_another_precision_says_so(tmp_path: Path) -> None:
    for name, steps, precision, value in (
        ("a", 10_000, "bf16-mixed", 0.5),
        ("b", 100_000, "32-true", 0.4),
    ):
        fake_results(tmp_path / name, "Residual sup. (MA)", "all", {"walking": value})
        file = tmp_path / name / "results.json"
        data = json.loads(file.read_text())
        data.update(step=steps, checkpoint="final", provenance={"precision": precision})
        file.write_text(json.dumps(data))
    write_report(tmp_path)
    [line] = section((tmp_path / "report.md").read_text(), "The paper's budget")[3:4]
    assert line.startswith("- Residual sup. (MA), 10,000 steps (bf16) -> 100,000 (fp32): ")
    assert line.endswith('is in "One seed in both precisions".')


def test_a_metric_only_some_seeds_were_scored_by_names_those_seeds(tmp_path: Path) -> None:
    """A run made before a metric existed has no numbers for it: the opening table's cells
    of that metric are then of the other seeds only, and say so."""

    def glance_line(with_mpjpe: tuple[int, ...]) -> str:
        folder = tmp_path / "".join(map(str, with_mpjpe))
        for seed in (0, 1):
            fake_results(folder / str(seed), "Residual sup. (MA)", "all", {"walking": 0.3}, seed)
            file = folder / str(seed) / "results.json"
            data = json.loads(file.read_text())
            data.update(step=10_000, checkpoint="final", provenance={"precision": "bf16-mixed"})
            if seed in with_mpjpe:
                data["actions_mpjpe"] = {"walking": {str(m): 20.0 + seed for m in PAPER_MS}}
            file.write_text(json.dumps(data))
        write_report(folder)
        glance = (folder / "report.md").read_text().split("## The record at a glance")[1]
        return next(x for x in glance.splitlines() if x.startswith("| Residual sup. (MA)"))

    assert glance_line((1,)).endswith("| 0.33 ± 0.00 (0.81) |" + " 21.0 (seed 1) |" * 4)
    assert glance_line((0, 1)).endswith("| 0.33 ± 0.00 (0.81) |" + " 20.5 ± 0.7 |" * 4)


def test_a_model_scored_in_3d_only_says_how_many_actions_it_averages(tmp_path: Path) -> None:
    fake_results(tmp_path / "0", "STS-GCN", "all", {})
    file = tmp_path / "0" / "results.json"
    data = json.loads(file.read_text())
    data["actions_mpjpe"] = {a: {str(m): 20.0 for m in PAPER_MS} for a in ("walking", "eating")}
    file.write_text(json.dumps(data))
    write_report(tmp_path)
    glance = section((tmp_path / "report.md").read_text(), "The record at a glance")
    assert any(x.startswith("| STS-GCN (2 actions) |") for x in glance), glance
