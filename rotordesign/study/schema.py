"""Study files: read, validate, and expand the parameter grid into cases (format: docs/yaml.md).

A study names a model file, dotted-path ``overrides`` into its mapping, a ``grid`` (``product``
and/or ``zip`` of value lists) and one ``analysis``. Overrides and grid values are applied to the
raw model mapping *before* validation, so a bad value is reported at the field it lands on.
"""

from __future__ import annotations

import dataclasses
import hashlib
import importlib
import itertools
import json
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

from rotordesign.errors import InputError, did_you_mean, join, unknown_key
from rotordesign.model.config import RotorModel
from rotordesign.model.rest import RestError
from rotordesign.model.yaml_io import (
    apply_overrides,
    model_from_mapping,
    read_yaml,
    split_path,
    with_value,
)
from rotordesign.typed_mapping import convert, from_mapping, value_error
from rotordesign.units import RPM

_TOP = ("study", "description", "model", "overrides", "grid", "analysis", "outputs")
_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]*$")
ANALYSIS_PREFIX = "analysis."  # grid paths starting so set analysis options, not model fields
PYTHON_PREFIX = "python:"  # `type: python:my.module` runs any module with Options and run()


@dataclass(frozen=True)
class Outputs:
    nodes: tuple[str, ...] = ()  # support or mass names to report (empty: every support)
    figures: bool = True


@dataclass(frozen=True)
class Case:
    case_id: str  # deterministic and filesystem-safe, made from the grid values
    values: dict[str, Any]  # grid path → value of this case (empty for a study without grid)
    model: RotorModel
    options: Any  # the analysis Options of this case (grid paths `analysis.<field>` change it)


@dataclass(frozen=True)
class Study:
    name: str
    source: Path  # the study file
    description: str
    model_path: Path
    model_data: dict[str, Any]  # the model mapping after overrides (before the grid)
    # the model after overrides (before the grid); where that alone is invalid (ε at rest ≥ 1,
    # say) but the grid sets model fields making every case valid, the first case's model
    model: RotorModel
    analysis_type: str
    options: Any  # the analysis module's Options instance
    outputs: Outputs
    cases: tuple[Case, ...]
    raw: dict[str, Any]  # the study mapping as read, for the manifest
    model_case: str = ""  # the case whose model is ``model`` ("": the model after overrides)
    model_error: InputError | None = None  # why the model after overrides alone is invalid


def is_study_mapping(data: Any) -> bool:
    return isinstance(data, dict) and ("study" in data or "analysis" in data)


def resolve_analysis(kind: str, file: str = "", path: str = "analysis.type") -> ModuleType:
    """The analysis module for a study's ``analysis.type`` (a registry name or ``python:mod``)."""
    from rotordesign.analyses import ANALYSES

    name = kind[len(PYTHON_PREFIX) :] if kind.startswith(PYTHON_PREFIX) else ANALYSES.get(kind)
    if name is None:
        choices = ", ".join(sorted(ANALYSES))
        raise InputError(
            file, path, f"unknown analysis {kind!r} (choose: {choices}, or python:mod)"
        )
    try:
        module = importlib.import_module(name)
    except ModuleNotFoundError as e:
        if e.name and name.startswith(e.name):  # the module itself is missing, not a dependency
            raise InputError(file, path, f"analysis {kind!r} is not available ({e})") from None
        raise
    for attr in ("Options", "run"):
        if not hasattr(module, attr):
            raise InputError(file, path, f"module {name} has no {attr}; not an analysis")
    return module


