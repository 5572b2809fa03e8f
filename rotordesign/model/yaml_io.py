"""Turn a model YAML file into a validated :class:`RotorModel` (format: docs/yaml.md).

Every problem is one :class:`InputError` ``FILE: field.path: reason``. Files are read by
:func:`rotordesign.strict_yaml.read_yaml` (duplicate keys are errors, ``1e6`` is a number);
dotted-path overrides (studies) are applied to the raw mapping before validation.
"""

from __future__ import annotations

import copy
import dataclasses
import math
import re
from pathlib import Path
from typing import Any, Literal

from rotordesign.errors import InputError, did_you_mean, join, unknown_key
from rotordesign.model import rest as at_rest
from rotordesign.model import yaml_loads
from rotordesign.model.config import (
    BEAMS,
    COEFFICIENTS,
    Damping,
    Material,
    MeshControl,
    PointMass,
    RotorModel,
    Seal,
    ShaftSection,
    Sleeve,
    Support,
    Unbalance,
)
from rotordesign.model.plausibility import SHAFT_LENGTH
from rotordesign.strict_yaml import read_yaml
from rotordesign.typed_mapping import convert, from_mapping
from rotordesign.units import RPM

__all__ = [
    "apply_overrides",
    "load_model",
    "model_from_mapping",
    "read_yaml",
    "split_path",
    "with_value",
]


def load_model(path: str | Path, overrides: dict[str, Any] | None = None) -> RotorModel:
    """Read a model YAML file (format: docs/yaml.md), apply dotted-path ``overrides``, validate."""
    not_a_ross_file(path)
    data = read_yaml(path)
    if overrides:
        data = apply_overrides(data, overrides, str(path), "overrides")
    return model_from_mapping(data, str(path))


def not_a_ross_file(path: str | Path) -> None:
    """InputError with the way to convert it if ``path`` is a ROSS rotor file (TOML), which the
    YAML reader would only call "not a mapping"."""
    from rotordesign.model.ross_import import ross_hint

    hint = ross_hint(path)
    if hint:
        raise InputError(str(path), "", hint)


# --- overrides ---------------------------------------------------------------------------------


def split_path(dotted: str) -> list[str | int]:
    """Split a field path: ``"shaft[1].outer_radius"`` or ``"shaft.1.outer_radius"`` both give
    ``["shaft", 1, "outer_radius"]``."""
    parts: list[str | int] = []
    for part in re.sub(r"\[(\d+)\]", r".\1", dotted).split("."):
        if part == "":
            raise ValueError(f"empty component in field path {dotted!r}")
        parts.append(int(part) if part.isdigit() else part)
    return parts


def apply_overrides(data: Any, overrides: dict[str, Any], file: str, where: str) -> Any:
    """Return a deep copy of ``data`` with each ``dotted.path: value`` set.

    Every key on the way must exist except the last (so a new ``sfd:`` can be added to a support
    but a misspelt support name is an error). ``file``/``where`` name the source for messages.
    """
    data = copy.deepcopy(data) if data is not None else {}
    for dotted, value in overrides.items():
        data = with_value(data, str(dotted), value, file, join(where, str(dotted)))
    return data


def with_value(data: Any, dotted: str, value: Any, file: str, label: str) -> Any:
    """``data`` with ``dotted`` set to (a copy of) ``value``; ``data`` itself is not changed.

    Only the containers on the path are copied, the rest is shared with ``data`` (a study's
    10 000 grid cases then cost a few dicts each, not a deep copy of the model each)."""
    try:
        keys = split_path(dotted)
    except ValueError as e:
        raise InputError(file, label, str(e)) from None

    def replaced(target: Any, depth: int) -> Any:
        key, last = keys[depth], depth == len(keys) - 1
        if isinstance(target, list) and isinstance(key, int):
            if not 0 <= key < len(target):
                raise InputError(file, label, f"index {key} out of range (have {len(target)})")
            new: Any = list(target)
        elif isinstance(target, dict):
            if not last and key not in target:
                have = ", ".join(map(str, target)) or "nothing"
                hint = did_you_mean(key, target)
                raise InputError(file, label, f"no key {key!r} here (have: {have}){hint}")
            new = dict(target)
        else:
            done = ".".join(map(str, keys[:depth])) or "the top level"
            raise InputError(file, label, f"{done} is not a mapping or list")
        new[key] = copy.deepcopy(value) if last else replaced(target[key], depth + 1)
        return new

    return replaced(data if data is not None else {}, 0)


