"""The force a rotor transmits to its casing at each support, written once for every solver.

At a support with local coordinates u = Bᵀ q (its v, w displacement; u̇ its velocity) the force
the rotor puts on the casing is

    F = Σ_linear (K u + C u̇)  −  Σ_nonlinear f(u, u̇, p)

— the support's linear elements (spring, damper, bearing coefficients K(Ω), C(Ω)) push on the
casing with +K u + C u̇, and each nonlinear element's force on the rotor f (SFD film, cubic
spring) comes back on the casing as −f. At an SFD the film force alone on the housing is −f_sfd
(:meth:`Support.element_forces`).

One definition for every solver's output: :meth:`Support.casing_force` takes (2 × N) samples of
u and u̇ — numpy arrays (time integration, the AFT samples of an HB orbit) or CasADi symbols (an
optimiser's objective or constraint, with the force-law parameters symbolic too). On top:
:func:`periodic_force` (max over a period of |F| and its harmonics, from the displacement
phasors of a periodic solution: HB) and :func:`linear_force_ellipse` (the force ellipse of a
linear complex response).

What counts at a support: its linear elements and, with Rayleigh damping ``C_d = αM + βK``, the
β part of the support spring (``β K_b`` is a damper to ground at that support; the paper
rotor's damping is of this kind). The ``αM`` part and modal damping act on the whole shaft, not
at a support, and go to no support: with them the sum of the support forces no longer balances
the unbalance minus the inertia force exactly (it does with βK, which the tests check).
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from rotordesign.casadi_calls import buffered_map
from rotordesign.system import NonlinearElement

_SYMBOLIC = (ca.SX, ca.MX)


@dataclass(frozen=True)
class LinearPart:
    """A linear element of a support in its two local coordinates: constant 2×2 K and C.

    Any object with ``stiffness(speed)`` and ``damping(speed)`` returning 2×2 matrices (e.g. a
    speed-dependent bearing) can stand in for it.
    """

    K: np.ndarray  # [N/m]
    C: np.ndarray  # [N s/m]

    def stiffness(self, speed: float) -> np.ndarray:
        return self.K

    def damping(self, speed: float) -> np.ndarray:
        return self.C


def isotropic(k: float, c: float) -> LinearPart:
    """A support spring k [N/m] and damper c [N s/m], the same in both lateral directions."""
    return LinearPart(k * np.eye(2), c * np.eye(2))


@dataclass(frozen=True)
class Support:
    """One support: where it sits (u = placementᵀ q), its linear parts, its nonlinear elements.

    Every nonlinear element of a support acts at the support's own point (its placement is the
    support's); :func:`rotor_supports` checks that.
    """

    name: str
    placement: np.ndarray  # (n_dof, 2)
    linear: tuple = ()  # LinearPart-like: .stiffness(speed), .damping(speed)
    elements: tuple[NonlinearElement, ...] = ()

    def casing_force(self, u, v, speed, params: Sequence | None = None):
        """Force on the casing (2 × N) [N] at samples u, u̇ (2 × N, or (2,) for one instant).

        numpy in, numpy out; CasADi in (u, v, speed or ``params`` symbolic), CasADi out.
        ``params`` replaces each element's parameter vector (one entry per element)."""
        F = self.linear_force(u, v, speed, params)
        for f in self.element_forces(u, v, params).values():
            F = F + f
        return F

    def linear_force(self, u, v, speed, params: Sequence | None = None):
        """The linear elements' share Σ (K u + C u̇) of :meth:`casing_force` (2 × N) [N]."""
        u, v, symbolic = _as_samples(u, v, params, speed)
        F = ca.DM.zeros(2, _n_columns(u)) if symbolic else np.zeros((2, _n_columns(u)))
        for part in self.linear:
            K, C = part.stiffness(speed), part.damping(speed)
            F = F + _mul(K, u, symbolic) + _mul(C, v, symbolic)
        return F

    def element_forces(self, u, v, params: Sequence | None = None) -> dict:
        """Each nonlinear element's force on the casing −f(u, u̇, p) (2 × N) [N], by name: at an
        SFD the film force alone on the housing."""
        u, v, symbolic = _as_samples(u, v, params)
        n = _n_columns(u)
        out = {}
        for i, e in enumerate(self.elements):
            p = e.params if params is None else params[i]
            if symbolic:
                out[e.name] = -e.law.function.map(n)(u, v, p)
            else:
                p = np.asarray(p, dtype=float).reshape(-1, 1)  # one column, the same per sample
                out[e.name] = -buffered_map(e.law.function, n)(u, v, p)[0]
        return out

    def measures(self, u) -> dict[str, float]:
        """Largest validity measure (ε for an SFD) over the samples u (2 × N), per element that
        has one."""
        u = np.asarray(u, dtype=float).reshape(2, -1)
        return {e.name: float(np.max(np.asarray(e.law.measure.map(u.shape[1])(u, e.params))))
                for e in self.elements if e.law.measure is not None}  # fmt: skip