def load_study(path: str | Path) -> Study:
    """Read and validate a study file, build its model for every grid case."""
    path = Path(path)
    f = str(path)
    raw = read_yaml(path)
    if not isinstance(raw, dict):
        raise InputError(f, "", "a study file must be a mapping (study:, model:, analysis:, ...)")
    for key in raw:
        if key not in _TOP:
            raise InputError(f, join("", key), unknown_key(key, _TOP))
    for key in ("study", "model", "analysis"):
        if key not in raw:
            raise InputError(f, key, "missing (required field)")
    name = convert(raw["study"], str, f, "study")
    if not _NAME.match(name):
        raise InputError(f, "study", f"{name!r}: use letters, digits, '.', '_' or '-' (a folder)")
    model_path = Path(os.path.normpath(path.parent / convert(raw["model"], str, f, "model")))
    if not model_path.is_file():
        where = f"{raw['model']!r} is read relative to the study file's folder"
        raise InputError(f, "model", f"no model file {str(model_path.absolute())!r} ({where})")
    overrides = _mapping(raw.get("overrides"), f, "overrides")
    model_raw = read_yaml(model_path)
    if is_study_mapping(model_raw):
        raise InputError(f, "model", f"{str(model_path)!r} is a study file, not a model")
    model_data = apply_overrides(model_raw, overrides, f, "overrides")
    model_error = None
    try:
        model = _build(model_raw, model_path, f, overrides, "")  # = model_data; names overrides
    except InputError as e:
        # a grid that sets model fields builds every case from model_data and that case's values:
        # the model after overrides alone is run by no case, and is not judged — each case is
        # (e.g. gravity and k_b as overrides, C on the grid: ε at rest is each C's)
        if not _grid_sets_model(raw.get("grid")):
            raise
        model, model_error = None, e
    analysis = _mapping(raw["analysis"], f, "analysis")
    if "type" not in analysis:
        raise InputError(f, "analysis.type", "missing (required field)")
    kind = convert(analysis["type"], str, f, "analysis.type")
    module = resolve_analysis(kind, f)
    fields = {k: v for k, v in analysis.items() if k != "type"}
    options = from_mapping(module.Options, fields, f, "analysis")
    outputs = from_mapping(Outputs, raw.get("outputs"), f, "outputs")
    if model is not None:
        _check_nodes(outputs, model, f)
    zipped = set(_mapping(_mapping(raw.get("grid"), f, "grid").get("zip"), f, "grid.zip"))
    blame = _RestBlame(model_raw, model_path, f, overrides, base_valid=model is not None)
    cases = []
    for case_id, values in expand_grid(raw.get("grid"), f):
        on_model = {k: v for k, v in values.items() if not k.startswith(ANALYSIS_PREFIX)}
        on_options = {k[len(ANALYSIS_PREFIX) :]: v for k, v in values.items() if k not in on_model}
        case_model = _build(model_data, model_path, f, on_model, case_id, overrides, zipped, blame)
        case_options = _case_options(module, fields, on_options, f, case_id)
        _check_against_model(module, case_options, case_model, f, case_id if values else "")
        cases.append(Case(case_id, values, case_model, case_options))
    model_case = ""
    if model is None:  # every case valid, the model after overrides alone not: stand in for it
        model, model_case = cases[0].model, cases[0].case_id
        _check_nodes(outputs, model, f)
    return Study(
        name=name,
        source=path,
        description=convert(raw.get("description", ""), str, f, "description"),
        model_path=model_path,
        model_data=model_data,
        model=model,
        analysis_type=kind,
        options=options,
        outputs=outputs,
        cases=tuple(cases),
        raw=raw,
        model_case=model_case,
        model_error=model_error,
    )


LARGE_RUN = 1000  # cases: above this `check` and `run` warn about the run's size


def study_warnings(study: Study, limit: int = 10) -> list[str]:
    """Warnings about a valid study: its size, and implausible model numbers (units slips, see
    :mod:`rotordesign.model.plausibility`) in its model or any grid case, each said once;
    at most ``limit`` lines of them and a count of the rest."""
    from rotordesign.model.plausibility import plausibility_warnings

    out = []
    if len(study.cases) > LARGE_RUN:
        out.append(
            f"{study.source}: grid: {len(study.cases)} cases, each a full "
            f"{study.analysis_type!r} analysis: a large run (try a coarser grid first)"
        )
    base = [] if study.model_case else plausibility_warnings(study.model, study.model_data)
    seen = dict.fromkeys(base)  # a case's model standing in for it: warned as that case
    for case in study.cases:
        for line in plausibility_warnings(case.model, study.model_data):
            if line not in seen and line + f" (grid case {case.case_id})" not in seen:
                seen[line + (f" (grid case {case.case_id})" if case.values else "")] = None
    lines = [_blamed(line, study) for line in seen]
    speeds = _analysis_speeds(study)  # gathered once over the cases, for both checks
    lines += speed_unit_warnings(study, speeds) + table_range_warnings(study, speeds)
    more = [f"... and {len(lines) - limit} more warnings"] if len(lines) > limit else []
    return out + lines[:limit] + more


