"""The typed results and the one place their files' layout is written and read.

:class:`Results` is one ``results.json``; :class:`ProtocolScores` one protocol's part of
it, :class:`MetricScores` one metric's under it. The evaluator
(:func:`motionlab.evaluation.runner.evaluate_model`) returns a :class:`Results`; the
commands add what training knows and :func:`write_results` writes it, as
``results.json`` (:meth:`Results.to_json`, through :func:`compact_json`: the protocols,
the first protocol's numbers repeated at the top level, then what training adds) and
``results.csv`` (:func:`csv_rows`). A metric's keys are its key names plus the suffix the
registry of :mod:`motionlab.evaluation.metrics` gives it, so a new metric needs no change
here. Reading (:func:`read_results`) also accepts the single-protocol layout (no
``protocols``: the official protocol's numbers at the top level, each window's errors at
every predicted frame), converted in one place, :func:`_from_single_protocol`. A file that
is not JSON, or JSON but not a results file, raises :class:`ResultsError`, one line naming
the file.
"""

from __future__ import annotations

import csv
import json
from dataclasses import MISSING, dataclass, field, fields, replace
from pathlib import Path
from typing import Any

import numpy as np

from motionlab.data.h36m import FRAME_MS
from motionlab.data.window_draws import OFFICIAL
from motionlab.errors import DataError
from motionlab.evaluation.metrics import METRIC_REGISTRY, suffixes
from motionlab.evaluation.portable import portable
from motionlab.evaluation.scoring import frame_of_ms

#: A metric's keys in a protocol (each + the metric's suffix), in the order written.
METRIC_KEYS = ("actions", "average", "per_frame", "per_window")
#: Of those, what the top level repeats from the first protocol (then ``per_frame``).
SUMMARY_KEYS = ("actions", "average")


def repeated() -> tuple[str, ...]:
    """What a file repeats at its top level from its first protocol, in this order: its
    description, each metric's per-action and average errors, the intervals (read from
    the registry at each call, so a metric registered later is repeated too)."""
    per_metric = [f"{key}{suffix}" for suffix in suffixes().values() for key in SUMMARY_KEYS]
    return ("protocol", *per_metric, "intervals")


class ResultsError(DataError):
    """A results file that cannot be read: not JSON, or not a motionlab results file."""


def _field(help_text: str, kind: type | tuple[type, ...], **options: Any) -> Any:
    """A stored field: its one-line help and the JSON type its value must have; absent
    from a file (None) unless ``required``; ``null_with``: written as null, when None,
    wherever the field it names is written."""
    required = options.pop("required", False)
    metadata = {"help": help_text, "kind": kind, **options}
    return field(metadata=metadata) if required else field(default=None, metadata=metadata)


#: action -> ms (as a string) -> error
PerAction = dict[str, dict[str, float]]


@dataclass(kw_only=True)
class MetricScores:
    """One metric's numbers under one protocol, stored as ``<key><suffix>`` (``actions``,
    ``actions_mm``, ...; the suffix is the metric's, :mod:`motionlab.evaluation.metrics`)."""

    actions: PerAction | None = _field("action -> ms -> the mean error over its windows", dict)
    average: dict[str, float] | None = _field(
        "ms -> the mean of ``actions`` over the evaluated actions ({} with none)", dict
    )
    per_frame: dict[str, list[float]] | None = _field(
        "action -> the mean error at every predicted frame", dict
    )
    per_window: dict[str, list[list[float]]] | None = _field(
        "action -> each window's error at each reported ms (windows x ms)", dict
    )


