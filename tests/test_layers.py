"""The house's rule, checked on the source: commands on top, packages below, every import
pointing down, no package importing a sibling of its own layer, no import circle."""

from __future__ import annotations

import ast
from collections import defaultdict
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
PACKAGE = REPO / "motionlab"

#: Each room of ``motionlab`` and its layer: a module may import from lower layers and
#: from its own room only. Top-level modules not listed are the ``python -m`` commands.
LAYERS = {
    "errors": 0,
    "run_state": 0,
    "reference": 0,
    "run_names": 0,
    "data": 1,
    "models": 2,
    "drawing": 2,
    "evaluation": 3,
    "training": 4,
    "reporting": 4,
    "config": 5,
}
COMMAND_LAYER = 6


def room_of(module: str) -> str:
    """``motionlab.training.module`` -> ``training``; a command is its own room."""
    return module.split(".")[1] if module.count(".") else module


def layer_of(room: str) -> int:
    return LAYERS.get(room, COMMAND_LAYER)


def module_name(path: Path) -> str:
    parts = path.relative_to(REPO).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports_of(path: Path) -> set[str]:
    """Every ``motionlab`` module ``path`` imports, at the top or inside a function."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module == "motionlab" and node.level == 0:
            # ``from motionlab import training``: the room or module each name is
            names = [f"motionlab.{alias.name}" for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [node.module]
        elif isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        else:
            continue
        found.update(n for n in names if n == "motionlab" or n.startswith("motionlab."))
    return found


def graph() -> dict[str, set[str]]:
    return {module_name(p): imports_of(p) for p in sorted(PACKAGE.rglob("*.py"))}


def test_every_import_points_down_or_stays_in_its_room():
    wrong = []
    for module, targets in graph().items():
        if module == "motionlab":
            continue
        room = room_of(module)
        for target in targets:
            other = room_of(target) if target != "motionlab" else room
            if other != room and layer_of(other) >= layer_of(room):
                wrong.append(f"{module} -> {target}")
    assert not wrong, "imports that do not point down:\n" + "\n".join(sorted(wrong))


def test_no_import_circle():
    edges = graph()
    known = set(edges)

    def resolve(target: str) -> str | None:  # a name imported from a package's __init__
        while target and target not in known:
            target = target.rpartition(".")[0]
        return target or None

    nexts = defaultdict(set)
    for module, targets in edges.items():
        for target in targets:
            found = resolve(target)
            if found and found != module and not module.startswith(found + "."):
                nexts[module].add(found)
    state: dict[str, int] = {}

    def visit(module: str, path: list[str]) -> list[str] | None:
        state[module] = 1
        for target in sorted(nexts[module]):
            if state.get(target) == 1:
                return [*path[path.index(target) :], target] if target in path else [target]
            if target not in state and (cycle := visit(target, [*path, target])):
                return cycle
        state[module] = 2
        return None

    for module in sorted(edges):
        if module not in state and (cycle := visit(module, [module])):
            pytest.fail("import circle: " + " -> ".join(cycle))


def test_commands_are_few_and_the_rest_lives_in_packages():
    modules = sorted(p.stem for p in PACKAGE.glob("*.py") if p.stem != "__init__")
    commands = [m for m in modules if m not in LAYERS]
    assert len(modules) <= 9, modules
    for command in commands:
        assert 'if __name__ == "__main__":' in (PACKAGE / f"{command}.py").read_text(), command


#: The one module that reads Hydra's run state (``HydraConfig``).
RUN_STATE = "motionlab.run_state"
HYDRA_CONFIG = "hydra.core.hydra_config"


def reads_hydra_config(path: Path) -> bool:
    """Whether ``path`` imports Hydra's run-state singleton, ``HydraConfig``, or the module
    that defines it (at the top or inside a function)."""
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module:
            names = [node.module, *(f"{node.module}.{alias.name}" for alias in node.names)]
        elif isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        else:
            continue
        if any(n.startswith(HYDRA_CONFIG) or n.endswith(".HydraConfig") for n in names):
            return True
    return False


def test_hydras_run_state_is_read_in_run_state_only():
    readers = [module_name(p) for p in sorted(PACKAGE.rglob("*.py")) if reads_hydra_config(p)]
    assert readers == [RUN_STATE], f"read HydraConfig through {RUN_STATE} instead: {readers}"


#: What the models package is free of: a forecaster is a plain ``nn.Module``, built from
#: a config by the training layer (``motionlab.training.forecaster_config``).
NOT_IN_MODELS = ("hydra", "omegaconf", "lightning")


def top_level_imports(path: Path) -> set[str]:
    """The top-level package of every absolute import in ``path`` (``hydra`` of
    ``from hydra.utils import instantiate``), at the top or inside a function."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            found.add(node.module.split(".")[0])
        elif isinstance(node, ast.Import):
            found.update(alias.name.split(".")[0] for alias in node.names)
    return found


def test_the_models_package_holds_no_hydra_omegaconf_or_lightning():
    wrong = [
        f"{module_name(p)} imports {name}"
        for p in sorted((PACKAGE / "models").rglob("*.py"))
        for name in sorted(top_level_imports(p) & set(NOT_IN_MODELS))
    ]
    assert not wrong, "\n".join(wrong)


def test_the_layer_test_catches_an_arrow_up(tmp_path, monkeypatch):
    """The rule is not vacuous: a data module importing training is reported."""
    fake = tmp_path / "motionlab" / "data"
    fake.mkdir(parents=True)
    (fake / "bad.py").write_text("from motionlab.training.module import MotionForecaster\n")
    assert imports_of(fake / "bad.py") == {"motionlab.training.module"}
    assert layer_of(room_of("motionlab.training.module")) > layer_of(room_of("motionlab.data.bad"))
    # the same arrow written as ``from motionlab import training``
    (fake / "worse.py").write_text("from motionlab import training\n")
    assert imports_of(fake / "worse.py") == {"motionlab.training"}
    assert room_of("motionlab.training") == "training"