# --- the model mapping -------------------------------------------------------------------------

MAX_ELEMENTS = 5000  # beam elements (20 000 DOFs): 125 times the paper rotor's 40

_TOP = {"name", "description", "material", "shaft", "mesh", "masses", "supports", "unbalance"}
_TOP |= {"damping", "seals", "beam", "sleeves"}
_TOP |= {"gravity", "static_loads"}  # constant loads (rotordesign/model/yaml_loads.py)


def model_from_mapping(data: Any, source: str) -> RotorModel:
    """Validate a model mapping (as read from YAML) and build the :class:`RotorModel`."""
    f = source
    if not isinstance(data, dict):
        not_a_ross_file(f)  # (a study's model: naming a ROSS file)
        raise InputError(f, "", "a model file must be a mapping (name:, shaft:, supports:, ...)")
    for key in data:
        if key not in _TOP:
            raise InputError(f, join("", key), unknown_key(key, _TOP))
    for key in ("name", "shaft", "supports"):
        if key not in data:
            raise InputError(f, key, "missing (required field)")
    name = convert(data["name"], str, f, "name")
    description = convert(data.get("description", ""), str, f, "description")
    default = _material(data.get("material"), f, "material") if "material" in data else None
    sections = _sections(data["shaft"], default, f)
    sleeves = _sections(data.get("sleeves"), default, f, "sleeves", Sleeve)
    beam = convert(data.get("beam", "euler-bernoulli"), Literal[BEAMS], f, "beam")  # type: ignore[valid-type]
    mesh = from_mapping(MeshControl, data.get("mesh"), f, "mesh")
    _positive(mesh.max_element_length, f, "mesh.max_element_length")
    _nonnegative(mesh.merge_tolerance, f, "mesh.merge_tolerance")
    length = sum(s.length for s in sections)
    _check_tubes(sections, sleeves, beam, length, f)
    n_elements = sum(math.ceil(s.length / mesh.max_element_length) for s in sections)
    if n_elements > MAX_ELEMENTS and length > SHAFT_LENGTH:  # the shaft in mm, not the mesh
        i = max(range(len(sections)), key=lambda j: sections[j].length)
        raise InputError(
            f, join(join("shaft", i), "length"), f"{sections[i].length:g} m makes a {length:g} m "
            f"shaft ({n_elements:.3g} elements of at most {mesh.max_element_length:g} m; at most "
            f"{MAX_ELEMENTS}): mm instead of m?"
        )  # fmt: skip
    if n_elements > MAX_ELEMENTS:  # a slip (mm for m) would otherwise hang the assembly
        raise InputError(
            f, "mesh.max_element_length", f"{mesh.max_element_length:g} m gives {n_elements:.3g} "
            f"elements over the {length:g} m shaft; at most {MAX_ELEMENTS} (a unit slip?)"
        )  # fmt: skip
    masses = tuple(_named(PointMass, data.get("masses"), f, "masses"))
    supports = tuple(_named(Support, data.get("supports"), f, "supports", _support_fields))
    seals = tuple(_named(Seal, data.get("seals"), f, "seals", _speed_table(Seal)))
    for m in masses:
        p = join("masses", m.name)
        _positive(m.m, f, join(p, "m"))
        _nonnegative(m.J_d, f, join(p, "J_d"))
        _nonnegative(m.J_p, f, join(p, "J_p"))
        _inside(m.position, length, f, join(p, "position"))
    if not supports:
        raise InputError(f, "supports", "at least one support is needed")
    for s in supports:
        _check_support(s, length, f, join("supports", s.name))
        if s.name in {m.name for m in masses}:  # outputs name locations; keep names unique
            raise InputError(f, join("supports", s.name), "duplicate name: a mass has it too")
    for s in seals:
        p = join("seals", s.name)
        _inside(s.position, length, f, join(p, "position"))
        _check_coefficients(s, f, p)
        if s.name in {m.name for m in masses} | {t.name for t in supports}:
            raise InputError(f, p, "duplicate name: a mass or support has it too")
    unbalances = tuple(_unbalances(data.get("unbalance"), masses, length, f))
    named = {m.name: m.position for m in masses} | {s.name: s.position for s in supports}
    static_loads = tuple(yaml_loads.static_loads(data.get("static_loads"), named, length, f))
    model = RotorModel(
        name=name,
        sections=tuple(sections),
        supports=supports,
        masses=masses,
        unbalances=unbalances,
        damping=_damping(data.get("damping"), f),
        mesh=mesh,
        description=description,
        source=source,
        seals=seals,
        beam=beam,
        sleeves=tuple(sleeves),
        gravity=yaml_loads.gravity(data.get("gravity"), f),
        static_loads=static_loads,
    )
    at_rest.check_held(model)  # a static load the supports cannot hold
    if at_rest.can_rest_on_housing(model):  # ε at rest from the statics (docs/sfd.md)
        at_rest.check_rest(model)
    return model