def _as_samples(u, v, params, speed=0.0):
    symbolic = any(isinstance(x, _SYMBOLIC) for x in (u, v, speed, *(params or ())))
    if symbolic:
        return u, v, True
    u = np.asarray(u, dtype=float).reshape(2, -1)
    v = np.asarray(v, dtype=float).reshape(2, -1)
    return u, v, False


def _n_columns(u) -> int:
    return int(u.shape[1]) if len(u.shape) > 1 else 1


def _mul(A, x, symbolic: bool):
    if not symbolic:
        return np.asarray(A) @ x
    return ca.mtimes(A if isinstance(A, _SYMBOLIC) else ca.DM(np.asarray(A)), x)


def magnitude(F):
    """|F| per sample (N,) of a (2 × N) force: numpy or CasADi."""
    if isinstance(F, _SYMBOLIC):
        return ca.sqrt(F[0, :] ** 2 + F[1, :] ** 2)
    F = np.asarray(F)
    return np.hypot(F[0], F[1])


# --- periodic solutions (HB) ---------------------------------------------------------------------
@dataclass(frozen=True)
class PeriodicForce:
    """The casing force of one support over one period of a periodic solution."""

    max: float  # max over the period of |F| [N]
    harmonics: np.ndarray  # (H+1,) semi-major axis of each harmonic's force ellipse [N]; h=0: |F_0|
    elements: dict[str, float]  # max over the period of |f| per nonlinear element [N]
    dynamic_max: float = float("nan")  # max over the period of |F − F_0| [N]: without the mean


def samples_from_phasors(phasors: np.ndarray, speed: float, n_samples: int):
    """(u, u̇) samples (2 × N) over one period from displacement phasors (H+1 × 2), u = Re Σ
    U_h e^{ihτ}, τ = Ωt (the layout of :meth:`rotordesign.hb.FourierBasis.phasors`)."""
    P = np.asarray(phasors)
    h = np.arange(P.shape[0])
    E = _exponentials(P.shape[0], n_samples)  # (H+1, N)
    u = (P.T @ E).real
    v = ((1j * h * speed)[:, None] * P).T @ E
    return u, v.real


@functools.lru_cache(maxsize=16)
def _exponentials(n_harmonics_plus_1: int, n_samples: int) -> np.ndarray:
    tau = 2 * np.pi * np.arange(n_samples) / n_samples
    return np.exp(1j * np.outer(np.arange(n_harmonics_plus_1), tau))


def periodic_force(
    support: Support, phasors: np.ndarray, speed: float, n_samples: int = 128
) -> PeriodicForce:
    """:class:`PeriodicForce` of ``support`` on the orbit with displacement phasors
    ``phasors`` (H+1 × 2) at speed [rad/s]: the force laws sampled at ``n_samples`` points of
    the period, the largest |F| refined by a parabola through its neighbours (the SFD force is not
    band-limited but smooth: the refined maximum is within ~1e-6 of the true one at 128 samples,
    :func:`periodic_max`), the harmonics by DFT of the same samples."""
    u, v = samples_from_phasors(phasors, speed, n_samples)
    own = support.element_forces(u, v)
    F = support.linear_force(u, v, speed) + sum(own.values(), np.zeros((2, n_samples)))
    spec = np.fft.rfft(F, axis=1) / n_samples  # F = Re Σ c_h e^{ihτ}, c_h = 2 spec_h (h ≥ 1)
    H = np.asarray(phasors).shape[0] - 1
    c = 2 * spec[:, : H + 1]
    c[:, 0] = spec[:, 0]
    harmonics = linear_ellipse_major(c[0], c[1])
    harmonics[0] = float(np.hypot(c[0, 0].real, c[1, 0].real))
    elements = {n: periodic_max(magnitude(f)) for n, f in own.items()}
    dynamic = periodic_max(magnitude(F - spec[:, :1].real))
    return PeriodicForce(periodic_max(magnitude(F)), harmonics, elements, dynamic)


def periodic_max(values: np.ndarray) -> float:
    """Maximum of a smooth periodic function from uniform samples over one period: the largest
    sample refined by the parabola through it and its two neighbours (error O(Δτ⁴))."""
    g = np.asarray(values, dtype=float)
    k = int(np.argmax(g))
    a, b, c = g[k - 1], g[k], g[(k + 1) % g.size]
    curvature = a - 2 * b + c
    if curvature >= 0:  # flat (a circle's constant |F|) or not a maximum: the sample itself
        return float(b)
    return float(b - (a - c) ** 2 / (8 * curvature))


@dataclass(frozen=True)
class ForceTable:
    """Casing forces along a set of periodic solutions (an HB branch): one row per solution."""

    supports: tuple[str, ...]
    max: np.ndarray  # (n, n_supports) max over the period of |F| [N]
    harmonics: np.ndarray  # (n, n_supports, H+1) force-ellipse semi-major axis per harmonic [N]
    elements: tuple[str, ...]  # every nonlinear element of the supports
    element_max: np.ndarray  # (n, n_elements) max over the period of |f| [N]
    # (n, n_supports) max over the period of |F − F_0| [N]: the force without its mean (under
    # a static load, max |F| includes the support's share of the load)
    dynamic_max: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))


