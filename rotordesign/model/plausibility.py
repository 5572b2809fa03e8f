"""Plausibility of a valid model: numbers that are allowed but look like a units slip.

A clearance written in mm (``C: 0.1`` beside ``R: 0.04``), radii in mm (a 7.8e6 kg rotor) or a
density in g/cm³ give a model that validates and runs, and results that are nonsense. These
checks say so as *warnings*: each range below holds every machine the tool is meant for with
a wide margin, so a warning means "look at this number", never "this is wrong". ``rotordesign
check`` lists them and ``rotordesign run`` prints them before any case starts.
"""

from __future__ import annotations

import math

from rotordesign.errors import join
from rotordesign.model.config import SFD, RotorModel

# (low, high) of what is plausible, SI units, and what the number is compared with
DENSITY = (500.0, 25_000.0)  # kg/m³: wood … osmium (steel 7850)
YOUNGS_MODULUS = (1e8, 1.2e12)  # Pa: polymers … diamond (steel 2.1e11)
CLEARANCE_RATIO = (1e-4, 1e-2)  # SFD C/R: 0.1 … 10 per mille (the paper's 0.4 … 2.4)
VISCOSITY = (1e-5, 10.0)  # Pa s: the paper's weak-film studies (3e-5) … heavy gear oil
SFD_L_OVER_D = 0.5  # the short-bearing π-film assumes L/D well below 1
SUPPORT_STIFFNESS = (1e3, 1e12)  # N/m: 1 N/mm … stiffer than any bearing (a pin stand-in)
TOTAL_MASS = 1e6  # kg: a 1000 t rotor is heavier than any machine's
SHAFT_RADIUS = 2.0  # m
SHAFT_LENGTH = 50.0  # m
ECCENTRICITY = 1e-3  # m: me / total mass (ISO 1940 G 2.5 at 3000 rpm is 8 µm)
GRAVITY = 100.0  # m/s²: 10 g (Earth 9.81)


def total_mass(model: RotorModel) -> tuple[float, float]:
    """(total, shaft) mass [kg]: shaft tubes π (r_o² − r_i²) L ρ (sections and sleeves) plus
    the point masses."""
    shaft = sum(
        math.pi * (s.outer_radius**2 - s.inner_radius**2) * s.length * s.material.rho
        for s in model.sections + model.sleeves
    )
    return shaft + sum(m.m for m in model.masses), shaft


def plausibility_warnings(model: RotorModel, data: dict | None = None) -> list[str]:
    """One ``FILE: field.path: what looks wrong`` line per implausible number of ``model``,
    at the key the file wrote: ``data`` (the model mapping as read) tells a section's own
    material from the top-level one, which is then reported once at ``material.*``."""
    found: list[tuple[str, str]] = []
    total, shaft = total_mass(model)
    weighs = f"the rotor weighs {total:.3g} kg"  # named beside every shaft size: the slip shows
    for i, s in enumerate(model.sections):
        p = join("shaft", i)
        m = join(p, "material") if _own_material(data, i) else "material"
        rho, E = s.material.rho, s.material.E
        if not DENSITY[0] <= rho <= DENSITY[1]:
            why = f"density {rho:g} kg/m³ is outside {_range(DENSITY)} kg/m³"
            found.append((join(m, "rho"), why + " (steel 7850; g/cm³, not kg/m³?)"))
        if not YOUNGS_MODULUS[0] <= E <= YOUNGS_MODULUS[1]:
            why = f"Young's modulus {E:g} Pa is outside {_range(YOUNGS_MODULUS)} Pa"
            found.append((join(m, "E"), why + " (steel 2.1e11; GPa or MPa, not Pa?)"))
        if s.outer_radius > SHAFT_RADIUS:
            why = f"a shaft radius of {s.outer_radius:g} m, above {SHAFT_RADIUS:g} m"
            found.append((join(p, "outer_radius"), why + f" ({weighs}; mm instead of m?)"))
    if model.length > SHAFT_LENGTH:
        why = f"the shaft is {model.length:g} m long, above {SHAFT_LENGTH:g} m"
        found.append(("shaft", why + f" ({weighs}; mm, not m?)"))
    mesh = model.mesh.max_element_length
    if mesh > model.length:
        why = (f"{mesh:g} m is longer than the shaft ({model.length:g} m): elements only "
               "between sections, masses and supports, the shaft's own modes coarse "
               "(mm, not m?)")  # fmt: skip
        found.append(("mesh.max_element_length", why))
    for s in model.supports:
        p = join("supports", s.name)
        k, _ = s.matrices()
        for key, j in (("k_vv", 0), ("k_ww", 1)):
            direct = float(abs(k[:, j, j]).max())
            if direct > 0 and not SUPPORT_STIFFNESS[0] <= direct <= SUPPORT_STIFFNESS[1]:
                why = f"support stiffness {direct:g} N/m is outside {_range(SUPPORT_STIFFNESS)} N/m"
                hint = (
                    " (N/mm, not N/m?)" if direct < SUPPORT_STIFFNESS[0] else " (a pin stand-in?)"
                )
                written = key if getattr(s, key) is not None else "k_b"  # the key in the file
                found.append((join(p, written), why + hint))
        if s.sfd is not None:
            found += _sfd(s.sfd, join(p, "sfd"))
    for item in model.supports:  # (a seal's direct stiffness may be negative: not flagged)
        found += _table_at_rest(item, join("supports", item.name))
    for m in model.masses:
        p = join("masses", m.name)
        if m.J_d > 0 and m.J_p > 2.02 * m.J_d:  # perpendicular-axis theorem (1 % for rounding)
            why = (
                f"J_p = {m.J_p:g} kg m² is above 2 J_d = {2 * m.J_d:g} kg m², which no rigid body "
                "has (J_p ≤ 2 J_d; a thin disk has J_p = 2 J_d): J_d and J_p swapped?"
            )
            found.append((join(p, "J_p"), why))
        radius = math.sqrt(2 * m.J_p / m.m) if m.m > 0 else 0.0  # a disk's: J_p = m R² / 2
        if radius > SHAFT_RADIUS:
            why = (f"J_p = {m.J_p:g} kg m² for {m.m:g} kg is a disk of radius {radius:.3g} m, "
                   f"above {SHAFT_RADIUS:g} m (kg cm² or kg mm², not kg m²?)")  # fmt: skip
            found.append((join(p, "J_p"), why))
    if total > TOTAL_MASS:
        why = f"{weighs} (shaft {shaft:.3g} kg), more than any machine's"
        found.append(("shaft", why + f" ({TOTAL_MASS:g} kg): radii or lengths in mm, not m?"))
    for u in model.unbalances:
        offset = u.me / total if total > 0 else 0.0
        if offset > ECCENTRICITY:
            why = (
                f"me = {u.me:g} kg m moves the mass centre of the {total:.3g} kg rotor by "
                f"{offset * 1e3:.3g} mm, above {ECCENTRICITY * 1e3:g} mm (g mm, not kg m?)"
            )
            found.append((join(join("unbalance", u.name), "me"), why))
    if model.gravity is not None and model.gravity.g > GRAVITY:
        why = f"g = {model.gravity.g:g} m/s² is above {GRAVITY:g} m/s² (Earth 9.81; mm/s²?)"
        found.append(("gravity.g", why))
    where = model.source or model.name
    lines = [f"{where}: {path}: {text}" for path, text in found]
    return list(dict.fromkeys(lines))  # the top-level material once, not once per section