@dataclass(kw_only=True)
class ProtocolScores:
    """One protocol's numbers: per metric, action and on average, per window, with
    intervals. A model in 3D has no ``euler`` entry (no angles to score)."""

    protocol: dict[str, Any] | None = _field(
        "what was computed: name, subject, windows per action, fps, frames, metrics", dict
    )
    windows: dict[str, list[list[int]]] | None = _field(
        "action -> each window as [subaction, first frame at 25 fps], in scoring order", dict
    )
    intervals: dict[str, dict[str, dict[str, list[float]]]] | None = _field(
        "metric -> action or 'average' -> ms -> [low, high] of the bootstrap interval", dict
    )
    metrics: dict[str, MetricScores] = field(
        default_factory=dict,
        metadata={"help": "metric name -> its numbers, written after ``intervals``"},
    )
    extra: dict[str, Any] = field(
        default_factory=dict,
        metadata={"help": "keys this schema does not name, kept and written after the rest"},
    )

    def per_frame_of(self, metric: str) -> dict[str, list[float]] | None:
        """action -> the metric's mean error at every predicted frame, if kept."""
        return self._of(metric).per_frame

    def actions_of(self, metric: str) -> PerAction | None:
        """action -> ms -> the metric's mean error, if scored."""
        return self._of(metric).actions

    def average_of(self, metric: str) -> dict[str, float] | None:
        return self._of(metric).average

    def intervals_of(self, metric: str) -> dict[str, dict[str, list[float]]]:
        """action or "average" -> ms -> [low, high] ({} where none were computed)."""
        return (self.intervals or {}).get(metric, {})

    def window_errors(self, metric: str) -> dict[str, np.ndarray] | None:
        """action -> (windows, ms) float array of the metric's per-window errors."""
        per_window = self._of(metric).per_window
        if per_window is None:
            return None
        return {a: np.asarray(v, dtype=float) for a, v in per_window.items()}

    def scored_metrics(self) -> list[str]:
        """The metrics this protocol has per-action numbers for, in registry order."""
        return [m for m in METRIC_REGISTRY if self.actions_of(m) is not None]

    def name_or(self, key: str) -> str:
        """The name its description gives the protocol (``key``, the name it is stored
        under, where the description is absent)."""
        return (self.protocol or {}).get("name", key)

    def _of(self, metric: str) -> MetricScores:
        return self.metrics.get(metric) or MetricScores()

    @classmethod
    def from_dict(cls, data: Any, where: str) -> ProtocolScores:
        values = _parse(cls, data, where)
        rest, metrics = values.pop("extra"), {}
        for name, suffix in suffixes().items():
            found = {key: rest.pop(key + suffix) for key in METRIC_KEYS if key + suffix in rest}
            if found:
                checked = _parse(MetricScores, found, where, suffix=suffix)
                checked.pop("extra")
                metrics[name] = MetricScores(**checked)
        scores = cls(**values, metrics=metrics, extra=rest)
        if not scores.scored_metrics():
            names = ", ".join(repr("actions" + suffix) for suffix in suffixes().values())
            raise ResultsError(f"{where}: not a motionlab results file (none of {names})")
        return scores

    def to_dict(self) -> dict[str, Any]:
        data = _unparse(self, with_extra=False)
        for name, scores in self.metrics.items():
            suffix = METRIC_REGISTRY[name].suffix
            data.update({key + suffix: value for key, value in _unparse(scores).items()})
        return {**data, **self.extra}