def _blamed(line: str, study: Study) -> str:
    """A model warning (``FILE: field.path: …``) with "(set by STUDY: overrides)" where the
    study's overrides wrote that field or a mapping holding it, as the errors say: the warning
    named the model file, which a user then searched in vain for an SFD the study had added."""
    parts = line.split(": ", 2)
    if len(parts) < 3:
        return line
    field = parts[1]
    paths = [str(p) for p in (study.raw.get("overrides") or {})]
    if any(field == p or field.startswith(p + ".") or field.startswith(p + "[") for p in paths):
        return f"{line} (set by {study.source}: overrides)"
    return line


SLOW_ROLL = 20  # an analysis whose every speed is below 1/SLOW_ROLL of the first natural frequency
SPEED_FIELDS = ("speed_range_rpm", "speeds_rpm", "operating_range_rpm", "critical_range_rpm",
                "orbit_speeds_rpm")  # fmt: skip


def _analysis_speeds(study: Study) -> dict[str, list[float]]:
    """{field: its values [rpm] over the study's and every case's options} of the analysis
    speed fields (:data:`SPEED_FIELDS`) that are set."""
    out: dict[str, list[float]] = {}
    for options in [study.options] + [c.options for c in study.cases]:
        if not dataclasses.is_dataclass(options):
            continue
        for f in dataclasses.fields(options):
            value = getattr(options, f.name)
            if f.name in SPEED_FIELDS and value is not None:
                out.setdefault(f.name, []).extend(np.ravel(np.asarray(value, dtype=float)))
    return {name: values for name, values in out.items() if values}


def table_range_warnings(study: Study, by_field: dict[str, list[float]]) -> list[str]:
    """One warning naming the bearings and seals whose coefficient tables the analysis' speeds
    leave: their coefficients are extrapolated there (rotordesign.speed_table: linearly from
    the end slope), which a table says nothing about (ROSS warns likewise). ``by_field``: the
    analysis speeds, :func:`_analysis_speeds`."""
    speeds = [v for values in by_field.values() for v in values]
    if not speeds:
        return []
    span = (min(speeds), max(speeds))
    left = []
    for group, items in (("supports", study.model.supports), ("seals", study.model.seals)):
        for item in items:
            if not item.tabulated:
                continue
            lo, hi = (s * RPM for s in (item.speeds[0], item.speeds[-1]))
            if span[0] < lo * (1 - 1e-9) or span[1] > hi * (1 + 1e-9):
                left.append(f"{group}.{item.name} ({lo:g}–{hi:g} rpm)")
    if not left:
        return []
    return [f"{study.source}: the analysis runs {span[0]:g}–{span[1]:g} rpm, beyond the speed "
            f"table of {', '.join(left)}: outside a table the coefficients are extrapolated "
            "linearly from its end slope"]  # fmt: skip


def speed_unit_warnings(study: Study, by_field: dict[str, list[float]]) -> list[str]:
    """A warning per analysis speed field (:data:`SPEED_FIELDS`) whose largest value over the
    cases lies below 1/20 of the rotor's first natural frequency at rest: speeds in Hz (the range
    40–100 for 2400–6000 rpm gives nanometre orbits and no error). A warning, not an error:
    slow-roll runs are legitimate, just rare. ``by_field``: :func:`_analysis_speeds`."""
    from rotordesign.analyses.modal import natural_frequencies

    top = {name: float(max(values)) for name, values in by_field.items()}
    if not top:
        return []
    try:
        modes = natural_frequencies(study.model, 0.0, n_modes=1)
    except Exception:  # noqa: BLE001 — a warning only: a model modal cannot solve says so elsewhere
        return []
    if not modes:
        return []
    f1 = modes[0].undamped_hz
    return [
        f"{study.source}: analysis.{name}: every speed is at most {rpm:g} rpm, below 1/{SLOW_ROLL} "
        f"of the rotor's first natural frequency at rest ({f1:.4g} Hz = {60 * f1:.4g} rpm): Hz "
        f"instead of rpm? (× 60: up to {60 * rpm:g} rpm)"
        for name, rpm in top.items()
        if 0 < rpm < 60 * f1 / SLOW_ROLL
    ]