def _check_tubes(sections, sleeves, beam: str, length: float, f: str) -> None:
    """Sleeves inside the shaft; a Timoshenko shaft's materials say how they shear."""
    for i, s in enumerate(sleeves):
        if s.start < 0 or s.start + s.length > length * (1 + 1e-12):
            end = s.start + s.length
            reason = f"spans {s.start:g} … {end:g} m, outside the shaft (0 … {length:g} m)"
            raise InputError(f, join("sleeves", i), reason)
    if beam != "timoshenko":
        return
    tubes = [("shaft", i, s) for i, s in enumerate(sections)]
    tubes += [("sleeves", i, s) for i, s in enumerate(sleeves)]
    for key, i, s in tubes:
        if s.material.G is None and s.material.poisson is None:
            reason = "beam: timoshenko needs the shear modulus G or the Poisson ratio poisson"
            raise InputError(f, join(join(key, i), "material"), reason)


def _material(value: Any, f: str, path: str) -> Material:
    material = from_mapping(Material, value, f, path)
    _positive(material.E, f, join(path, "E"))
    _positive(material.rho, f, join(path, "rho"))
    if material.G is not None:
        _positive(material.G, f, join(path, "G"))
    if material.poisson is not None and not -1 < material.poisson < 0.5:
        raise InputError(
            f, join(path, "poisson"), f"must lie in (−1, 0.5), got {material.poisson:g}"
        )
    return material


def _sections(value: Any, default: Material | None, f: str, key: str = "shaft", cls=ShaftSection):
    """The shaft's sections (or, with ``key="sleeves"``, the sleeves) with their materials."""
    if key == "sleeves" and value is None:
        return []
    if not isinstance(value, list) or (not value and key == "shaft"):
        what = "sections {length, outer_radius}" if key == "shaft" else "sleeves {start, ...}"
        raise InputError(f, key, f"expected a non-empty list of {what}")
    sections = []
    for i, item in enumerate(value):
        p = join(key, i)
        if isinstance(item, dict) and "material" in item:
            material = _material(item["material"], f, join(p, "material"))
        elif default is not None:
            material = default
        else:
            raise InputError(f, join(p, "material"), "missing (and no top-level material)")
        rest = (
            {k: v for k, v in item.items() if k != "material"} if isinstance(item, dict) else item
        )
        section = from_mapping(cls, rest, f, p, fixed={"material": material})
        _positive(section.length, f, join(p, "length"))
        _positive(section.outer_radius, f, join(p, "outer_radius"))
        _nonnegative(section.inner_radius, f, join(p, "inner_radius"))
        if section.inner_radius >= section.outer_radius:
            raise InputError(
                f,
                join(p, "inner_radius"),
                f"must be less than outer_radius ({section.inner_radius:g} ≥ "
                f"{section.outer_radius:g} m)",
            )
        sections.append(section)
    return sections


def _named(cls: type, value: Any, f: str, path: str, prepare=None) -> list:
    """Items given as ``name: {fields}``; the mapping key becomes the item's name.

    ``prepare(item, f, path) -> (item, fixed)`` may take fields out of an item that the file
    writes in other units (``speed_rpm``) and return them converted, as fixed fields."""
    if value is None:
        return []
    if not isinstance(value, dict):
        raise InputError(
            f, path, f"expected a mapping name → {{fields}}, got {type(value).__name__}"
        )
    out = []
    for k, v in value.items():
        name = str(k)
        if not name or not name.isprintable() or name.isdigit() or set(name) & set(".[]"):
            raise InputError(
                f, join(path, name), "not a usable name: it names the item in field paths "
                f"such as {path}.<name> and in outputs (no '.', '[' or ']', not only digits)"
            )  # fmt: skip
        fixed = {"name": name}
        if prepare is not None:
            v, more = prepare(v, f, join(path, str(k)))
            fixed |= more
        out.append(from_mapping(cls, v, f, join(path, str(k)), fixed=fixed))
    return out


