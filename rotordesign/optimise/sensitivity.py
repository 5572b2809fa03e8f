"""Exact derivatives of the HB residual and of an orbit amplitude at one HB solution.

At harmonic h the full response is q_h = D_h⁻¹ (F_h + B F_nl,h(x)), and the HB residual of
:mod:`rotordesign.hb.residual` is, in phasor form, simply R_h = X_h − Bᵀ q_h. So for a design
variable p_i (with ∂D_h, ∂B, ∂F_nl,h/∂p_i known):

    ∂q_h = D_h⁻¹ (−∂D_h q_h + ∂B F_nl,h + B ∂F_nl,h),   ∂R_h = −(∂Bᵀ q_h + Bᵀ ∂q_h).

This includes the placement derivative ∂B of a moving SFD, which ``HarmonicBalance.linear_jacobian``
does not. The amplitude A = max_τ |Pᵀ q(τ)| (the shared definition; under a static load the orbit
about its mean, Σ from h = 1, as ``HarmonicBalance.about_mean`` says) is differentiated by the
envelope theorem at the maximising τ*: dA = Re Σ_h g_hᵀ dP_h with g_h = (s/A) e^{ihτ*}
(g_0 = 0 about the mean), s = Pᵀ q(τ*); other functionals of a location's orbit (the casing
force) take the phasor derivatives of :meth:`PointSensitivity.phasor_derivatives`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from rotordesign.hb.residual import HarmonicBalance
from rotordesign.optimise.design import Derivative


def orbit_max(P: np.ndarray, n_samples: int = 128, about_mean: bool = False) -> tuple[float, float]:
    """(A, τ*) with A = max_τ |Re Σ_h P_h e^{ihτ}| over the period (sample, then Newton); with
    ``about_mean`` the sum starts at h = 1: the orbit about its mean position P_0."""
    if about_mean:
        P = np.asarray(P).copy()
        P[0] = 0.0
    h = np.arange(P.shape[0])

    def r2(t):
        e = np.exp(1j * h * t)
        s, s1, s2 = (e @ P).real, ((1j * h * e) @ P).real, ((-(h**2) * e) @ P).real
        return (s**2).sum(), 2 * (s * s1).sum(), 2 * (s1**2 + s * s2).sum()

    tau = 2 * np.pi * np.arange(n_samples) / n_samples
    vals = ((np.exp(1j * np.outer(tau, h)) @ P).real ** 2).sum(axis=1)
    t = tau[np.argmax(vals)]
    for _ in range(20):
        f, f1, f2 = r2(t)
        if f2 >= 0 or abs(f1) <= 1e-15 * max(f, 1e-300):
            break
        t -= f1 / f2
    return float(np.sqrt(max(r2(t)[0], 0.0))), float(t)


def _phasor_rows(Z: np.ndarray, H: int, k: int) -> list[np.ndarray]:
    """Coefficient-layout rows (n_coef·k, ...) -> list over h of phasor blocks (k, ...)."""
    out = [Z[:k].astype(complex)]
    for h in range(1, H + 1):
        out.append(Z[(2 * h - 1) * k : 2 * h * k] - 1j * Z[2 * h * k : (2 * h + 1) * k])
    return out


def _to_coefficients(ph: list[np.ndarray], k: int) -> np.ndarray:
    """Inverse of :func:`_phasor_rows` for vectors / column blocks (k, m) -> (n_coef·k, m)."""
    rows = [ph[0].real]
    for Ph in ph[1:]:
        rows += [Ph.real, -Ph.imag]
    return np.concatenate(rows, axis=0)


@dataclass(frozen=True)
class Gradient:
    value: float
    tau: float
    dx: np.ndarray  # ∂A/∂x
    dw: float  # ∂A/∂Ω
    dp: np.ndarray  # ∂A/∂p (explicit, at fixed x and Ω)


class PointSensitivity:
    """All HB solves of one point (x, Ω) of system(p), reused for every query. The D_h solves
    are the HB engine's own (:attr:`HarmonicBalance.linear`: banded LAPACK LUs, the last one per
    harmonic kept), so at a point the corrector has just solved no factorisation is repeated."""

    def __init__(self, hb: HarmonicBalance, x: np.ndarray, speed: float, aft_p=None):
        s = hb.system
        self.hb, self.x, self.w = hb, np.asarray(x, dtype=float), float(speed)
        self.H, self.k, self.n = hb.n_harmonics, hb.k, s.n_dof
        self.lin = hb.linear
        self.B = hb.B.astype(complex)
        F, J, Jw = hb.nonlinear_coefficients(self.x, self.w)
        self.Fph = _phasor_rows(F, self.H, self.k)
        self.Jph = _phasor_rows(J, self.H, self.k)
        self.Jwph = _phasor_rows(Jw, self.H, self.k)
        self.Jp = None if aft_p is None else np.asarray(aft_p(self.x, self.w, hb.params))
        self.Jpph = None if self.Jp is None else _phasor_rows(self.Jp, self.H, self.k)
        self.solve, self.q, self.YB = [], [], []
        for h in range(self.H + 1):
            self.solve.append(self.lin.solver_h(h, self.w))
            rhs = np.empty((self.n, self.k + 1), dtype=complex, order="F")
            rhs[:, : self.k] = self.B
            rhs[:, -1] = self.load(h) + self.B @ self.Fph[h]
            Y = self.solve[h](rhs)
            self.YB.append(Y[:, : self.k])
            self.q.append(Y[:, -1])
        self.q = np.array(self.q)  # (H+1, n)

    def dyn(self, h: int, K=None, M=None, C=None, G=None):
        """The map D_h = K − (hΩ)² M + i hΩ (C + Ω G) of the design derivatives ∂K, ∂M, ∂C, ∂G."""
        w = self.w
        out = sp.csc_matrix((self.n, self.n), dtype=complex)
        for m, c in ((K, 1.0), (M, -((h * w) ** 2)), (C, 1j * h * w), (G, 1j * h * w * w)):
            if m is not None:
                out = out + c * m
        return out

    def load(self, h: int) -> np.ndarray:
        return self.lin.load(h, self.w)

    # --- the orbit at a location --------------------------------------------------------------
    def amplitude(self, placement: np.ndarray, dplacement=None, derivs=None) -> Gradient:
        """A at ``placement`` (n, 2) with ∂A/∂x, ∂A/∂Ω and, given ``derivs``, ∂A/∂p
        (``dplacement``: the location's name in ``Derivative.dlocations``)."""
        P = self.q @ placement  # (H+1, 2) phasors
        about_mean = self.hb.about_mean  # under a static load: the orbit about its mean, as hb
        A, tau = orbit_max(P, about_mean=about_mean)
        e = np.exp(1j * np.arange(self.H + 1) * tau)
        if about_mean:  # the mean P_0 is not part of A: g_0 = 0
            e[0] = 0.0
        s = (e @ P).real
        g = [(s / max(A, 1e-300)) * e[h] for h in range(self.H + 1)]
        dx, dw = np.zeros(self.x.size), 0.0
        for h in range(self.H + 1):
            a = placement @ g[h]  # dA = Re aᵀ dq_h
            dx += (a @ self.YB[h] @ self.Jph[h]).real
            dw += (a @ self.dq_dw(h)).real
        dp = np.zeros(len(derivs or ()))
        for i, d in enumerate(derivs or ()):
            for h in range(self.H + 1):
                dp[i] += (g[h] @ (placement.T @ self.dq_dp(h, d))).real
                if d.dlocations.get(dplacement) is not None:
                    dp[i] += (g[h] @ (d.dlocations[dplacement].T @ self.q[h])).real
        return Gradient(A, tau, dx, float(dw), dp)

    def phasor_derivatives(self, placement: np.ndarray, dplacement=None, derivs=None):
        """∂U_h/∂x (H+1, 2, n_x), ∂U_h/∂Ω (H+1, 2) and ∂U_h/∂p (H+1, 2, n_p) of the phasors
        U_h = placementᵀ q_h of a location (``dplacement``: its name in ``dlocations``)."""
        H, PT = self.H, placement.T
        dx = np.array([PT @ self.YB[h] @ self.Jph[h] for h in range(H + 1)])
        dw = np.array([PT @ self.dq_dw(h) for h in range(H + 1)])
        dp = np.zeros((H + 1, 2, len(derivs or ())), dtype=complex)
        for i, d in enumerate(derivs or ()):
            dP = d.dlocations.get(dplacement)
            for h in range(H + 1):
                dp[h, :, i] = PT @ self.dq_dp(h, d) + (0 if dP is None else dP.T @ self.q[h])
        return dx, dw, dp

    def dq_dw(self, h: int) -> np.ndarray:
        lin, w = self.lin, self.w
        dF = (lin.power / w) * self.load(h) if h == 1 else 0.0  # ∂F_1/∂Ω = (p/Ω) F_1
        rhs = -lin.product(lin.ddyn(h, w), self.q[h]) + dF + self.B @ self.Jwph[h]
        return self.solve[h](rhs)

    def dq_dp(self, h: int, d: Derivative) -> np.ndarray:
        rhs = np.zeros(self.n, dtype=complex)
        if d.param is not None:
            rhs += self.B @ self.Jpph[h][:, d.param]
        else:
            rhs -= self.dyn(h, d.dK, d.dM, d.dC, d.dG) @ self.q[h]
            rhs += d.dB @ self.Fph[h]
        return self.solve[h](rhs)

    # --- residual derivatives --------------------------------------------------------------------
    def residual_dp(self, derivs: list[Derivative]) -> np.ndarray:
        """∂R/∂p (n_x × n_p) in the coefficient layout of ``HarmonicBalance``."""
        cols = []
        for d in derivs:
            ph = []
            for h in range(self.H + 1):
                dR = -(self.B.T @ self.dq_dp(h, d))
                if d.dB is not None:
                    dR -= d.dB.T @ self.q[h]
                ph.append(dR)
            cols.append(_to_coefficients(ph, self.k))
        return np.column_stack(cols) if cols else np.zeros((self.x.size, 0))

    def residual(self) -> np.ndarray:
        """R = X − Bᵀ q in the coefficient layout (a consistency check against the HB engine)."""
        X = _phasor_rows(self.x, self.H, self.k)
        return _to_coefficients([X[h] - self.B.T @ self.q[h] for h in range(self.H + 1)], self.k)