def expand_grid(grid: Any, file: str) -> list[tuple[str, dict[str, Any]]]:
    """(case id, values) of every case: the product of ``product`` lists × the rows of ``zip``."""
    grid = _mapping(grid, file, "grid")
    for key in grid:
        if key not in ("product", "zip"):
            raise InputError(file, join("grid", str(key)), unknown_key(key, ("product", "zip")))
    product = _lists(grid.get("product"), file, "grid.product")
    zipped = _lists(grid.get("zip"), file, "grid.zip")
    lengths = {k: len(v) for k, v in zipped.items()}
    if len(set(lengths.values())) > 1:
        raise InputError(file, "grid.zip", f"lists must have equal lengths, got {lengths}")
    for key in set(product) & set(zipped):
        raise InputError(file, join("grid.zip", key), "also in grid.product; give it once")
    n_zip = next(iter(lengths.values()), 1)
    rows = [{k: v[i] for k, v in zipped.items()} for i in range(n_zip)]
    cases, seen = [], {}
    for combo in itertools.product(*product.values()):
        for row in rows:
            values = dict(zip(product, combo, strict=True)) | row
            case_id = case_id_of(values)
            if case_id in seen:
                raise InputError(file, "grid", f"two cases have the same values {values}")
            seen[case_id] = values
            cases.append((case_id, values))
    return cases


def case_id_of(values: dict[str, Any]) -> str:
    """``{supports.s1.sfd.C: 5.45e-5}`` → ``C=5.45e-05``: the shortest unique path suffixes.

    Values are written with 12 significant digits; values closer than that give one id and are
    reported as duplicate cases by :func:`expand_grid`.
    """
    if not values:
        return "base"
    paths = [[str(p) for p in split_path(k)] for k in values]
    labels = []
    for parts in paths:
        n = 1
        while any(o is not parts and o[-n:] == parts[-n:] for o in paths) and n < len(parts):
            n += 1
        labels.append(".".join(parts[-n:]))
    text = "__".join(f"{lab}={_fmt(v)}" for lab, v in zip(labels, values.values(), strict=True))
    text = re.sub(r"[^A-Za-z0-9.=+_-]", "-", text)
    if len(text) > 120:  # keep paths short; the hash keeps it unique and deterministic
        digest = hashlib.sha1(json.dumps(values, sort_keys=True, default=repr).encode()).hexdigest()
        text = text[:100] + "~" + digest[:10]
    return text


def _fmt(value: Any) -> str:
    if isinstance(value, list | tuple):
        return ",".join(_fmt(v) for v in value)
    if isinstance(value, dict):
        return ",".join(f"{k}-{_fmt(v)}" for k, v in value.items())
    return f"{value:.12g}" if isinstance(value, float) else str(value)


def _grid_sets_model(grid: Any) -> bool:
    """Whether ``grid`` (as written; its errors are reported when it is expanded) has a path
    into the model, not only ``analysis.`` ones."""
    if not isinstance(grid, dict):
        return False
    paths = [k for part in ("product", "zip") if isinstance(grid.get(part), dict)
             for k in grid[part]]  # fmt: skip
    return any(not str(k).startswith(ANALYSIS_PREFIX) for k in paths)


def _check_nodes(outputs: Outputs, model: RotorModel, file: str) -> None:
    names = {s.name for s in model.supports} | {m.name for m in model.masses}
    for i, node in enumerate(outputs.nodes):
        if node not in names:
            have = ", ".join(sorted(names))
            seal = " (a seal is no output node: give its position in analysis.positions)"
            hint = seal if node in {s.name for s in model.seals} else did_you_mean(node, names)
            raise InputError(
                file, join("outputs.nodes", i), f"no support or mass {node!r} ({have}){hint}"
            )


