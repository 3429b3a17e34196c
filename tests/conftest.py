"""Shared fixtures: synthetic releases in the real file format, and the real data if any."""

from __future__ import annotations

import contextlib
import importlib
import io
import logging
import os
import random
import runpy
import signal
import subprocess
import sys
import traceback
import warnings
from pathlib import Path

import numpy as np
import pytest
import torch
from hydra import compose, initialize_config_dir
from omegaconf import DictConfig

from motionlab.data.synthetic import write_synthetic_release

REPO = Path(__file__).resolve().parents[1]
CONF = REPO / "conf"
#: A table sweep's jobs made small: synthetic data, an 8-unit GRU, two steps.
TINY_SWEEP = [
    "data.synthetic=true",
    "model.hidden_size=8",
    "trainer.max_steps=2",
    "trainer.enable_progress_bar=false",
    "eval_horizon_ms=400",
]
#: Where the commands look (MOTIONLAB_H36M, else the README's data/h3.6m.zip), then the
#: shared development copy beside the checkout.
REAL_DATA_PLACES = [
    *([Path(os.environ["MOTIONLAB_H36M"])] if os.environ.get("MOTIONLAB_H36M") else []),
    REPO / "data" / "h3.6m.zip",
    REPO.parent / "shared" / "data" / "h3.6m.zip",
]
REAL_DATA = next((p for p in REAL_DATA_PLACES if p.exists()), REAL_DATA_PLACES[0])


@pytest.fixture(autouse=True, scope="session")
def _private_cache(tmp_path_factory: pytest.TempPathFactory):
    """Every test session gets its own parse cache: tests never read a stale user cache."""
    patch = pytest.MonkeyPatch()
    patch.setenv("MOTIONLAB_CACHE", str(tmp_path_factory.getbasetemp() / "cache"))
    yield
    patch.undo()


@pytest.fixture(scope="session")
def synthetic_folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A small full release (all subjects and actions) as an unpacked folder."""
    return write_synthetic_release(tmp_path_factory.mktemp("release"))


@pytest.fixture(scope="session")
def small_release(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Two actions only: quick to write and read for reader tests."""
    return write_synthetic_release(
        tmp_path_factory.mktemp("small"), actions=("walking", "eating"), frames=360
    )


@pytest.fixture(scope="session")
def real_data() -> Path:
    if not REAL_DATA.exists():
        places = ", ".join(str(p) for p in REAL_DATA_PLACES)
        pytest.skip(f"real Human3.6M data not found at any of {places} (set MOTIONLAB_H36M)")
    return REAL_DATA


def run_module(
    module: str, *arguments: str, cwd: Path | None = None, pythonpath: Path | None = None
) -> subprocess.CompletedProcess:
    """``python -m module arguments...`` as a user runs it, output captured."""
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    if pythonpath is not None:
        env["PYTHONPATH"] = f"{pythonpath}{os.pathsep}{env.get('PYTHONPATH', '')}"
    return subprocess.run(
        [sys.executable, "-m", module, *arguments],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=900,
        env=env,
    )


@pytest.fixture
def cli():
    """:func:`run_module`, for tests that drive the commands."""
    return run_module


#: Lightning's loggers: in a new ``python -m`` process they are imported before anything
#: configures logging, so each writes to stderr on its own handler instead of propagating.
LIGHTNING_LOGGERS = ("lightning.pytorch", "lightning.fabric")


def _exit_status(stop: SystemExit, stderr: io.StringIO) -> int:
    """The exit status the interpreter gives ``raise SystemExit(code)``."""
    if stop.code is None:
        return 0
    if isinstance(stop.code, int):
        return stop.code
    print(stop.code, file=stderr)
    return 1


