"""Harmonic balance residual, condensed exactly onto the nonlinear local coordinates.

At harmonic h the linear structure is the dynamic stiffness
``D_h(Ω) = K − (hΩ)² M + i hΩ (C + Ω G)``; with ``u = Bᵀ q`` the local coordinates of all
nonlinear elements, the exact condensation is

    U_h = H_h(Ω) F_nl,h(U) + U_ext,h(Ω),   H_h = Bᵀ D_h⁻¹ B,   U_ext,h = Bᵀ D_h⁻¹ F_h,

so the unknowns are k_total × (2H+1) Fourier coefficients (layout in :mod:`.fourier`). The
residual ``R = X − H F_nl(X) − U_ext`` is in displacement units. H_h and dH_h/dΩ come from one
sparse LU per harmonic (numeric); F_nl and its Jacobians from the force laws mapped over the
AFT samples (CasADi AD, :mod:`.aft`).
The full response anywhere is recovered as ``q_h = D_h⁻¹ (F_h + B F_nl,h)``.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from rotordesign.casadi_calls import Buffered, mapped
from rotordesign.hb.aft import SampledAFT
from rotordesign.hb.fast_operators import PlaneOperators, RealOperators, fast_operators
from rotordesign.hb.fourier import FourierBasis, aft_expression, basis_matrix
from rotordesign.hb.receptance import LinearStructure
from rotordesign.hb.speed_receptance import SpeedDependentStructure, linear_structure
from rotordesign.statics import has_static_load, rests_on_axis, static_equilibrium
from rotordesign.system import SecondOrderSystem
from rotordesign.units import RPM


class HarmonicBalance:
    """HB of a :class:`SecondOrderSystem` with synchronous excitation at the spin speed Ω.

    ``n_time`` defaults to 8H + 8 samples (alias-free for cubic terms, with margin for the SFD's
    non-polynomial force; raise it for ε near 1 and check with a convergence study).
    """

    def __init__(self, system: SecondOrderSystem, n_harmonics: int = 5, n_time: int | None = None):
        self.system = system
        self.basis = FourierBasis(n_harmonics, n_time or 8 * n_harmonics + 8)
        self.k = system.n_local
        self.B = np.asarray(system.placement, dtype=float)
        self.params = np.concatenate([e.params for e in system.nonlinear] or [np.zeros(0)])
        self._lin = linear_structure(system)  # speed tables: hb/speed_receptance
        self._aft = SampledAFT(system, self.basis)
        self._aft_dense: SampledAFT | None = None  # see sampling_error
        self._eye = np.eye(self.n_unknowns)
        self._measures: dict = {}
        self._sampling: dict[int, np.ndarray] = {}  # n_samples → basis matrix of local_orbit
        self._last_receptance: tuple | None = None  # (speed, with derivative, operators)
        self._recorded_from = self._recorded = None  # see record_outputs
        self._blocks: np.ndarray | None = None  # see _harmonic_blocks
        self._slices = system.local_slices()  # (a CasADi size query per element: kept)
        # the fast operator paths (hb/fast_operators; a SpeedDependentStructure has neither)
        self._fast = fast_operators(self._lin, n_harmonics, self.k)
        self._real_path = isinstance(self._fast, RealOperators)
        self._plane_path = isinstance(self._fast, PlaneOperators)
        # amplitudes from the orbit's mean (its 0th harmonic) unless the rotor rests on the axis
        self.about_mean = not rests_on_axis(system)

    # --- sizes and bookkeeping -------------------------------------------------------------------
    @property
    def n_harmonics(self) -> int:
        return self.basis.n_harmonics

    @property
    def receptance_path(self) -> str:
        """Which linear-structure solver runs (plane split, banded, sparse, speed tables)."""
        return self._lin.path

    @property
    def linear(self) -> LinearStructure | SpeedDependentStructure:
        """The linear structure's D_h solves (the last LU per harmonic kept), for sensitivities."""
        return self._lin

    @property
    def n_unknowns(self) -> int:
        return self.k * self.basis.n_coef

    def param_index(self, element: str, name: str) -> int:
        """Index into the stacked parameter vector ``self.params`` of ``element``'s ``name``."""
        start = 0
        for e in self.system.nonlinear:
            if e.name == element:
                return start + e.law.param_names.index(name)
            start += e.params.size
        raise KeyError(f"no nonlinear element {element!r}")

    # --- the nonlinear part: the AFT (:mod:`.aft`) -------------------------------------------
    def force_samples(self, U, V, P):
        """Stacked element forces at the (k × N) samples U, V with stacked parameters P."""
        parts, start, n = [], 0, U.shape[1]
        for e, sl in zip(self.system.nonlinear, self.system.local_slices(), strict=True):
            p = P[start : start + e.params.size]
            start += e.params.size
            parts.append(e.law.function.map(n)(U[sl, :], V[sl, :], p))
        return ca.vertcat(*parts)

    def aft_expression(self, X, speed, P):
        """Fourier coefficients of F_nl(X) as a CasADi expression (symbolic X, Ω, P allowed)."""
        return aft_expression(
            self.basis, lambda U, V: self.force_samples(U, V, P), X, speed, self.k
        )

    def nonlinear_coefficients(self, x: np.ndarray, speed: float, params=None):
        """(F_nl, ∂F_nl/∂X, ∂F_nl/∂Ω) at coefficients ``x`` and speed [rad/s]."""
        if self.k == 0:
            return np.zeros(0), np.zeros((0, 0)), np.zeros(0)
        return self._aft.coefficients(x, speed, self.params if params is None else params)

    def nonlinear_forces(self, x: np.ndarray, speed: float) -> np.ndarray:
        """F_nl at coefficients ``x`` only (no Jacobians: cheaper), for recovery."""
        return self._aft.forces(x, speed, self.params)

    def sampling_error(self, x: np.ndarray, speed: float, factor: int = 2) -> float:
        """Largest residual change [m] if the AFT sampled ``factor`` × as densely: the aliasing
        error of the solution ``x`` (0 to round-off for polynomial laws with N ≥ (deg+1)H + 1;
        grows for the SFD film as ε → 1, where n_time should be raised)."""
        if self.k == 0:
            return 0.0
        dense = FourierBasis(self.n_harmonics, factor * self.basis.n_time)
        if self._aft_dense is None or self._aft_dense.basis != dense:
            self._aft_dense = SampledAFT(self.system, dense)
        Hop = self.receptance(speed, derivative=False)[0]
        F_dense = self._aft_dense.forces(x, speed, self.params)
        return float(np.max(np.abs(Hop @ (F_dense - self.nonlinear_forces(x, speed)))))

    # --- the linear part: condensed receptances --------------------------------------------------
    def receptance(self, speed: float, derivative: bool = True):
        """Real block operators (H_op, U_ext, dH_op/dΩ, dU_ext/dΩ) on the coefficient vector.

        The last result is kept: Newton at fixed speed (and continuation's constant-speed
        corrector) then factorises the linear structure once per speed, not once per iterate.
        """
        return self._receptance_kept(speed, derivative)[0]

    def _receptance_kept(self, speed: float, derivative: bool):
        """(the operators of :meth:`receptance`, [H_op; dH_op/dΩ] stacked or None), kept."""
        hit = self._last_receptance
        if hit is not None and hit[0] == speed and (hit[1] or not derivative):
            return hit[2]
        if self._plane_path:  # plane split: built directly, the stacked form too (fast_operators)
            *out, stacked = self._fast.operators(self.n_harmonics, speed, self.B, derivative)
            out = tuple(out)
        else:
            out = self._receptance(speed, derivative)
            stacked = np.concatenate([out[0], out[2]]) if derivative else None
        self._last_receptance = (speed, derivative, (out, stacked))
        return out, stacked

    def _receptance(self, speed: float, derivative: bool):
        nc, k, H = self.basis.n_coef, self.k, self.n_harmonics
        if self._real_path:  # small dense model: the real operators in one LU (fast_operators)
            return self._fast.operators(H, speed, self.B, derivative)
        Hop, dHop = np.zeros((nc * k, nc * k)), np.zeros((nc * k, nc * k))
        U, dU = np.zeros(nc * k), np.zeros(nc * k)
        H0, U0, dH0, dU0 = self._lin.harmonic(0, speed, self.B, derivative)
        Hop[:k, :k], U[:k] = H0.real, U0.real
        if derivative:
            dHop[:k, :k], dU[:k] = dH0.real, dU0.real
        if H:
            Hh, Uh, dHh, dUh = self._lin.harmonics(H, speed, self.B, derivative)
            blocks = self._harmonic_blocks()
            Hop.reshape(-1)[blocks] = _real_blocks(Hh)
            U[k:] = np.stack([Uh.real, -Uh.imag], axis=1).ravel()
            if derivative:
                dHop.reshape(-1)[blocks] = _real_blocks(dHh)
                dU[k:] = np.stack([dUh.real, -dUh.imag], axis=1).ravel()
        return Hop, U, dHop, dU

    def _harmonic_blocks(self) -> np.ndarray:
        """Flat indices (H, 2k, 2k) of the harmonics' 2k × 2k blocks in the n × n operators."""
        if self._blocks is None:
            k, H, n = self.k, self.n_harmonics, self.n_unknowns
            start = k + 2 * k * np.arange(H)[:, None, None]
            i = np.arange(2 * k)
            self._blocks = (start + i[:, None]) * n + start + i[None, :]
        return self._blocks

    # --- the residual protocol used by continuation ----------------------------------------------
    def describe(self, speed: float) -> str:
        """The continuation parameter (the spin speed) in messages: rpm, as the user gave it."""
        return f"{speed * RPM:.1f} rpm"

    def residual(self, x: np.ndarray, speed: float, params=None):
        """R(x, Ω), ∂R/∂x, ∂R/∂Ω (displacement units)."""
        (Hop, U, dHop, dU), HdH = self._receptance_kept(speed, True)
        if self.k == 0:
            return x - U, np.eye(x.size), -dU
        FF, J = self._aft.parts(x, speed, self.params if params is None else params)
        n = x.size
        # [H_op; dH_op/dΩ] [F, ∂F/∂Ω]: the four products the residual needs, in one call (the
        # .dot method: ~2 µs less per small product than the @ operator)
        P = HdH.dot(FF.T)
        return x - P[:n, 0] - U, self._eye - Hop.dot(J), -(P[n:, 0] + P[:n, 1] + dU)

    def static_guess(self, speed: float = 0.0) -> np.ndarray:
        """The rotor at rest: c₀ = Bᵀ q₀ of the static equilibrium (with the stiffness at
        ``speed``), no harmonics; zeros for a rotor without a static load."""
        x = np.zeros(self.n_unknowns)
        if self.k and has_static_load(self.system):
            x[: self.k] = self.B.T @ static_equilibrium(self.system, speed, check=False)
        return x

    def linear_guess(self, speed: float) -> np.ndarray:
        """The response with the nonlinear forces switched off: X = U_ext(Ω)."""
        return self.receptance(speed, derivative=False)[1]

    def solve(self, speed: float, x0: np.ndarray | None = None, tol: float = 1e-10, max_iter=50):
        """Damped Newton at fixed speed [rad/s]; checks finiteness and the residual.

        Without ``x0`` it starts from rest (the static equilibrium; its first Newton step is the
        response linearised about it), then from the response with the nonlinear forces off.
        """
        U = self.linear_guess(speed)
        scale = max(float(np.abs(U).max(initial=0.0)), 1e-300)
        starts = [self.static_guess(speed), U] if x0 is None else [np.array(x0, dtype=float)]
        last = np.inf
        for x in starts:
            R = self.residual(x, speed)[0]
            for _ in range(max_iter):
                res = np.linalg.norm(R, np.inf) if np.all(np.isfinite(R)) else np.inf
                if res <= tol * max(scale, np.abs(x).max(initial=0.0)):
                    return x
                J = self.residual(x, speed)[1]
                dx, t = np.linalg.solve(J, -R), 1.0
                while t > 1e-6:  # backtrack on NaN (e.g. ε ≥ 1 inside the step) or a blow-up
                    R_new = self.residual(x + t * dx, speed)[0]
                    if np.all(np.isfinite(R_new)) and np.linalg.norm(R_new, np.inf) < 1e3 * res:
                        break
                    t *= 0.5
                else:
                    break
                x, R = x + t * dx, R_new
            last = min(last, res)
        where = (
            "from rest and from the response with the nonlinear forces off"
            if x0 is None
            else ("from the given start")
        )
        raise RuntimeError(
            f"HB Newton did not converge at {speed * 30 / np.pi:.2f} rpm {where} (best residual "
            f"{last:.3g} m against tolerance {tol * scale:.3g} m): start the speed range where "
            "the orbit is small against the clearances (away from a critical speed), or with a "
            "larger clearance or smaller unbalance"
        )

    # --- sensitivities for optimisers ------------------------------------------------------------
    def param_jacobian(self, x: np.ndarray, speed: float, params=None, Hop=None) -> np.ndarray:
        """∂R/∂P (n_x × n_params) w.r.t. the stacked force-law parameters (AD)."""
        P = self.params if params is None else params
        Hop = self.receptance(speed, derivative=False)[0] if Hop is None else Hop
        return -Hop @ self._aft.param_jacobian(x, speed, P)

    def residual2(self, x: np.ndarray, speed: float, p: float, index: int):
        """R, ∂R/∂x, ∂R/∂Ω, ∂R/∂P[index] with the stacked parameter P[index] set to ``p``."""
        P = self.params.copy()
        P[index] = p
        R, Jx, Jw = self.residual(x, speed, P)
        Jp = self.param_jacobian(x, speed, P, self.receptance(speed)[0])[:, index]
        return R, Jx, Jw, Jp

    def with_parameter(self, element: str, name: str) -> ParameterView:
        """A two-parameter view (speed, one force-law parameter) for fold continuation."""
        return ParameterView(self, self.param_index(element, name))

    def linear_jacobian(self, x, speed, dK=None, dM=None, dC=None, dG=None, df=None):
        """∂R/∂θ for a linear design variable θ given ∂K/∂θ, ∂M/∂θ, ∂C/∂θ, ∂G/∂θ (n × n).

        ``df`` = (∂f_cos/∂θ, ∂f_sin/∂θ) if the unbalance depends on θ. Uses
        ∂H_h = −Bᵀ D⁻¹ ∂D D⁻¹ B and ∂U_h = Bᵀ D⁻¹ (∂F_h − ∂D D⁻¹ F_h).
        """
        F = self.nonlinear_coefficients(x, speed)[0]
        k, out = self.k, np.zeros(self.n_unknowns)
        Fh = self.basis.phasors(F, k)
        for h in range(self.n_harmonics + 1):
            ddH, ddU = self._lin.design_derivative(h, speed, self.B, dK, dM, dC, dG, df)
            r = -(ddH @ Fh[h] + ddU)
            if h == 0:
                out[:k] = r.real
            else:
                out[(2 * h - 1) * k : 2 * h * k], out[2 * h * k : (2 * h + 1) * k] = r.real, -r.imag
        return out

    # --- recovery and post-processing ------------------------------------------------------------
    def record_outputs(self, placement: np.ndarray | None) -> None:
        """Keep, at every speed solved from now on, the transfer to ``placement`` (n × m), so
        that :meth:`response` with this same array needs no further factorisation (``None``:
        stop). ``frc`` records its output locations while it traces the branch."""
        self._recorded_from = placement
        self._recorded = None
        if placement is not None:
            self._recorded = np.asarray(placement, dtype=float).reshape(self.system.n_dof, -1)
        self._lin.record_outputs(self._recorded)

    def response(self, x: np.ndarray, speed: float, placement: np.ndarray) -> np.ndarray:
        """Phasors (H+1 × m) of ``placementᵀ q`` of the full model: q_h = D_h⁻¹ (F_h + B F_nl,h)."""
        P = self._recorded if placement is self._recorded_from else None
        if P is None:
            P = np.asarray(placement, dtype=float).reshape(self.system.n_dof, -1)
        F = self.nonlinear_forces(x, speed) if self.k else np.zeros(0)
        Fh = self.basis.phasors(F, self.k) if self.k else np.zeros((self.n_harmonics + 1, 0))
        return np.stack(
            [self._lin.recover(h, speed, self.B, Fh[h], P) for h in range(self.n_harmonics + 1)]
        )

    def initial_state(self, x: np.ndarray, speed: float) -> tuple[np.ndarray, np.ndarray]:
        """(q, q') of the full model at t = 0 on the HB orbit: a time integrator's start on it."""
        Q = self.response(x, speed, np.eye(self.system.n_dof))  # (H+1, n) phasors
        h = np.arange(Q.shape[0])[:, None]
        return Q.real.sum(axis=0), (1j * h * speed * Q).real.sum(axis=0)

    def responses(self, X: np.ndarray, speeds: np.ndarray, placement: np.ndarray) -> np.ndarray:
        """:meth:`response` of many points (p × H+1 × m); one batched product where the
        transfers were recorded (see :meth:`record_outputs`), a solve per point elsewhere."""
        lin, nc, k = self._lin, self.basis.n_coef, self.k
        if placement is self._recorded_from and k and len(speeds):
            # the fast paths' records (fast_operators), all points at once, if every one is there
            fast = self._fast
            batched = fast.recorded_responses if fast is not None else (lambda *a: None)
            F = np.array([self.nonlinear_forces(x, w) for x, w in zip(X, speeds, strict=True)])
            out = batched(speeds, F, self.n_harmonics, k)
            if out is not None:
                return out
        hits = [[lin.transfer(h, w) for h in range(self.n_harmonics + 1)] for w in speeds]
        if placement is not self._recorded_from or not k or any(None in t for t in hits):
            return np.stack(
                [self.response(x, w, placement) for x, w in zip(X, speeds, strict=True)]
            )
        F = np.array([self.nonlinear_forces(x, w) for x, w in zip(X, speeds, strict=True)])
        c = F.reshape(len(F), nc, k)
        Fh = np.concatenate([c[:, :1], c[:, 1::2] - 1j * c[:, 2::2]], axis=1)  # phasors
        TB = np.array([[t[0] for t in row] for row in hits])  # (p, H+1, m, k)
        TF = np.array([[t[1] for t in row] for row in hits])  # (p, H+1, m)
        return np.einsum("phmk,phk->phm", TB, Fh) + TF

    def local_orbit(self, x: np.ndarray, n_samples: int = 256):
        """Local coordinates u(τ) of every element over one period, (n_samples × k_total)."""
        E = self._sampling.get(n_samples)
        if E is None:
            tau = 2 * np.pi * np.arange(n_samples) / n_samples
            E = self._sampling[n_samples] = basis_matrix(self.n_harmonics, tau)
        return E @ x.reshape(self.basis.n_coef, self.k)

    def max_measures(self, x: np.ndarray, n_samples: int = 256) -> dict[str, float]:
        """Largest validity measure (e.g. ε) over one period, per element that has one.

        Called at every continuation point: the orbit samples are written straight into each
        measure Function's input buffer (its column-major k × n is row-major n × k) and the
        repeated parameters once, when the buffer is made."""
        plan = self._measures.get(n_samples)
        if plan is None:
            E = self._sampling.get(n_samples)
            if E is None:
                tau = 2 * np.pi * np.arange(n_samples) / n_samples
                E = self._sampling[n_samples] = basis_matrix(self.n_harmonics, tau)
            plan = self._measures[n_samples] = [E]
            for e, sl in zip(self.system.nonlinear, self._slices, strict=True):
                if e.law.measure is not None:
                    f = Buffered(mapped(e.law.measure, n_samples))
                    f.views[1][...] = e.params[:, None]  # mapped inputs are repeated
                    plan.append((e.name, sl, f, f.views[0].T))
        coef, out = x.reshape(self.basis.n_coef, self.k), {}
        for name, sl, f, u in plan[1:]:
            np.dot(plan[0], coef[:, sl], out=u)
            f.trigger()
            out[name] = float(f.res[0].max())
        return out

    def mean_measures(self, x: np.ndarray) -> dict[str, float]:
        """Validity measure (e.g. ε) at the orbit's mean position (its 0th harmonic c₀), per
        element that has one: for an SFD, how far the film has lifted the journal at speed."""
        out = {}
        for e, sl in zip(self.system.nonlinear, self._slices, strict=True):
            if e.law.measure is not None:
                out[e.name] = float(e.law.measure(x[: self.k][sl], e.params))
        return out