@dataclass(kw_only=True)
class Results:
    """One ``results.json``: a model scored under one or more protocols, and for a run
    that trained, what the report needs to group it and how it was made."""

    model: str = _field("the model's name", str, required=True)
    source: str | None = _field("the dataset it was scored on (a zip or folder)", str)
    ms: list[int] = _field(
        "the reported horizons, ms after the last observed frame", list, required=True
    )
    bootstrap: dict[str, Any] | None = _field("how the intervals were resampled", dict)
    protocols: dict[str, ProtocolScores] = _field(
        "protocol name -> its numbers; the first is repeated at the top level", dict, required=True
    )
    evaluated_actions: list[str] | None = _field("the actions with test recordings", list)
    missing_actions: list[str] | None = _field("the actions without: no numbers", list)
    missing_recordings: list[str] | None = _field("recordings absent from the dataset", list)
    provenance: dict[str, Any] | None = _field(
        "how the run was made: commit, command, device, precision, wall time", dict
    )
    row: str | None = _field(
        "the paper row the run belongs to (null: none); written with ``trained_on``",
        str,
        null_with="trained_on",
    )
    trained_on: str | list[str] | None = _field(
        "'all', the one action a single-action model was trained on, or a list", (str, list)
    )
    seed: int | None = _field("the training seed", int)
    step: int | None = _field("the training step the weights are from (0: no training)", int)
    checkpoint: str | None = _field(
        "which weights were scored ('final'; null: nothing trained); written with ``step``",
        str,
        null_with="step",
    )
    config: dict[str, Any] | None = _field("the run's whole resolved configuration", dict)
    selection: dict[str, Any] | None = _field(
        "how the scored checkpoint was chosen (a run holding subject 11 out): rule (last, "
        "s11, test), title, step, criterion, its values on s11 and s5, the steps scored",
        dict,
    )
    extra: dict[str, Any] = field(
        default_factory=dict,
        metadata={"help": "keys this schema does not name, kept and written after the rest"},
    )
    file: Path | None = field(
        default=None, compare=False, metadata={"help": "where it was read from (not written)"}
    )

    @property
    def first(self) -> ProtocolScores:
        """The first protocol's numbers: the ones a single-protocol reader sees."""
        return next(iter(self.protocols.values()))

    @property
    def trained_steps(self) -> int:
        """How many steps the run trained (0: nothing trained): what its folder and its
        entry in the report are named by. ``step`` is where the scored weights are from,
        which for a checkpoint chosen on subject 11 is earlier; the last provenance
        segment ends where training did."""
        segments = (self.provenance or {}).get("segments") or []
        if segments and self.step:
            return int(segments[-1]["steps_to"])
        return int(self.step or 0)

    @classmethod
    def from_dict(cls, data: Any, file: Path | None = None) -> Results:
        """Either layout, as a :class:`Results`; :class:`ResultsError` if it is not one."""
        where = str(file) if file is not None else "results"
        if not isinstance(data, dict):
            raise ResultsError(f"{where}: not a motionlab results file (a JSON {_json_type(data)})")
        if "protocols" not in data:
            if "actions" not in data:
                raise ResultsError(
                    f"{where}: not a motionlab results file (no 'protocols', nor 'actions')"
                )
            data = _from_single_protocol(data, where)
        _horizons(data, where)
        data = _per_frame_into_first(data)
        values = _parse(cls, data, where, ignored=(*repeated(), *_per_frame_keys()))
        if not values["protocols"]:
            raise ResultsError(f"{where}: not a motionlab results file (no protocol scored)")
        values["protocols"] = {
            name: ProtocolScores.from_dict(scores, f"{where}: protocol {name!r}")
            for name, scores in values["protocols"].items()
        }
        return cls(**values, file=file)

    def to_dict(self) -> dict[str, Any]:
        """The file's content: the protocols, then the first one's numbers again (its
        summary, then its per-frame curves, which the figures read), then the rest, each
        key absent where its field is None."""
        data: dict[str, Any] = {}
        for key, value in _unparse(self).items():
            data[key] = value
            if key == "protocols":
                data[key] = {name: scores.to_dict() for name, scores in value.items()}
                first = self.first.to_dict()
                data.update({k: first[k] for k in repeated() if k in first})
                data.update({k: first[k] for k in _per_frame_keys() if k in first})
        return data

    def per_frame_of(self, metric: str) -> dict[str, list[float]] | None:
        """The first protocol's per-frame curves of ``metric`` (what the figures draw)."""
        return self.first.per_frame_of(metric)

    def to_json(self) -> str:
        return compact_json(self.to_dict()) + "\n"

    def write(self, path: Path) -> Path:
        path.write_text(self.to_json())
        return path


def without_machine_paths(results: Results) -> Results:
    """``results`` with no absolute path of this machine in the fields that hold strings
    (:mod:`motionlab.evaluation.portable`): the data source, provenance, configuration."""
    paths = (results.config or {}).get("paths") or {}
    where = {"run_root": paths.get("run_root"), "run_dir": paths.get("run_dir")}
    return replace(
        results,
        source=portable(results.source, **where),
        provenance=portable(results.provenance, **where),
        config=portable(results.config, **where),
        extra=portable(results.extra, **where),
    )


