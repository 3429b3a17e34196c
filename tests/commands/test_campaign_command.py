"""``+table=campaign``: the dry run lists the plan and changes nothing; a run lands each
finished job in the record at once and the next dry run sees it done."""

from __future__ import annotations

import json
from pathlib import Path

PLAN = "hydra.sweeper.plan=[{rows:[residual_sup_ma],seeds:[0,1],steps:2}]"


def campaign(tmp_path: Path, command, *extra: str):
    done = command(
        "motionlab.train",
        "+table=campaign",
        PLAN,
        f"record={tmp_path / 'record'}",
        f"paths.run_root={tmp_path / 'runs'}",
        "trainer.precision=32-true",
        "data.synthetic=true",
        "data.allow_missing=false",
        "hydra.sweeper.only_actions=null",
        "hydra.sweeper.measure_steps=0",
        "model.hidden_size=8",
        "eval_horizon_ms=400",
        *extra,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    return done


def states(output: str) -> dict[str, str]:
    """job -> state, from the dry run's table."""
    found = {}
    for line in output.splitlines():
        if line.startswith("residual_sup_ma/"):
            job, rest = line.split(maxsplit=1)
            found[job] = rest.split("  ")[0]
    return found


def test_the_dry_run_lists_the_plan_then_a_run_lands_each_job(tmp_path: Path, command) -> None:
    first = campaign(tmp_path, command, "hydra.sweeper.dry_run=true")
    assert states(first.stdout) == {
        "residual_sup_ma/2_fp32/seed0": "missing",
        "residual_sup_ma/2_fp32/seed1": "missing",
    }
    assert not (tmp_path / "record").exists()  # a dry run changes nothing
    assert not list((tmp_path / "runs").rglob("*.ckpt"))

    campaign(tmp_path, command, "hydra.sweeper.limit=1")
    landed = tmp_path / "record" / "residual_sup_ma" / "2_fp32"
    assert sorted(p.name for p in landed.iterdir()) == ["seed0"]
    text = (landed / "seed0" / "results.json").read_text()
    assert str(tmp_path) not in text  # the record names no path of this machine
    made = json.loads(text)["provenance"]
    [segment] = made["segments"]
    assert (segment["steps_from"], segment["steps_to"], segment["precision"]) == (0, 2, "32-true")
    assert made["job"] == "residual_sup_ma/2_fp32/seed0"

    again = campaign(tmp_path, command, "hydra.sweeper.dry_run=true")
    assert states(again.stdout) == {
        "residual_sup_ma/2_fp32/seed0": "done (fp32)",
        "residual_sup_ma/2_fp32/seed1": "missing",
    }