def _own_material(data: dict | None, i: int) -> bool:
    """Whether shaft section ``i`` wrote its own ``material`` (True without ``data``)."""
    if not isinstance(data, dict) or "material" not in data:
        return True
    shaft = data.get("shaft")
    item = shaft[i] if isinstance(shaft, list) and i < len(shaft) else None
    return isinstance(item, dict) and "material" in item


def _table_at_rest(item, p: str) -> list[tuple[str, str]]:
    """A bearing table over speed that starts above 0 rpm is extrapolated from its end slope
    below its first speed (as ROSS does): a direct stiffness that comes out negative at rest
    makes the statics and the 0-rpm modes of a rotor that is not there (a stiffening
    tilting-pad table)."""
    from rotordesign.speed_table import SpeedTable
    from rotordesign.units import RPM

    if not item.tabulated or item.speeds[0] <= 0:
        return []
    k = SpeedTable(item.speeds, item.matrices()[0], item.interpolation)(0.0)
    found = []
    for key, j in (("k_vv", 0), ("k_ww", 1)):
        if k[j, j] < 0:
            written = key if getattr(item, key) is not None else "k_b"
            why = (f"the table starts at {item.speeds[0] * RPM:g} rpm and extrapolates to "
                   f"{k[j, j]:.3g} N/m at rest: a negative stiffness in the statics and the "
                   "0-rpm modes (add a row at 0 rpm)")  # fmt: skip
            found.append((join(p, written), why))
    return found


def _sfd(sfd: SFD, p: str) -> list[tuple[str, str]]:
    found = []
    if not CLEARANCE_RATIO[0] <= sfd.C / sfd.R <= CLEARANCE_RATIO[1]:
        why = f"C/R = {sfd.C / sfd.R:.3g} is outside {_range(CLEARANCE_RATIO)}"
        found.append((join(p, "C"), why + f" (C = {sfd.C:g} m, R = {sfd.R:g} m; a unit slip?)"))
    if not VISCOSITY[0] <= sfd.mu <= VISCOSITY[1]:
        why = f"oil viscosity {sfd.mu:g} Pa s is outside {_range(VISCOSITY)} Pa s"
        found.append((join(p, "mu"), why + " (cP or mPa s instead of Pa s?)"))
    for key in ("R", "L"):
        if getattr(sfd, key) > SHAFT_RADIUS:
            why = f"{key} = {getattr(sfd, key):g} m, above {SHAFT_RADIUS:g} m (mm instead of m?)"
            found.append((join(p, key), why))
    if sfd.L / (2 * sfd.R) > SFD_L_OVER_D:
        why = f"L/D = {sfd.L / (2 * sfd.R):.3g} is above {SFD_L_OVER_D:g}"
        found.append((join(p, "L"), why + ": the short-bearing π-film assumes a short damper"))
    return found


def _range(bounds: tuple[float, float]) -> str:
    return f"{bounds[0]:g} … {bounds[1]:g}"