def _speed_table(cls: type):
    """``prepare`` for a bearing or seal: ``speed_rpm: [...]`` → the fixed field ``speeds``
    [rad/s]; unknown keys are reported against the keys a file may write."""
    allowed = {f.name for f in dataclasses.fields(cls)} - {"name", "speeds"} | {"speed_rpm"}

    def prepare(item: Any, f: str, path: str) -> tuple[Any, dict]:
        if not isinstance(item, dict):
            return item, {}
        for key in item:
            if key not in allowed:
                raise InputError(f, join(path, str(key)), unknown_key(key, allowed))
        if "speed_rpm" not in item:
            for short in ("k_b", "c_b"):
                if isinstance(item.get(short), list):
                    raise InputError(f, join(path, short), "a list of values needs speed_rpm: "
                                     "[...] (the speeds they belong to)")  # fmt: skip
            return item, {"speeds": ()}
        at = join(path, "speed_rpm")
        rpm = convert(item["speed_rpm"], tuple[float, ...], f, at)
        if not rpm:
            raise InputError(f, at, "expected a non-empty list of speeds [rpm]")
        if any(b <= a for a, b in zip(rpm[:-1], rpm[1:], strict=True)):
            raise InputError(f, at, f"must be strictly increasing, got {list(rpm)}")
        if rpm[0] < 0:
            raise InputError(f, at, f"speeds must be ≥ 0 rpm, got {rpm[0]:g}")
        rest = {k: v for k, v in item.items() if k != "speed_rpm"}
        for short, direct in (("k_b", ("k_vv", "k_ww")), ("c_b", ("c_vv", "c_ww"))):
            if isinstance(rest.get(short), list):  # the shorthand as a table: both directions
                values = convert(rest[short], tuple[float, ...], f, join(path, short))
                if len(values) != len(rpm):
                    raise InputError(f, join(path, short), f"expected {len(rpm)} values (one "
                                     f"per speed_rpm), got {len(values)}")  # fmt: skip
                for name in direct:  # a direct coefficient written beside it wins, as always
                    rest.setdefault(name, list(values))
                rest[short] = 0.0
        return rest, {"speeds": tuple(x / RPM for x in rpm)}

    return prepare


def _support_fields(item: Any, f: str, path: str) -> tuple[Any, dict]:
    """A support's stiffness must be written (``k_b: 0`` for none): forgetting it is a mistake.
    An unknown key is reported first: ``kb: 1e8`` is a typo of k_b, not a missing k_b."""
    prepare = _speed_table(Support)
    if isinstance(item, dict) and "k_b" not in item and not {"k_vv", "k_ww"} <= set(item):
        prepare(item, f, path)  # raises on an unknown key, with "did you mean"
        raise InputError(f, join(path, "k_b"), "missing (required field; or give k_vv and k_ww)")
    return prepare(item, f, path)


def _check_coefficients(s, f: str, p: str) -> None:
    """k_b/c_b ≥ 0; k_vv, ... a number, or with ``speed_rpm`` a list of one number per speed."""
    _nonnegative(s.k_b, f, join(p, "k_b"), "a negative stiffness")
    _nonnegative(s.c_b, f, join(p, "c_b"), "a negative damping")
    n = len(s.speeds)
    for name in COEFFICIENTS:
        value = getattr(s, name)
        if isinstance(value, tuple):
            if n == 0:
                raise InputError(f, join(p, name), "a list of values needs speed_rpm: [...] "
                                 "(the speeds they belong to)")  # fmt: skip
            if len(value) != n:
                raise InputError(f, join(p, name), f"expected {n} values (one per speed_rpm), "
                                 f"got {len(value)}")  # fmt: skip
    if n and not s.has_table:
        raise InputError(f, join(p, "speed_rpm"), "given, but no coefficient is a list over it")


