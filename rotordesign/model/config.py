"""The rotor model as data: what a model YAML file describes, in SI units.

Frozen dataclasses only; reading YAML (with validation) lives in :mod:`rotordesign.model.yaml_io`,
turning this into matrices in :mod:`rotordesign.model.assembly`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from rotordesign.speed_table import rows_equal


@dataclass(frozen=True)
class Material:
    E: float  # Young's modulus [Pa]
    rho: float  # density [kg/m³]
    name: str = "steel"
    # Timoshenko beams need G or poisson (or both: then G is the shear modulus and ν enters only
    # Cowper's shear coefficient; isotropic: G = E / (2 (1 + ν)))
    G: float | None = None  # shear modulus [Pa]
    poisson: float | None = None  # Poisson's ratio ν [-]

    def shear_modulus(self) -> float:
        """G as given, or E / (2 (1 + ν)); ValueError if the material has neither."""
        if self.G is not None:
            return self.G
        if self.poisson is not None:
            return self.E / (2 * (1 + self.poisson))
        raise ValueError(f"material {self.name!r}: a Timoshenko beam needs G or poisson")

    def poisson_ratio(self) -> float:
        """ν as given, or E / (2G) − 1 (for the shear coefficient)."""
        if self.poisson is not None:
            return self.poisson
        return self.E / (2 * self.shear_modulus()) - 1


@dataclass(frozen=True)
class ShaftSection:
    """A uniform tube of the shaft; sections are laid end to end from x = 0."""

    length: float  # [m]
    outer_radius: float  # [m]
    inner_radius: float = 0.0  # [m]
    material: Material = field(default_factory=lambda: Material(2.1e11, 7850.0))


@dataclass(frozen=True)
class Sleeve:
    """A tube fitted over the shaft from ``start`` (an impeller hub, a shrunk-on sleeve, a layer
    of a ROSS rotor): its mass, rotary inertia and bending stiffness are added to the shaft's
    over its length (a material of negligible E makes it mass only)."""

    start: float  # [m]
    length: float  # [m]
    outer_radius: float  # [m]
    inner_radius: float = 0.0  # [m]
    material: Material = field(default_factory=lambda: Material(2.1e11, 7850.0))


BEAMS = ("euler-bernoulli", "timoshenko")


@dataclass(frozen=True)
class MeshControl:
    max_element_length: float = 0.05  # [m]
    merge_tolerance: float = 3e-3  # [m]: points closer than this share one node


@dataclass(frozen=True)
class PointMass:
    """A concentrated mass (disk, compressor or turbine stage)."""

    name: str
    position: float  # axial position [m]
    m: float  # [kg]
    J_d: float = 0.0  # diametral moment of inertia [kg m²]
    J_p: float = 0.0  # polar moment of inertia [kg m²]


# --- SFD film model and static position (docs/sfd.md) -----------------------------------------
@dataclass(frozen=True)
class SFDRest:
    """Where an SFD's journal sits at rest, given by the designer (one of the two ways):
    ``eccentricity`` (with ``angle_deg``, default: the direction the constant load pushes it)
    places the housing so that the loaded journal rests at that ε; ``offset`` [m] is the
    housing centre from the undeflected shaft axis, and ε at rest follows from the statics."""

    eccentricity: float | None = None  # static ε of the journal in its housing, 0 ≤ ε < 1
    angle_deg: float | None = None  # its direction in the v–w plane, from v towards w [deg]
    offset: tuple[float, float] | None = None  # housing centre (v0, w0) [m]


@dataclass(frozen=True)
class SFD:
    """Short-bearing squeeze film damper: the paper's π-film (SPEC §2) or another film model."""

    mu: float  # oil viscosity [Pa s]
    R: float  # damper radius [m]
    L: float  # land length [m]
    C: float  # radial clearance (oil-film gap) [m]
    film: str = "pi"  # "pi" (fixed limits, the paper's) | "pi_squeeze" | "2pi"
    seal_factor: float = 1.0  # end seals: centred damping with / without seals (1: open ends)
    # at rest: "axis" (housing on the undeflected axis), "centred" (the journal centred in its
    # housing, as a preloaded retainer spring holds it), or SFDRest(eccentricity | offset)
    rest: str | SFDRest = "axis"


Coefficient = float | tuple[float, ...] | None  # one value, a table over `speeds`, or not given
COEFFICIENTS = ("k_vv", "k_ww", "k_vw", "k_wv", "c_vv", "c_ww", "c_vw", "c_wv")