def write_results(results: Results, folder: str | Path) -> list[Path]:
    """Write ``results.json`` and ``results.csv`` (per metric: each action, then the
    average), naming no absolute path of this machine."""
    results = without_machine_paths(results)
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    json_file = results.write(folder / "results.json")
    csv_file = folder / "results.csv"
    with csv_file.open("w", newline="") as handle:
        csv.writer(handle).writerows(csv_rows(results))
    return [json_file, csv_file]


def csv_rows(results: Results) -> list[list[str]]:
    """results.csv: a header, then per protocol and metric each action's mean and bounds
    at every reported ms (the average after the actions, the missing actions empty)."""
    ms, model = results.ms, results.model
    rows: list[list[Any]] = [["model", "protocol", "metric", "action", "bound", *ms]]
    for name, scores in results.protocols.items():
        protocol = scores.name_or(name)
        for metric in scores.scored_metrics():
            intervals = scores.intervals_of(metric)
            means = {**(scores.actions_of(metric) or {})}
            if average := scores.average_of(metric):
                means["average"] = average
            for action, values in means.items():
                lead = [model, protocol, metric, action]
                rows.append([*lead, "mean", *(f"{values[str(m)]:.6f}" for m in ms)])
                if action in intervals:
                    for i, bound in enumerate(("low", "high")):
                        cells = (f"{intervals[action][str(m)][i]:.6f}" for m in ms)
                        rows.append([*lead, bound, *cells])
            for action in results.missing_actions or []:
                rows.append([model, protocol, metric, action, "mean", *([""] * len(ms))])
    return rows


def read_results(file: Path) -> Results:
    """``file`` as :class:`Results`; :class:`ResultsError`, naming it, when it is unreadable,
    not JSON or not a results file."""
    try:
        text = file.read_text()
    except OSError as err:
        raise ResultsError(f"{file}: cannot be read ({err.strerror or err})") from None
    try:
        data = json.loads(text)
    except ValueError as err:  # JSONDecodeError, or bytes that are not UTF-8
        raise ResultsError(f"{file}: not JSON ({err})") from None
    return Results.from_dict(data, file)


def _from_single_protocol(data: dict[str, Any], where: str) -> dict[str, Any]:
    """The single-protocol layout in today's: its top-level numbers become the official
    protocol's, and its per-window errors (at every predicted frame) are cut to the
    reported ms, as every protocol's are stored."""
    columns = [frame_of_ms(m) for m in _horizons(data, where)]
    scores = {key: data[key] for key in repeated() if key in data}
    for suffix in suffixes().values():
        per_window = data.get("per_window" + suffix)
        if not isinstance(per_window, dict):
            continue
        try:
            scores["per_window" + suffix] = {
                action: np.asarray(errors, dtype=float)[:, columns].tolist()
                for action, errors in per_window.items()
            }
        except (ValueError, IndexError, TypeError):
            raise ResultsError(
                f"{where}: not a motionlab results file ('per_window{suffix}' is not "
                "windows x predicted frames per action)"
            ) from None
    dropped = {*repeated(), *(f"per_window{s}" for s in suffixes().values())}
    rest = {k: v for k, v in data.items() if k not in dropped}
    return {**rest, "protocols": {OFFICIAL.name: scores}}


def _per_frame_keys() -> list[str]:
    return [f"per_frame{suffix}" for suffix in suffixes().values()]


def _per_frame_into_first(data: dict[str, Any]) -> dict[str, Any]:
    """A file whose per-frame curves are only at its top level (written before every
    protocol kept its own) with them in its first protocol, where they belong."""
    protocols = data.get("protocols")
    if not isinstance(protocols, dict) or not protocols:
        return data
    name, first = next(iter(protocols.items()))
    if not isinstance(first, dict):
        return data
    missing = {k: data[k] for k in _per_frame_keys() if k in data and k not in first}
    if not missing:
        return data
    return {**data, "protocols": {**protocols, name: {**first, **missing}}}