def run_in_process(
    module: str, *arguments: str, cwd: Path | None = None, pythonpath: Path | None = None
) -> subprocess.CompletedProcess:
    """:func:`run_module` without a new interpreter: ``python -m module arguments...`` run
    by :func:`runpy.run_module` in this process, as ``__main__`` (Hydra finds its config
    and names its job as in a new process), with the command's own ``sys.argv``, working
    folder, import path and ``PYTHONWARNINGS=ignore``; its stdout, stderr and exit status
    are returned as :func:`run_module` returns them. What saves a new interpreter's start
    (torch, Lightning and Hydra imported again, 5-7 s a command) is this process's state;
    everything process-wide that a command changes (logging, Hydra's singletons, signal
    handlers, warning filters, environment, random state, ``sys.path``, the modules of the
    user's own folder) is put back afterwards."""
    from hydra.core.global_hydra import GlobalHydra
    from hydra.core.hydra_config import HydraConfig

    stdout, stderr = io.StringIO(), io.StringIO()
    folders = [str(cwd or Path.cwd()), *([str(pythonpath)] if pythonpath else [])]
    saved_argv, saved_path, saved_cwd = sys.argv[:], sys.path[:], Path.cwd()
    saved_modules, saved_environ = set(sys.modules), dict(os.environ)
    saved_hydra_config = HydraConfig.instance().cfg
    saved_signals = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    saved_random = random.getstate(), np.random.get_state(), torch.get_rng_state()  # noqa: NPY002
    names = {*logging.root.manager.loggerDict, *LIGHTNING_LOGGERS}
    loggers = [logging.getLogger(), *map(logging.getLogger, names)]
    saved_loggers = [(lg, lg.level, lg.handlers[:], lg.propagate, lg.disabled) for lg in loggers]
    returncode = 0
    try:
        for name in LIGHTNING_LOGGERS:
            logger = logging.getLogger(name)
            logger.handlers, logger.propagate = [logging.StreamHandler(stderr)], False
        sys.argv = [module, *arguments]  # runpy puts the module's file in argv[0]
        sys.path[:0] = folders
        os.chdir(cwd or saved_cwd)
        importlib.invalidate_caches()
        with (
            contextlib.redirect_stdout(stdout),
            contextlib.redirect_stderr(stderr),
            warnings.catch_warnings(),
        ):
            warnings.simplefilter("ignore")
            try:
                runpy.run_module(module, run_name="__main__", alter_sys=True)
            except SystemExit as stop:
                returncode = _exit_status(stop, stderr)
            except BaseException:  # what the interpreter prints of an uncaught exception
                traceback.print_exc(file=stderr)
                returncode = 1
    finally:
        os.chdir(saved_cwd)
        sys.argv, sys.path[:] = saved_argv, saved_path
        os.environ.clear()
        os.environ.update(saved_environ)
        GlobalHydra.instance().clear()
        HydraConfig.instance().cfg = saved_hydra_config
        for signum, handler in saved_signals.items():
            signal.signal(signum, handler)
        random.setstate(saved_random[0])
        np.random.set_state(saved_random[1])  # noqa: NPY002 (the global state, seeded by Lightning)
        torch.set_rng_state(saved_random[2])
        kept = {id(h) for lg in saved_loggers for h in lg[2]}
        for lg in [logging.getLogger(), *map(logging.getLogger, logging.root.manager.loggerDict)]:
            for handler in lg.handlers:
                if id(handler) not in kept:
                    handler.close()  # Hydra's log file of the job, among others
        for lg, level, handlers, propagate, disabled in saved_loggers:
            lg.setLevel(level)
            lg.handlers, lg.propagate, lg.disabled = handlers, propagate, disabled
        for name in set(sys.modules) - saved_modules if pythonpath else ():
            origin = getattr(sys.modules[name], "__file__", None) or ""
            if origin.startswith(f"{pythonpath}{os.sep}"):  # the user's own modules
                del sys.modules[name]
    return subprocess.CompletedProcess(
        [sys.executable, "-m", module, *arguments], returncode, stdout.getvalue(), stderr.getvalue()
    )


@pytest.fixture
def command():
    """:func:`run_in_process`: a command driven as :func:`run_module` drives it, in this
    process (no interpreter start-up), for tests of what the command does; tests of the
    ``python -m`` entry itself use :fixture:`cli`."""
    return run_in_process


@pytest.fixture
def tiny_table(tmp_path: Path):
    """A table preset with the given rows (Table 1's sweep settings), on Hydra's search
    path: returns the overrides that select it."""

    def make(rows: str) -> list[str]:
        extra = tmp_path / "conf"
        (extra / "table").mkdir(parents=True, exist_ok=True)
        (extra / "table" / "tiny.yaml").write_text(
            (REPO / "conf" / "table" / "table1.yaml").read_text().split("    rows:")[0]
            + f"    rows: {rows}\n"
        )
        return [f"hydra.searchpath=[file://{extra}]", "+table=tiny"]

    return make


def compose_config(
    name: str, *overrides: str, run_dir: Path | None = None, hydra: bool = False
) -> DictConfig:
    """The command ``name``'s configuration (``train``, ``evaluate``, ...) with the given
    command-line overrides, composed as the command composes it; ``run_dir`` stands in for
    the run folder Hydra would make, ``hydra`` keeps the ``hydra`` node."""
    extra = [f"paths.run_dir={run_dir}"] if run_dir is not None else []
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return compose(name, overrides=[*extra, *overrides], return_hydra_config=hydra)


def tiny_forecaster(width: int = 6, lr: float = 0.01):
    """A LightningModule around an 8-unit GRU on ``width`` columns (identity statistics,
    plain SGD at ``lr``), for tests that drive a Trainer directly."""
    from motionlab.training.module import MotionForecaster

    return MotionForecaster(
        model={"_target_": "motionlab.models.Seq2SeqGRU", "hidden_size": 8},
        data_width=width,
        normalization={"mean": [0.0] * 99, "std": [1.0] * 99, "dims_to_use": list(range(width))},
        actions=["walking"],
        one_hot=False,
        log_strip=False,
        optim={"optimizer": {"_target_": "torch.optim.SGD", "_partial_": True, "lr": lr}},
    )


def quiet_trainer(**options):
    """A CPU Lightning Trainer without logger, bar, summary or validation (periodic
    checkpoints off unless ``enable_checkpointing`` is given), for the Trainer tests."""
    import lightning as L

    defaults = dict(
        accelerator="cpu",
        logger=False,
        enable_checkpointing=False,
        enable_progress_bar=False,
        enable_model_summary=False,
        limit_val_batches=0,
    )
    return L.Trainer(**{**defaults, **options})