def periodic_forces(
    supports: Sequence[Support], phasors: np.ndarray, speeds: np.ndarray, n_samples: int = 128
) -> ForceTable:
    """:func:`periodic_force` of every support at every solution: ``phasors`` (n, H+1, 2 s) of
    the supports' displacements side by side (support j in columns 2j, 2j + 1), ``speeds``
    (n,) [rad/s]."""
    P = np.asarray(phasors)
    n, H1 = P.shape[0], P.shape[1]
    elements = tuple(e.name for s in supports for e in s.elements)
    mx, harm = np.zeros((n, len(supports))), np.zeros((n, len(supports), H1))
    emax, dyn = np.zeros((n, len(elements))), np.zeros((n, len(supports)))
    for i, w in enumerate(np.asarray(speeds, dtype=float)):
        found = {}
        for j, s in enumerate(supports):
            f = periodic_force(s, P[i, :, 2 * j : 2 * j + 2], float(w), n_samples)
            mx[i, j], harm[i, j], dyn[i, j] = f.max, f.harmonics, f.dynamic_max
            found.update(f.elements)
        emax[i] = [found[e] for e in elements]
    return ForceTable(tuple(s.name for s in supports), mx, harm, elements, emax, dyn)


# --- linear (complex) responses ------------------------------------------------------------------
def linear_ellipse_major(Fv, Fw) -> np.ndarray:
    """Semi-major axis of the ellipse traced by (Re Fv e^{iθ}, Re Fw e^{iθ}): max |F| [N]."""
    Fv, Fw = np.asarray(Fv), np.asarray(Fw)
    mean = np.abs(Fv) ** 2 + np.abs(Fw) ** 2
    return np.sqrt(0.5 * (mean + np.abs(Fv**2 + Fw**2)))


def linear_force_ellipse(support: Support, U: np.ndarray, speeds: np.ndarray) -> np.ndarray:
    """Max over the period of |F| [N] of a linear synchronous response: ``U`` (n_speeds × 2)
    complex support displacements (u = Re U e^{iΩt}) at ``speeds`` [rad/s]; F = (K + iΩC) U
    over the support's linear parts (the linear rotor has no nonlinear elements)."""
    U = np.asarray(U).reshape(-1, 2)
    out = np.zeros(len(U))
    for i, (Ui, w) in enumerate(zip(U, np.asarray(speeds, dtype=float).ravel(), strict=True)):
        F = np.zeros(2, dtype=complex)
        for part in support.linear:
            F += (np.asarray(part.stiffness(w)) + 1j * w * np.asarray(part.damping(w))) @ Ui
        out[i] = linear_ellipse_major(F[0], F[1])
    return out


# --- the supports of a system --------------------------------------------------------------------
def supports_of(system, beta: float = 0.0, rayleigh: set[str] | None = None) -> tuple[Support, ...]:
    """The supports of a :class:`~rotordesign.system.SecondOrderSystem`: its linear and nonlinear
    elements grouped by their ``support`` names, in the order the linear elements come.

    ``beta``: the stiffness-proportional Rayleigh coefficient of the system's damping — it put
    β k of the linear elements named in ``rayleigh`` (None: every constant one) into C, a damper
    at each of those supports (module docstring)."""
    groups: dict[str, dict] = {}
    for e in system.linear:
        if e.placement.shape[1] != 2:
            continue  # not a point of a shaft (a 1-coordinate element): no casing force
        g = groups.setdefault(
            e.support or e.name, {"placement": e.placement, "linear": [], "nl": []}
        )
        g["linear"].append(e)
        if beta and e.constant and (rayleigh is None or e.name in rayleigh):
            g["linear"].append(LinearPart(np.zeros((2, 2)), beta * np.asarray(e.stiffness(0.0))))
    for e in system.nonlinear:
        if e.law.n_local != 2:
            continue  # not a point of the shaft (e.g. a 1-DOF test element): no support force
        g = groups.setdefault(
            e.support or e.name, {"placement": e.placement, "linear": [], "nl": []}
        )
        g["nl"].append(e)
    out = []
    for name, g in groups.items():
        for e in g["linear"] + g["nl"]:
            B = getattr(e, "placement", g["placement"])
            if B.shape != g["placement"].shape or not np.allclose(B, g["placement"]):
                raise ValueError(f"{e.name} does not act at the point of support {name}")
        out.append(Support(name, g["placement"], tuple(g["linear"]), tuple(g["nl"])))
    return tuple(out)


def rotor_supports(model, system) -> tuple[Support, ...]:
    """:func:`supports_of` a rotor's system (``model``: its RotorModel, for the damping: the
    Rayleigh β K of :func:`rotordesign.model.assembly.assemble` took the constant supports' and
    seals' springs in, not the tabulated ones nor the tangents of linearised elements)."""
    d = model.damping
    beta = d.beta if d.kind == "rayleigh" and d.stiffness == "all" else 0.0
    items = tuple(model.supports) + tuple(getattr(model, "seals", ()))
    in_K = {f"{s.name}.linear" for s in items if not getattr(s, "tabulated", False)}
    return supports_of(system, beta, in_K)