def _horizons(data: dict[str, Any], where: str) -> list[int]:
    """``data["ms"]``, checked: the reported horizons, positive multiples of a frame."""
    ms = data.get("ms")
    if not isinstance(ms, list) or not all(
        isinstance(m, int) and m > 0 and m % FRAME_MS == 0 for m in ms
    ):
        raise ResultsError(
            f"{where}: not a motionlab results file ('ms' is not a list of horizons in ms)"
        )
    return ms


def _parse(
    cls: type, data: Any, where: str, ignored: tuple[str, ...] = (), suffix: str = ""
) -> dict[str, Any]:
    """``data``'s values for ``cls``'s stored fields, each checked against its JSON type
    (named, in messages, with ``suffix``: a metric's keys); keys ``cls`` does not name go
    to ``extra``, except those in ``ignored``."""
    if not isinstance(data, dict):
        raise ResultsError(f"{where}: not a motionlab results file (not a JSON object)")
    stored = [f for f in fields(cls) if "kind" in f.metadata]
    values: dict[str, Any] = {}
    for f in stored:
        if f.name not in data:
            if f.default is MISSING:
                raise ResultsError(
                    f"{where}: not a motionlab results file (no {f.name + suffix!r})"
                )
            continue
        value = data[f.name]
        if value is not None and not isinstance(value, f.metadata["kind"]):
            raise ResultsError(
                f"{where}: not a motionlab results file "
                f"({f.name + suffix!r} is a JSON {_json_type(value)}, "
                f"not {_kind_name(f.metadata['kind'])})"
            )
        values[f.name] = value
    names = {f.name for f in stored}
    values["extra"] = {k: v for k, v in data.items() if k not in names and k not in ignored}
    return values


def _unparse(instance: Any, with_extra: bool = True) -> dict[str, Any]:
    """``instance``'s stored fields in their order (None ones left out, unless written as
    null beside another field), then its ``extra`` keys (if it has them, and asked)."""
    data: dict[str, Any] = {}
    for f in fields(instance):
        if "kind" not in f.metadata:
            continue
        value = getattr(instance, f.name)
        partner = f.metadata.get("null_with")
        if value is not None or (partner and getattr(instance, partner) is not None):
            data[f.name] = value
    return {**data, **getattr(instance, "extra", {})} if with_extra else data


def _json_type(value: Any) -> str:
    names = {dict: "object", list: "array", str: "string", bool: "boolean"}
    return names.get(type(value), "number")


def _kind_name(kind: type | tuple[type, ...]) -> str:
    kinds = kind if isinstance(kind, tuple) else (kind,)
    names = {dict: "an object", list: "an array", str: "a string", int: "an integer"}
    return " or ".join(names[k] for k in kinds)


def compact_json(value: Any, indent: int = 2, depth: int = 0) -> str:
    """JSON with objects indented and lists of numbers (or of lists of numbers, e.g.
    each window's errors) on one line each, their items without spaces: readable, and
    about a tenth of ``indent=2``'s size."""
    pad, inner = " " * indent * depth, " " * indent * (depth + 1)
    if isinstance(value, dict) and value:
        items = [
            f"{inner}{json.dumps(str(k))}: {compact_json(v, indent, depth + 1)}"
            for k, v in value.items()
        ]
        return "{\n" + ",\n".join(items) + "\n" + pad + "}"
    if isinstance(value, list) and value and not _numeric(value):
        items = [f"{inner}{compact_json(v, indent, depth + 1)}" for v in value]
        return "[\n" + ",\n".join(items) + "\n" + pad + "]"
    return json.dumps(value, separators=(",", ": "))


def _numeric(values: list) -> bool:
    return all(isinstance(v, (int, float)) or (isinstance(v, list) and _numeric(v)) for v in values)