@dataclass
class _RestBlame:
    """Who made a grid case's rest state invalid (ε at rest ≥ 1, not held): the grid case, or
    the overrides in that case (when the model after overrides alone is invalid too), or — the
    model file itself invalid at rest — nobody in the study; the case is named either way."""

    model_raw: Any  # the model file's mapping
    model_path: Path
    study_file: str
    overrides: dict
    base_valid: bool  # the model after overrides alone is valid
    _raw_fails: bool | None = field(default=None, init=False, repr=False)  # computed once

    def __call__(self, case_id: str) -> str:
        if self._raw_fails is None:
            self._raw_fails = _fails(self.model_raw, self.model_path)
        if self._raw_fails:
            return f" (grid case {case_id})"
        how = "grid case" if self.base_valid or not self.overrides else "overrides, in grid case"
        return f" (set by {self.study_file}: {how} {case_id})"


def _build(
    data, model_path: Path, study_file: str, values, case_id, base=(), zipped=(), blame=None
) -> RotorModel:
    """Apply ``values`` and validate; a model error says which study setting caused it (a grid
    case's rest state: ``blame(case_id)``)."""
    base_data = data
    for key, value in values.items():
        where = "overrides" if not case_id else "grid.zip" if key in zipped else "grid.product"
        data = with_value(data, key, value, study_file, join(where, key))
    try:
        return model_from_mapping(data, str(model_path))
    except RestError as e:  # the numbers together (load, stiffness, C): who changed them?
        if case_id and values and blame is not None:
            raise InputError(e.file, e.path, e.reason + blame(case_id)) from None
        if not values or _fails(base_data, model_path):
            raise
        how = f"grid case {case_id}" if case_id else "overrides"
        raise InputError(e.file, e.path, f"{e.reason} (set by {study_file}: {how})") from None
    except InputError as e:
        try:
            err = split_path(e.path) if e.path else []
        except ValueError:
            raise e from None
        for key in list(values) + list(base):
            k = split_path(key)
            if k[: len(err)] == err or err[: len(k)] == k:
                how = f"grid case {case_id}" if key in values and case_id else "overrides"
                raise InputError(
                    e.file, e.path, f"{e.reason} (set by {study_file}: {how})"
                ) from None
        raise


def _fails(data, model_path: Path) -> bool:
    """Whether the model mapping ``data`` is itself invalid (before a study's settings)."""
    try:
        model_from_mapping(data, str(model_path))
    except InputError:
        return True
    return False


def _case_options(module: ModuleType, fields: dict, values: dict, file: str, case_id: str) -> Any:
    if "type" in values:
        raise InputError(file, "grid", "analysis.type cannot vary; write one study per analysis")
    data = apply_overrides(fields, values, file, "grid.analysis")
    try:
        return from_mapping(module.Options, data, file, "analysis")
    except InputError as e:
        raise InputError(e.file, e.path, f"{e.reason} (grid case {case_id})") from None


def _check_against_model(module: ModuleType, options: Any, model: RotorModel, file, case_id):
    """An analysis may define ``check(options, model)``: checks needing the model (names of
    supports, ...), raising ValueError like ``Options.__post_init__`` does."""
    if not hasattr(module, "check"):
        return
    try:
        module.check(options, model)
    except RestError as e:  # the model's numbers together (e.g. not held): a grid case says which
        tail = f" (grid case {case_id})" if case_id else ""
        raise InputError(e.file, e.path, e.reason + tail) from None
    except ValueError as e:
        err = value_error(module.Options, e, file, "analysis")
        tail = f" (grid case {case_id})" if case_id else ""
        raise InputError(err.file, err.path, err.reason + tail) from None


def _mapping(value: Any, file: str, path: str) -> dict[str, Any]:
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise InputError(file, path, f"expected a mapping, got {type(value).__name__}")
    return value


def _lists(value: Any, file: str, path: str) -> dict[str, list]:
    lists = _mapping(value, file, path)
    for key, values in lists.items():
        if not isinstance(values, list) or not values:
            raise InputError(file, join(path, str(key)), "expected a non-empty list of values")
        try:
            split_path(str(key))
        except ValueError as e:
            raise InputError(file, join(path, str(key)), str(e)) from None
    return {str(k): v for k, v in lists.items()}


def options_dict(options: Any) -> dict[str, Any]:
    return dataclasses.asdict(options) if dataclasses.is_dataclass(options) else dict(options)