def _real_blocks(Hh: np.ndarray) -> np.ndarray:
    """The real 2k × 2k form [[Re, Im], [−Im, Re]] of each complex k × k block (H, k, k)."""
    re, im = Hh.real, Hh.imag
    return np.concatenate([np.concatenate([re, im], 2), np.concatenate([-im, re], 2)], 1)


class ParameterView:
    """``residual2(x, Ω, p)`` of a :class:`HarmonicBalance` with one force-law parameter free."""

    def __init__(self, hb: HarmonicBalance, index: int):
        self.hb, self.index = hb, index

    def residual2(self, x: np.ndarray, speed: float, p: float):
        return self.hb.residual2(x, speed, p, self.index)


def orbit_amplitude(phasors: np.ndarray, n_samples: int = 128, about_mean: bool = False) -> float:
    """Shared amplitude definition: max over one period of the orbit radius √(v² + w²), from
    the axis, or with ``about_mean`` from the orbit's mean position (its 0th harmonic: a rotor
    with a static load, ``HarmonicBalance.about_mean``).

    ``phasors`` (H+1 × m): the m directions of one location (2 for a rotor node). Sampled, then
    the best sample refined by Newton on d(r²)/dτ = 0 (exact to round-off).
    """
    return float(orbit_amplitudes(np.asarray(phasors)[None], n_samples, about_mean)[0])


