"""The one object every solver sees: a second-order system with nonlinear elements.

    M q'' + (C + Ω G) q' + K q = f_ext(t; Ω) + Σ_e B_e f_e(B_eᵀ q, B_eᵀ q', p_e)

* ``M, C, G, K`` are (sparse or dense) n×n matrices; G is the gyroscopic matrix, scaled by the
  spin speed Ω [rad/s].
* ``f_ext`` is a synchronous harmonic load at the excitation frequency ω = Ω,
  ``f_ext = Ω^power (f_cos cos Ωt + f_sin sin Ωt) + f_static`` (power = 2 for unbalance,
  power = 0 for a plain harmonic force such as Duffing's).
* each linear element (:class:`LinearElement`: a bearing, seal or support spring/damper) acts on
  the two local coordinates ``u = Bᵀ q`` of its point, with a 2×2 stiffness k(Ω) and damping
  c(Ω) that may be tabulated over the spin speed; it adds B k Bᵀ to K and B c Bᵀ to C. The
  constant ones are already summed into ``K`` and ``C`` (every solver's fast path sees plain
  matrices); the speed-dependent ones are added by :meth:`SecondOrderSystem.stiffness` and
  :meth:`SecondOrderSystem.damping`. ``linear`` keeps all of them so that the force on the
  casing at a support, Σ (k u + c u̇) − Σ f_nonlinear, can be written once.
* each nonlinear element acts on k *local* coordinates ``u = Bᵀ q`` (a support's v, w — taken
  through the Hermite shape functions where the support sits inside a beam element) and returns its
  force to the global DOFs as ``B f``. Its physics is a :class:`ForceLaw`, written once in
  :mod:`rotordesign.forces` and used by every solver.

Solvers (Newmark, the CasADi integrator, harmonic balance) know this module only, never the rotor.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from functools import cached_property

import casadi as ca
import numpy as np
import scipy.sparse as sp

from rotordesign.speed_table import SpeedTable

Matrix = np.ndarray | sp.spmatrix | sp.sparray


class ModelValidityError(RuntimeError):
    """A state left the range where a force law is valid (e.g. SFD eccentricity ratio ε ≥ 1)."""

    def __init__(self, element: str, measure: str, value: float, limit: float, where: str):
        self.element, self.measure, self.value, self.limit, self.where = (
            element,
            measure,
            value,
            limit,
            where,
        )
        super().__init__(
            f"{element}: {measure} = {value:.6g} reached the model limit {limit:g} {where}; "
            "the force law is not valid there (for an SFD: the journal touches the housing — "
            "increase the clearance C or reduce the unbalance)"
        )


@dataclass(frozen=True)
class ForceLaw:
    """Pointwise physics of one nonlinear element in its k local coordinates.

    ``function(u[k], v[k], p[m]) -> f[k]`` is a CasADi Function (u: displacement, v: velocity,
    p: the law's parameters, symbolic so optimisers can differentiate through them).
    ``measure(u[k], p[m]) -> scalar`` is an optional validity measure (ε for an SFD) that must stay
    below ``measure_limit``. ``static_force=False`` declares f(u, 0) ≡ 0 (a squeeze film carries
    no static load), so the static equilibrium need not evaluate it (:mod:`rotordesign.statics`).
    """

    name: str
    function: ca.Function
    param_names: tuple[str, ...]
    measure: ca.Function | None = None
    measure_name: str = ""
    measure_limit: float = np.inf
    static_force: bool = True

    @property
    def n_local(self) -> int:
        return self.function.size1_in(0)


@dataclass(frozen=True)
class NonlinearElement:
    """A force law placed on the structure: ``u = placementᵀ q``, global force ``placement f``."""

    name: str
    law: ForceLaw
    params: np.ndarray
    placement: np.ndarray  # (n_dof, k), dense: k is 1 or 2
    support: str = ""  # the support it belongs to (for the forces on the casing), if any

    def __post_init__(self) -> None:
        params = np.asarray(self.params, dtype=float).ravel()
        if params.size != len(self.law.param_names):
            raise ValueError(
                f"{self.name}: law {self.law.name!r} takes parameters {self.law.param_names}, "
                f"got {params.size} values"
            )
        placement = np.asarray(self.placement, dtype=float)
        if placement.ndim != 2 or placement.shape[1] != self.law.n_local:
            raise ValueError(
                f"{self.name}: placement must be (n_dof, {self.law.n_local}), got {placement.shape}"
            )
        object.__setattr__(self, "params", params)
        object.__setattr__(self, "placement", placement)

    def param(self, name: str) -> float:
        return float(self.params[self.law.param_names.index(name)])


@dataclass(frozen=True)
class LinearElement:
    """A linear element to ground: force ``−placement (k(Ω) u + c(Ω) u̇)`` on the structure,
    ``u = placementᵀ q`` (for a bearing, seal or support: the two lateral displacements v, w of
    its point).

    ``k[i, j]`` is the force in direction i per displacement in direction j (k_vv, k_vw / k_wv,
    k_ww) [N/m], ``c`` likewise [N s/m]; each is a :class:`SpeedTable` over the spin speed
    (one row, or rows all equal: constant, ``speed_table.rows_equal``). ``support`` names the
    support (or seal) it belongs to.
    """

    name: str
    support: str
    placement: np.ndarray  # (n_dof, k), k = 2 for a bearing
    k: SpeedTable
    c: SpeedTable

    def __post_init__(self) -> None:
        placement = np.asarray(self.placement, dtype=float)
        if placement.ndim != 2 or not 1 <= placement.shape[1] <= 2:
            raise ValueError(
                f"{self.name}: placement must be (n_dof, 2) or (n_dof, 1), got {placement.shape}"
            )
        object.__setattr__(self, "placement", placement)
        n = placement.shape[1]
        for what in ("k", "c"):
            table = getattr(self, what)
            if not isinstance(table, SpeedTable):
                table = SpeedTable.const(table)
                object.__setattr__(self, what, table)
            if table.values.shape[1:] != (n, n):
                raise ValueError(
                    f"{self.name}: {what} must be {n}×{n} (placement {placement.shape}), got "
                    f"{table.values.shape[1:]}"
                )

    @property
    def constant(self) -> bool:
        return self.k.constant and self.c.constant

    def stiffness(self, speed: float) -> np.ndarray:
        """The local stiffness (2×2 for a bearing) at spin speed ``speed`` [rad/s]."""
        return self.k(speed)

    def damping(self, speed: float) -> np.ndarray:
        """The local damping at spin speed ``speed`` [rad/s]."""
        return self.c(speed)

    def to_global(self, local: np.ndarray, like: Matrix) -> Matrix:
        """B a Bᵀ for a local ``a`` (k×k), sparse if ``like`` is (B has few nonzeros)."""
        B = self.placement
        if not (sp.issparse(like)):
            return B @ local @ B.T
        rows = np.flatnonzero(np.any(B != 0, axis=1))
        Br = B[rows]
        block = Br @ local @ Br.T
        r, c = np.meshgrid(rows, rows, indexing="ij")
        n = B.shape[0]
        return sp.csc_matrix((block.ravel(), (r.ravel(), c.ravel())), shape=(n, n))


def summed(linear: tuple[LinearElement, ...], like: Matrix, which: str, speed: float = 0.0):
    """Σ B a Bᵀ over ``linear`` at ``speed``, or None; a = k (``which="k"``), c (``"c"``) or
    their Ω-derivatives (``"dk"``, ``"dc"``)."""
    local_of = {
        "k": lambda e: e.stiffness(speed),
        "c": lambda e: e.damping(speed),
        "dk": lambda e: e.k.derivative(speed),
        "dc": lambda e: e.c.derivative(speed),
    }[which]
    total = None
    for e in linear:
        local = local_of(e)
        part = e.to_global(local, like)
        total = part if total is None else total + part
    return total


@dataclass(frozen=True)
class Excitation:
    """``f_ext(t; Ω) = Ω^power (f_cos cos Ωt + f_sin sin Ωt) + f_static``."""

    f_cos: np.ndarray
    f_sin: np.ndarray
    power: int = 2
    f_static: np.ndarray | None = None

    def amplitude(self, speed: float) -> tuple[np.ndarray, np.ndarray]:
        """Cosine and sine load vectors at spin speed ``speed`` [rad/s]."""
        scale = speed**self.power
        return scale * self.f_cos, scale * self.f_sin

    def __call__(self, t: float, speed: float) -> np.ndarray:
        fc, fs = self.amplitude(speed)
        f = fc * np.cos(speed * t) + fs * np.sin(speed * t)
        return f if self.f_static is None else f + self.f_static


@dataclass(frozen=True)
class SecondOrderSystem:
    M: Matrix
    C: Matrix
    G: Matrix
    K: Matrix
    excitation: Excitation
    nonlinear: tuple[NonlinearElement, ...] = ()
    dof_labels: tuple[str, ...] = field(default=())
    # every linear element; the constant ones are already summed into K and C (see module doc)
    linear: tuple[LinearElement, ...] = ()

    @property
    def n_dof(self) -> int:
        return self.M.shape[0]

    @cached_property
    def speed_dependent(self) -> tuple[LinearElement, ...]:
        """The linear elements whose coefficients change with the spin speed (not in K, C)."""
        return tuple(e for e in self.linear if not e.constant)

    def stiffness(self, speed: float) -> Matrix:
        """Stiffness K + Σ B k(Ω) Bᵀ of the speed-dependent elements at ``speed`` [rad/s]."""
        extra = summed(self.speed_dependent, self.K, "k", speed)
        return self.K if extra is None else self.K + extra

    def at_speed(self, speed: float) -> SecondOrderSystem:
        """This system with the speed-dependent elements frozen at ``speed`` [rad/s] (summed into
        K and C like constant ones): what a solver at one fixed speed (Newmark, the CasADi
        integrator, Floquet stability) needs. Without speed-dependent elements: ``self``."""
        if not self.speed_dependent:
            return self
        frozen = tuple(
            LinearElement(e.name, e.support, e.placement, e.stiffness(speed), e.damping(speed))
            if not e.constant else e
            for e in self.linear
        )  # fmt: skip
        C = self.C + summed(self.speed_dependent, self.C, "c", speed)
        return replace(self, K=self.stiffness(speed), C=C, linear=frozen)

    def stiffness_derivative(self, speed: float) -> Matrix | None:
        """∂K/∂Ω of the speed-dependent elements, or None if there are none."""
        return summed(self.speed_dependent, self.K, "dk", speed)

    def damping_derivative(self, speed: float) -> Matrix | None:
        """∂C/∂Ω of the speed-dependent elements (G excluded), or None if there are none."""
        return summed(self.speed_dependent, self.C, "dc", speed)

    def damping(self, speed: float) -> Matrix:
        """Velocity matrix C + Σ B c(Ω) Bᵀ + Ω G at spin speed ``speed`` [rad/s]."""
        D = self.C + speed * self.G
        extra = summed(self.speed_dependent, self.C, "c", speed)
        return D if extra is None else D + extra

    # --- the nonlinear elements stacked: u_all = B_allᵀ q --------------------------------------
    @cached_property
    def placement(self) -> np.ndarray:
        """All elements' placements side by side, (n_dof, k_total)."""
        if not self.nonlinear:
            return np.zeros((self.n_dof, 0))
        return np.hstack([e.placement for e in self.nonlinear])

    @property
    def n_local(self) -> int:
        return self.placement.shape[1]

    def local_slices(self) -> list[slice]:
        out, start = [], 0
        for e in self.nonlinear:
            out.append(slice(start, start + e.law.n_local))
            start += e.law.n_local
        return out

    def nonlinear_expression(self, u: ca.SX | ca.MX, v: ca.SX | ca.MX, params=None):
        """Stacked local forces f_all(u_all, v_all) as a CasADi expression.

        ``params`` optionally replaces each element's numeric parameters (a list of CasADi
        expressions, one per element), which is how optimisers make C, L or k_bnl symbolic.
        """
        parts = []
        for i, (e, sl) in enumerate(zip(self.nonlinear, self.local_slices(), strict=True)):
            p = e.params if params is None else params[i]
            parts.append(e.law.function(u[sl], v[sl], p))
        return ca.vertcat(*parts) if parts else ca.DM.zeros(0, 1)

    @cached_property
    def local_force(self) -> ca.Function:
        """``(u_all, v_all) -> (f_all, ∂f/∂u, ∂f/∂v)`` with the parameters baked in (SX, AD)."""
        k = self.n_local
        u, v = ca.SX.sym("u", k), ca.SX.sym("v", k)
        f = self.nonlinear_expression(u, v)
        return ca.Function(
            "local_force",
            [u, v],
            [f, ca.jacobian(f, u), ca.jacobian(f, v)],
            ["u", "v"],
            ["f", "dfdu", "dfdv"],
        )

    def measures(self, q: np.ndarray) -> dict[str, np.ndarray]:
        """Validity measure (e.g. ε) of each element over one state (n,) or a batch (n, N)."""
        q2 = np.asarray(q, dtype=float).reshape(self.n_dof, -1)
        out = {}
        for e, sl in zip(self.nonlinear, self.local_slices(), strict=True):
            if e.law.measure is not None:
                u = self.placement[:, sl].T @ q2
                out[e.name] = np.asarray(e.law.measure.map(u.shape[1])(u, e.params)).ravel()
        return out

    def check_validity(self, q: np.ndarray, where: str) -> None:
        """Raise :class:`ModelValidityError` if any element's measure reached its limit.

        ``where`` says when, for the message: e.g. "at t = 0.31 s, 4620 rpm".
        """
        measures = self.measures(q)
        for e in self.nonlinear:
            if e.name not in measures:
                continue
            values = measures[e.name]
            bad = ~np.isfinite(values) | (values >= e.law.measure_limit)
            if np.any(bad):
                value = float(values[bad].max()) if np.any(np.isfinite(values[bad])) else np.nan
                raise ModelValidityError(
                    e.name, e.law.measure_name, value, e.law.measure_limit, where
                )
