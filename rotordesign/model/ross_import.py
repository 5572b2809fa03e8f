"""Rotors saved by ROSS 3.x (``Rotor.save``, TOML) turned into rotordesign model mappings.

ROSS (https://github.com/petrobras/ross) keeps a rotor as one TOML table per element,
``["<Class>_<tag>"]``: shaft elements (length ``L``, left/right inner and outer *diameters*
``idl, odl, idr, odr``, node ``n``, a material {E, G_s, rho}, shear and rotary-inertia flags),
disks (``m, Id, Ip`` at node ``n``), bearings and seals (``kxx, kxy, kyx, kyy, cxx, …`` as lists
over ``speed`` [rad/s], ``interpolation``), point masses. Only lateral DOFs are converted:

==========================  ======================================================================
ROSS                        rotordesign
==========================  ======================================================================
node positions              cumulative element lengths (elements sharing a node ``n`` are layers)
ShaftElement (first at n)   a ``shaft`` section: radii = diameters/2, its material (G = G_s,
                            ν = E/(2G) − 1 for Cowper's κ); ``shear_effects`` → ``beam``
ShaftElement (more at n)    a ``sleeve`` over the same span (ROSS adds the layers' matrices)
DiskElement                 a ``masses`` entry: m, J_d = Id, J_p = Ip at the node
BearingElement              a ``supports`` entry: x → v, y → w (k_vv = kxx, k_vw = kxy, ...),
                            ``speed`` → ``speed_rpm`` (one entry, or every coefficient the same
                            at every speed: numbers, no table), ``interpolation``
SealElement                 a ``seals`` entry, the same coefficients
PointMass                   a ``masses`` entry (mx = my required)
parameters alpha, beta      ``damping: {rayleigh: {alpha, beta, stiffness: shaft}}`` (ROSS
                            applies βK to the rotor without its bearings: so does ``shaft``)
==========================  ======================================================================

Names are the elements' ``tag`` s, case kept (``brgA`` stays ``brgA``); characters other than
letters, digits and ``_`` (blanks, ``.``, ``-``, ...) become ``_`` (``"Disk 0"`` → ``Disk_0``:
names appear in field paths such as ``supports.<name>.k_b`` and in outputs), and a tag used
twice gets ``_2``, ``_3``, ... Speeds are converted to rpm and written as the
shortest decimal that gives back ROSS's stored rad/s to round-off (:func:`rpm_of`):
``1256.6370614359173`` rad/s is ``12000`` rpm, not ``12000.000000000002``.

The mesh reproduces ROSS's nodes (no element longer than the longest ROSS element, merge
tolerance 1 µm). Anything that cannot be converted — tapered elements (taken at their mean
diameters), axial force or torque, elemental damping, bearing mass coefficients, whirl-frequency
tables, linked bearings, unknown element classes — is named in a warning, never dropped silently.
"""

from __future__ import annotations

import math
import re
import tomllib
from collections import Counter
from pathlib import Path
from typing import Any

from rotordesign.errors import InputError
from rotordesign.units import RPM

COEFFICIENT_MAP = {  # ROSS name -> rotordesign name (x → v, y → w)
    "kxx": "k_vv",
    "kyy": "k_ww",
    "kxy": "k_vw",
    "kyx": "k_wv",
    "cxx": "c_vv",
    "cyy": "c_ww",
    "cxy": "c_vw",
    "cyx": "c_wv",
}
BEARING_CLASSES = {
    "BearingElement",
    "BallBearingElement",
    "RollerBearingElement",
    "MagneticBearingElement",
    "CylindricalBearing",
    "BearingFluidFlow",
}
MERGE_TOLERANCE = 1e-6  # [m]: ROSS elements are never this short


ROSS_TABLE = re.compile(r'^\s*\[\s*"?[A-Za-z]*Element_', re.MULTILINE)  # ["ShaftElement_0"]


