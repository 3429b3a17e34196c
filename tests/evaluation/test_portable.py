"""Results files name no path of the machine that made them."""

from __future__ import annotations

import re

from motionlab.evaluation.portable import PROJECT, portable

#: An absolute path in a string: a "/" that starts a token, then a folder name.
ABSOLUTE = re.compile(r"(?:^|(?<=[\s'\"=\[,(]))/\w[^\s'\",\]\[()]*")


def absolute_paths(values: dict[str, str]) -> list[str]:
    return [path for text in values.values() for path in ABSOLUTE.findall(text)]


def test_paths_become_relative_to_the_project_or_the_run_root() -> None:
    runs = "/home/someone/.cache/motionlab/runs"
    shared = PROJECT.parent / "shared" / "data" / "h3.6m.zip"
    made = {
        "command": f"python -m motionlab.train hydra.run.dir={runs}/residual_sup_ma/10k_bf16/seed1 "
        f"data.path={shared} 'eval.protocol=[srnn8,all]'",
        "resumed_from": f"{runs}/simlpe/40k_fp32/seed1/checkpoints/last.ckpt",
        "record": f"{PROJECT}/results",
        "elsewhere": "/mnt/scratch/other/weights.pth",
        "url": "https://example.org/a/b 1/2",
    }
    out = portable(made, runs)
    assert out["command"] == (
        "python -m motionlab.train hydra.run.dir=<runs>/residual_sup_ma/10k_bf16/seed1 "
        "data.path=../shared/data/h3.6m.zip 'eval.protocol=[srnn8,all]'"
    )
    assert out["resumed_from"] == "<runs>/simlpe/40k_fp32/seed1/checkpoints/last.ckpt"
    assert out["record"] == "results"
    assert out["elsewhere"] == "<elsewhere>/weights.pth"
    assert out["url"] == "https://example.org/a/b 1/2"  # not a path of this machine
    assert absolute_paths(out) == []
    assert len(absolute_paths(made)) == 5


def test_results_written_by_the_schema_writer_are_portable(tmp_path) -> None:
    from motionlab.evaluation.schema import Results, write_results

    results = {
        "model": "zero_velocity",
        "source": "/data/h36m/h3.6m.zip",
        "ms": [80],
        "protocols": {"srnn8": {"actions": {"walking": {"80": 0.39}}, "average": {"80": 0.39}}},
        "provenance": {"command": f"python -m motionlab.evaluate record={tmp_path}/r"},
    }
    [json_file, csv_file] = write_results(Results.from_dict(results), tmp_path)
    text = json_file.read_text()
    assert "/data/h36m" not in text and str(tmp_path) not in text
    assert '"source": "<elsewhere>/h3.6m.zip"' in text