def _check_support(s: Support, length: float, f: str, p: str) -> None:
    _inside(s.position, length, f, join(p, "position"))
    _check_coefficients(s, f, p)
    _nonnegative(s.k_bnl, f, join(p, "k_bnl"), "a negative (softening) cubic stiffness")
    if s.sfd is not None:
        for field in ("mu", "R", "L", "C"):
            _positive(getattr(s.sfd, field), f, join(join(p, "sfd"), field))
        yaml_loads.check_sfd(s.sfd, f, join(p, "sfd"))


def _unbalances(value: Any, masses, length: float, f: str) -> list[Unbalance]:
    if value is None:
        return []
    if not isinstance(value, dict):
        raise InputError(f, "unbalance", "expected a mapping name → {at | position, me, phase_deg}")
    by_name = {m.name: m for m in masses}
    result = []
    for key, item in value.items():
        p = join("unbalance", str(key))
        if not isinstance(item, dict):
            raise InputError(f, p, "expected a mapping {at | position, me, phase_deg}")
        allowed = {"at", "position", "me", "phase_deg"}
        for k in item:
            if k not in allowed:
                raise InputError(f, join(p, str(k)), unknown_key(k, allowed))
        if ("at" in item) == ("position" in item):
            raise InputError(f, p, "give exactly one of `at: <mass name>` or `position: <m>`")
        if "at" in item:
            at = convert(item["at"], str, f, join(p, "at"))
            if at not in by_name:
                raise InputError(
                    f, join(p, "at"), f"no mass named {at!r} (have: {', '.join(by_name) or 'none'})"
                )
            position = by_name[at].position
        else:
            position = convert(item["position"], float, f, join(p, "position"))
            _inside(position, length, f, join(p, "position"))
        if "me" not in item:
            raise InputError(f, join(p, "me"), "missing (required field)")
        me = convert(item["me"], float, f, join(p, "me"))
        _positive(me, f, join(p, "me"))  # an unbalance of nothing is a mistake, not a default
        phase = convert(item.get("phase_deg", 0.0), float, f, join(p, "phase_deg"))
        result.append(Unbalance(str(key), position, me, math.radians(phase)))
    return result


def _damping(value: Any, f: str) -> Damping:
    if value is None or value == "none":
        return Damping()
    kinds = {"rayleigh": ("alpha", "beta"), "modal": ("zeta",)}
    if not isinstance(value, dict) or len(value) != 1:
        raise InputError(
            f, "damping", "expected {rayleigh: {alpha, beta}}, {modal: {zeta}} or none"
        )
    ((kind, params),) = value.items()
    if kind not in kinds:
        raise InputError(
            f, join("damping", str(kind)), "unknown damping kind (use rayleigh or modal)"
        )
    p = join("damping", kind)
    if not isinstance(params, dict):
        raise InputError(f, p, f"expected a mapping of {', '.join(kinds[kind])}")
    optional = ("stiffness",) if kind == "rayleigh" else ()
    for k in params:
        if k not in kinds[kind] + optional:
            raise InputError(f, join(p, str(k)), unknown_key(k, kinds[kind] + optional))
    values: dict[str, Any] = {}
    if "stiffness" in params:
        values["stiffness"] = convert(params["stiffness"], Literal["all", "shaft"], f,
                                      join(p, "stiffness"))  # fmt: skip
    for k in kinds[kind]:
        if k not in params:
            raise InputError(f, join(p, k), "missing (required field)")
        values[k] = convert(params[k], float, f, join(p, k))
        _nonnegative(values[k], f, join(p, k))
    if kind == "modal" and values["zeta"] >= 1.0:
        raise InputError(f, join(p, "zeta"), f"must be < 1 (got {values['zeta']:g})")
    return Damping(kind=kind, **values)


def _positive(value: float, f: str, path: str) -> None:
    if not value > 0:
        raise InputError(f, path, f"must be > 0 (got {value:g})")


def _nonnegative(value: float, f: str, path: str, what: str = "a negative value") -> None:
    if value < 0:
        raise InputError(f, path, f"must be ≥ 0 (got {value:g}: {what} is not allowed)")


def _inside(x: float, length: float, f: str, path: str) -> None:
    if not 0.0 <= x <= length:
        raise InputError(f, path, f"{x:g} m is outside the shaft (0 … {length:g} m)")