def ross_hint(path: str | Path) -> str | None:
    """The message for a ROSS rotor file given where a model (YAML) file belongs, or None if
    ``path`` does not look like one (no ROSS ``[<Class>Element_<tag>]`` table at a line's
    start, or not a readable file)."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except (OSError, ValueError):
        return None
    if not ROSS_TABLE.search(text):
        return None
    return (f"this looks like a ROSS rotor file: convert it with `rotordesign import-ross "
            f"{path.name} -o {path.stem}.yaml` and give the YAML file")  # fmt: skip


def rpm_of(speed: float) -> float:
    """ROSS's speed [rad/s] in rpm for the YAML file, without the conversion's round-off: the
    shortest decimal whose rad/s value (``rpm / RPM``, as the model reader converts it) is
    ROSS's stored one to 2 ulp. ``1256.6370614359173`` → ``12000.0`` (the product is
    ``12000.000000000002``, its rad/s 1 ulp off), ``418.87902047863906`` → ``4000.0`` (not
    ``3999.9999999999995``); a speed ROSS stored off a round rpm keeps its digits
    (``418.8790204788`` → ``4000.0000000015366``: 4000 rpm is 1.6e-10 rad/s away from it)."""
    exact = speed * RPM
    for digits in range(1, 18):
        rounded = float(f"{exact:.{digits}g}")
        if abs(rounded / RPM - speed) <= 2 * math.ulp(speed):
            return rounded
    return exact


def read_ross(path: str | Path) -> tuple[dict[str, Any], list[str]]:
    """(model mapping for :func:`rotordesign.model.yaml_io.model_from_mapping`, warnings)."""
    f = str(path)
    try:
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
    except OSError as e:
        raise InputError(f, "", f"cannot read: {e.strerror or e}") from None
    except tomllib.TOMLDecodeError as e:
        raise InputError(f, "", f"not a TOML file: {e}") from None
    if not any(key.startswith("ShaftElement_") for key in data):
        raise InputError(f, "", "no ShaftElement tables: not a rotor saved by ROSS (Rotor.save)")
    return _Converter(f, data).convert(Path(path).stem)


class _Converter:
    def __init__(self, file: str, data: dict[str, Any]):
        self.file, self.data = file, data
        self.warnings: list[str] = []
        self.names: set[str] = set()

    def warn(self, text: str) -> None:
        self.warnings.append(text)

    def convert(self, name: str) -> tuple[dict[str, Any], list[str]]:
        version = self.data.get("ross_version", "unknown")
        if not str(version).startswith("3."):
            self.warn(f"saved by ROSS {version}; the converter was written for ROSS 3.x files")
        groups: dict[str, list[tuple[str, dict]]] = {}
        for key, value in self.data.items():
            if key in ("ross_version", "parameters") or key.startswith("_"):
                continue
            cls = key.split("_", 1)[0]
            if not isinstance(value, dict):
                self.warn(f"{key}: not a table, skipped")
                continue
            groups.setdefault(cls, []).append((key, value))
        shafts = groups.pop("ShaftElement")
        try:
            positions, out = self._shaft(shafts)
        except (KeyError, ValueError) as e:
            raise InputError(
                self.file, "ShaftElement", f"incomplete shaft element data: {e}"
            ) from None
        masses = self._disks(groups.pop("DiskElement", []), positions)
        linked = {  # node → the bearing linked to it (n_link): a support structure
            int(item["n_link"]): key
            for cls in BEARING_CLASSES | {"SealElement"}
            for key, item in groups.get(cls, [])
            if item.get("n_link") is not None
        }
        masses |= self._point_masses(groups.pop("PointMass", []), positions, linked)
        supports, seals = {}, {}
        for cls in sorted(BEARING_CLASSES & set(groups)):
            for key, item in groups.pop(cls):
                self._bearing(key, item, positions, supports, cls)
        for key, item in groups.pop("SealElement", []):
            self._bearing(key, item, positions, seals, "SealElement")
        for cls, items in groups.items():
            self.warn(
                f"{len(items)} {cls} element(s) ({', '.join(k for k, _ in items)}) cannot "
                "be converted (not a shaft, disk, point mass, bearing or seal): left out"
            )
        if not supports:
            raise InputError(self.file, "", "no bearings: rotordesign needs at least one support")
        out["masses"] = masses
        out["supports"] = supports
        if seals:
            out["seals"] = seals
        damping = self._damping(self.data.get("parameters", {}))
        if damping:
            out["damping"] = damping
        description = (
            f"Converted from {Path(self.file).name} (ROSS {version}) by rotordesign import-ross: "
            f"{len(shafts)} shaft elements, {len(masses)} masses, {len(supports)} bearings, "
            f"{len(seals)} seals; lateral DOFs only."
        )
        if self.warnings:
            description += f" {len(self.warnings)} warning(s) at conversion."
        return {"name": name, "description": description, **out}, self.warnings

    # --- shaft -------------------------------------------------------------------------------
    def _shaft(self, shafts: list[tuple[str, dict]]) -> tuple[dict[int, float], dict[str, Any]]:
        by_node: dict[int, list[tuple[str, dict]]] = {}
        for key, e in shafts:
            by_node.setdefault(int(self._number(e, "n", key)), []).append((key, e))
        nodes = sorted(by_node)
        if nodes != list(range(nodes[0], nodes[0] + len(nodes))):
            raise InputError(
                self.file, "", f"shaft elements leave gaps in the node numbers {nodes}"
            )
        positions, x = {}, 0.0
        for n in nodes:
            positions[n] = x
            x += float(by_node[n][0][1]["L"])
        positions[nodes[-1] + 1] = x
        materials = Counter(_material_key(e) for _, e in shafts)
        default = _material(dict(materials.most_common(1)[0][0]))
        sections, sleeves, shear = [], [], Counter()
        for n in nodes:
            for i, (key, e) in enumerate(by_node[n]):
                tube = self._tube(key, e, default)
                shear[bool(e.get("shear_effects", False))] += 1
                if i == 0:
                    sections.append(tube)
                else:
                    sleeves.append({"start": positions[n], **tube})
        if len(shear) > 1:
            self.warn(
                f"shear_effects differ between elements ({shear[True]} on, {shear[False]} "
                "off); rotordesign selects the beam theory per model: timoshenko for all"
            )
        longest = max(float(e["L"]) for _, e in shafts)
        out: dict[str, Any] = {
            "beam": "timoshenko" if shear[True] else "euler-bernoulli",
            "material": default,
            "shaft": sections,
        }
        if sleeves:
            out["sleeves"] = sleeves
        out["mesh"] = {
            "max_element_length": longest * (1 + 1e-9),
            "merge_tolerance": MERGE_TOLERANCE,
        }
        return positions, out

    def _tube(self, key: str, e: dict, default: dict) -> dict[str, Any]:
        idl, odl = self._number(e, "idl", key), self._number(e, "odl", key)
        idr, odr = float(e.get("idr", idl)), float(e.get("odr", odl))
        if (idl, odl) != (idr, odr):
            self.warn(
                f"{key}: tapered element (diameters {odl:g}/{idl:g} → {odr:g}/{idr:g} m) "
                "taken as a uniform tube of the mean diameters"
            )
        for flag, meaning in (("rotary_inertia", "rotary inertia"), ("gyroscopic", "gyroscopic")):
            if not e.get(flag, True):
                self.warn(
                    f"{key}: {flag} = false, but rotordesign always includes the {meaning} "
                    "terms of its shaft elements"
                )
        for field in ("axial_force", "torque"):
            if float(e.get(field, 0) or 0) != 0:
                self.warn(f"{key}: {field} = {e[field]} is not modelled (left out)")
        if float(e.get("alpha", 0) or 0) or float(e.get("beta", 0) or 0):
            self.warn(f"{key}: elemental damping (alpha, beta) is not modelled (left out)")
        method = e.get("shear_method_calc", "cowper")
        if e.get("shear_effects") and method != "cowper":
            self.warn(f"{key}: shear_method_calc = {method!r}; rotordesign uses Cowper's κ")
        tube: dict[str, Any] = {
            "length": self._number(e, "L", key),
            "outer_radius": (odl + odr) / 4,
            "inner_radius": (idl + idr) / 4,
        }
        material = _material(_material_key(e))
        if material != default:
            tube["material"] = material
        return tube

    # --- point elements ----------------------------------------------------------------------
    def _name(self, tag: str) -> str:
        # the tag as written (case kept: names are case-sensitive everywhere, e.g. field
        # paths supports.brgA.k_b); only what a name cannot hold becomes "_"
        base = re.sub(r"[^A-Za-z0-9_]+", "_", str(tag).strip()).strip("_") or "element"
        name, k = base, 2
        while name in self.names:
            name, k = f"{base}_{k}", k + 1
        self.names.add(name)
        return name

    def _position(self, key: str, item: dict, positions: dict[int, float]) -> float:
        n = int(self._number(item, "n", key))
        if n not in positions:
            raise InputError(self.file, key, f"node n = {n} is not a node of the shaft")
        return positions[n]

    def _disks(self, disks, positions) -> dict[str, Any]:
        out = {}
        for key, d in disks:
            out[self._name(d.get("tag", key))] = {
                "position": self._position(key, d, positions),
                "m": self._number(d, "m", key),
                "J_d": float(d.get("Id", 0.0)),
                "J_p": float(d.get("Ip", 0.0)),
            }
        return out

    def _point_masses(self, items, positions, linked: dict[int, str]) -> dict[str, Any]:
        out = {}
        for key, p in items:
            n = int(self._number(p, "n", key))
            if n not in positions and n in linked:  # a pedestal: leaving it out drops a support
                raise InputError(
                    self.file, linked[n], f"linked to node {n} (n_link), where {key} sits off "
                    "the shaft: a support structure (shaft → bearing → that mass → its own "
                    "bearing → ground), which rotordesign does not model (its supports connect "
                    "the shaft to ground); to approximate it, replace the chain by one bearing "
                    "at the shaft node with the series stiffness and damping, and the mass left "
                    "out or put on the shaft"
                )  # fmt: skip
            mx, my = float(p.get("mx", p.get("m", 0.0))), float(p.get("my", p.get("m", 0.0)))
            if mx != my:
                self.warn(
                    f"{key}: anisotropic point mass (mx = {mx:g}, my = {my:g} kg) taken as "
                    f"the mean {0.5 * (mx + my):g} kg"
                )
            if mx + my > 0:
                out[self._name(p.get("tag", key))] = {
                    "position": self._position(key, p, positions),
                    "m": 0.5 * (mx + my),
                }
        return out

    def _bearing(self, key: str, b: dict, positions, into: dict, cls: str) -> None:
        if b.get("n_link") is not None:
            self.warn(
                f"{key}: linked to node {b['n_link']} (a support structure): rotordesign "
                "connects bearings to ground only; left out"
            )
            return
        if "kxx" not in b:
            self.warn(f"{key}: a {cls} without saved coefficients (kxx, ...): left out")
            return
        item: dict[str, Any] = {"position": self._position(key, b, positions)}
        if cls not in ("BearingElement", "SealElement"):
            self.warn(f"{key}: a {cls}; its saved coefficients are taken as a linear bearing")
        speeds = b.get("speed")
        if speeds is None and b.get("frequency") is not None:
            speeds = b["frequency"]
            self.warn(
                f"{key}: coefficients tabulated over the whirl frequency are taken at the "
                "spin speed, as ROSS's run_modal does by default (exact in synchronous analyses; "
                "at each mode's own whirl frequency, ROSS's frequency= option, modes differ)"
            )
        tables = {
            ours: [float(v) for v in _as_list(b.get(theirs, 0.0))]
            for theirs, ours in COEFFICIENT_MAP.items()
        }
        lengths = {len(v) for v in tables.values()}
        if len(lengths) != 1:
            raise InputError(self.file, key, f"coefficient lists of different lengths {lengths}")
        (n,) = lengths
        for mass in ("mxx", "mxy", "myx", "myy"):
            if any(float(v) != 0 for v in _as_list(b.get(mass, 0.0))):
                self.warn(
                    f"{key}: bearing mass coefficients ({mass}, ...) are not modelled (left out)"
                )
                break
        if n == 1 or all(len(set(v)) == 1 for v in tables.values()):  # the same at every speed
            item |= {name: v[0] for name, v in tables.items()}
        else:
            speeds = [float(s) for s in _as_list(speeds)] if speeds is not None else []
            if len(speeds) != n:
                raise InputError(self.file, key, f"{n} coefficient values but {len(speeds)} speeds")
            rpm = [rpm_of(s) for s in speeds]
            if rpm[0] < 0:
                raise InputError(self.file, key, "negative speeds in the coefficient table")
            item["speed_rpm"] = rpm
            item |= {name: (v if len(set(v)) > 1 else v[0]) for name, v in tables.items()}
            item["interpolation"] = str(b.get("interpolation", "pchip"))
        into[self._name(b.get("tag", key))] = item

    def _damping(self, parameters: dict) -> dict | None:
        alpha, beta = float(parameters.get("alpha", 0) or 0), float(parameters.get("beta", 0) or 0)
        if float(parameters.get("default_damping_ratio", 0) or 0) or parameters.get(
            "modal_damping_ratio"
        ):
            self.warn("modal damping ratios of the ROSS rotor are not converted (left out)")
        if alpha or beta:  # ROSS: C = αM + βK of the rotor without its bearings
            return {"rayleigh": {"alpha": alpha, "beta": beta, "stiffness": "shaft"}}
        return None

    def _number(self, item: dict, field: str, key: str) -> float:
        value = item.get(field)
        if (
            isinstance(value, bool)
            or not isinstance(value, int | float)
            or not math.isfinite(value)
        ):
            raise InputError(self.file, f"{key}.{field}", f"expected a number, got {value!r}")
        return float(value)


def _as_list(value) -> list:
    return list(value) if isinstance(value, list | tuple) else [value]


def _material_key(e: dict) -> tuple:
    m = e.get("material") or {}
    return tuple(sorted((k, m[k]) for k in ("name", "E", "G_s", "rho") if k in m))


def _material(key) -> dict[str, Any]:
    m = dict(key)
    missing = [k for k in ("E", "G_s", "rho") if k not in m]
    if missing:
        raise ValueError(f"shaft material {m.get('name', '?')!r} lacks {', '.join(missing)}")
    E, G = float(m["E"]), float(m["G_s"])
    return {
        "name": str(m.get("name", "material")),
        "E": E,
        "rho": float(m["rho"]),
        "G": G,
        "poisson": E / (2 * G) - 1,
    }


def write_model(mapping: dict[str, Any], path: str | Path, source: str, warnings=()) -> None:
    """Write a converted model as YAML (numbers exact: ``repr`` round-trips), with a header
    that names the source and lists the conversion warnings."""
    import yaml

    head = [f"# Converted by `rotordesign import-ross {Path(source).name}` (ROSS rotor file).",
            "# Units SI (speed_rpm in rpm). Check it against ROSS: docs/modal.md."]  # fmt: skip
    head += [f"# warning: {w}" for w in warnings]
    text = yaml.safe_dump(mapping, sort_keys=False, default_flow_style=None, width=100)
    Path(path).write_text("\n".join(head) + "\n" + text)