def orbit_amplitudes(
    phasors: np.ndarray, n_samples: int = 128, about_mean: bool = False
) -> np.ndarray:
    """:func:`orbit_amplitude` of a batch (p × H+1 × m) of phasor sets at once, (p,)."""
    P = np.ascontiguousarray(phasors)  # strided complex matmuls take numpy's slow path
    if about_mean:
        P = P.copy()
        P[:, 0] = 0.0
    h = np.arange(P.shape[1])
    tau = 2 * np.pi * np.arange(n_samples) / n_samples

    def derivs(t):  # r², d(r²)/dτ, d²(r²)/dτ² at τ = t (p,)
        e = np.exp(1j * h * t[:, None])[:, None, :]  # (p, 1, H+1)
        s, s1, s2 = ((c @ P)[:, 0, :].real for c in (e, 1j * h * e, -(h**2) * e))
        return (s**2).sum(1), 2 * (s * s1).sum(1), 2 * (s1**2 + s * s2).sum(1)

    r2 = (np.tensordot(P, np.exp(1j * np.outer(tau, h)), ([1], [1])).real ** 2).sum(axis=1)
    t, best = tau[np.argmax(r2, axis=1)], r2.max(axis=1)
    for _ in range(8):
        f, f1, f2 = derivs(t)
        step = (f2 < 0) & (np.abs(f1) > 1e-15 * np.maximum(f, 1e-300))  # a maximum, not there yet
        if not step.any():
            break
        t = np.where(step, t - f1 / np.where(step, f2, 1.0), t)
    return np.sqrt(np.maximum(derivs(t)[0], best))