@dataclass(frozen=True, kw_only=True)
class LinearCoefficients:
    """The 2×2 stiffness and damping of a bearing or seal, optionally tabulated over speed.

    ``k_ij`` is the force in direction i per displacement in direction j (v, w the two lateral
    directions; the force on the shaft is −(k u + c u̇)). A direct coefficient not given is the
    isotropic shorthand ``k_b`` (``c_b``) of the item, a cross-coupled one is 0. With ``speeds``
    (the table's spin speeds, strictly increasing [rad/s]; files give ``speed_rpm``) a
    coefficient may be a tuple of one value per speed, interpolated by ``interpolation``
    (:mod:`rotordesign.speed_table`: "pchip" as ROSS, or "linear"). A table of one row, or
    whose rows are all equal, is a constant bearing (:attr:`tabulated` is False): it goes into
    K and C like coefficients written as numbers.
    """

    k_vv: Coefficient = None  # [N/m]
    k_ww: Coefficient = None
    k_vw: Coefficient = None
    k_wv: Coefficient = None
    c_vv: Coefficient = None  # [N s/m]
    c_ww: Coefficient = None
    c_vw: Coefficient = None
    c_wv: Coefficient = None
    speeds: tuple[float, ...] = ()  # [rad/s]
    interpolation: Literal["pchip", "linear"] = "pchip"

    @property
    def has_table(self) -> bool:
        """True if some coefficient is written as a list over ``speeds`` (a tuple)."""
        return any(isinstance(getattr(self, n), tuple) for n in COEFFICIENTS)

    @property
    def tabulated(self) -> bool:
        """True if the coefficients change with the speed: a table whose rows differ. False for
        numbers and for a table of one row or of equal rows (a constant: in K and C). The test
        is :func:`rotordesign.speed_table.rows_equal` on :meth:`matrices`, the same the
        SpeedTables of these matrices use for ``constant``: every bearing and seal is either
        in K and C (not tabulated) or a speed-dependent element (tabulated), never neither."""
        if not self.has_table:
            return False
        k, c = self.matrices()
        return not (rows_equal(k) and rows_equal(c))

    @property
    def isotropic(self) -> bool:
        """True if only the shorthand ``k_b``, ``c_b`` is given (no k_vv, ... at all)."""
        return all(getattr(self, n) is None for n in COEFFICIENTS)

    def matrices(self) -> tuple[np.ndarray, np.ndarray]:
        """(k, c), each (n_speeds, 2, 2): one row per table speed, or one row if constant."""
        n = len(self.speeds) if self.has_table else 1
        out = []
        for kind, shorthand in (("k", self.k_b), ("c", self.c_b)):  # type: ignore[attr-defined]
            table = np.zeros((n, 2, 2))
            for i, a in enumerate("vw"):
                for j, b in enumerate("vw"):
                    value = getattr(self, f"{kind}_{a}{b}")
                    if value is None:
                        value = shorthand if i == j else 0.0
                    table[:, i, j] = value
            out.append(table)
        return out[0], out[1]


@dataclass(frozen=True)
class Support(LinearCoefficients):
    name: str
    position: float  # [m]
    k_b: float = 0.0  # linear stiffness [N/m], both lateral directions (shorthand)
    sfd: SFD | None = None
    k_bnl: float = 0.0  # cubic stiffness [N/m³] (SPEC §3)
    c_b: float = 0.0  # optional linear viscous damping [N s/m], both directions (shorthand)


@dataclass(frozen=True)
class Seal(LinearCoefficients):
    """An annular seal (or any linear element to ground that is not a support), e.g. from ROSS."""

    name: str
    position: float  # [m]
    k_b: float = 0.0  # [N/m] isotropic shorthand
    c_b: float = 0.0  # [N s/m]


@dataclass(frozen=True)
class Unbalance:
    name: str
    position: float  # [m] (resolved from a mass name when the file says `at: <mass>`)
    me: float  # m·e [kg m]
    phase: float = 0.0  # [rad]


@dataclass(frozen=True)
class Damping:
    """Structural damping: Rayleigh C = αM + βK, or modal ζ on the non-rotating free modes."""

    kind: str = "none"  # "none" | "rayleigh" | "modal"
    alpha: float = 0.0  # [1/s]
    beta: float = 0.0  # [s]
    zeta: float = 0.0  # modal damping ratio, every mode
    # Rayleigh's K: "all" (the shaft with the constant bearings and seals) or "shaft" (the shaft
    # alone, ROSS's Rotor(alpha, beta): what import-ross writes)
    stiffness: str = "all"


# --- constant loads (docs/yaml.md) ---------------------------------------------------------------
@dataclass(frozen=True)
class Gravity:
    """Uniform gravity on every mass (shaft and point masses): g along ``direction_deg``."""

    g: float = 9.80665  # [m/s²]
    direction_deg: float = -90.0  # in the v–w plane, from v towards w (−90: along −w)


@dataclass(frozen=True)
class StaticLoad:
    """A constant force at an axial position (e.g. a gear or a preload)."""

    name: str
    position: float  # [m] (resolved from a mass or support name when the file says `at:`)
    F_v: float = 0.0  # [N]
    F_w: float = 0.0  # [N]


@dataclass(frozen=True)
class RotorModel:
    name: str
    sections: tuple[ShaftSection, ...]
    supports: tuple[Support, ...]
    masses: tuple[PointMass, ...] = ()
    unbalances: tuple[Unbalance, ...] = ()
    damping: Damping = Damping()
    mesh: MeshControl = MeshControl()
    description: str = ""
    source: str = ""  # file it was read from, for messages
    seals: tuple[Seal, ...] = ()
    beam: Literal["euler-bernoulli", "timoshenko"] = "euler-bernoulli"  # shaft element theory
    sleeves: tuple[Sleeve, ...] = ()
    gravity: Gravity | None = None  # none: a weightless rotor
    static_loads: tuple[StaticLoad, ...] = ()

    @property
    def length(self) -> float:
        return sum(s.length for s in self.sections)

    def support(self, name: str) -> Support:
        return _by_name(self.supports, name, "support")

    def mass(self, name: str) -> PointMass:
        return _by_name(self.masses, name, "mass")


def _by_name(items, name: str, what: str):
    for item in items:
        if item.name == name:
            return item
    raise KeyError(f"no {what} named {name!r}; have {[i.name for i in items]}")
