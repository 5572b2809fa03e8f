"""Quasi-periodic harmonic balance: two-frequency Fourier series over the 2-torus.

A quasi-periodic response with the excitation frequency Ω and a free second frequency ω₂ is
u(t) = U(Ωt, ω₂t), U 2π-periodic in both angles (Krack & Gross, Harmonic Balance for Nonlinear
Vibration Problems, 2019, ch. 5; Schilder, Osinga & Vogt, SIAM J. Appl. Dyn. Syst. 4, 2005):

    U(θ₁, θ₂) = c₀₀ + Σ_{(j,l) ∈ S} a_jl cos(jθ₁ + lθ₂) + b_jl sin(jθ₁ + lθ₂),

S the half set of wave numbers with |j| + |l| ≤ H ("diamond" truncation) and l > 0, or l = 0
and j > 0. Each pair is one frequency ω_jl = jΩ + lω₂ (negative ones too: D(ω)⁻¹ relates the
phasors of e^{iωt} for any real ω), at which the linear structure is condensed onto the
nonlinear coordinates exactly as in the periodic HB (:mod:`rotordesign.hb.residual`):

    U_jl = H(ω_jl) F_jl(U) + U_ext,jl,   H(ω) = Bᵀ D(ω)⁻¹ B,   D(ω) = K − ω²M + iω(C + ΩG),

the load entering at (1, 0) (and the static one at (0, 0)). The AFT samples U on an N × N grid
of the torus, with u̇ = Ω ∂U/∂θ₁ + ω₂ ∂U/∂θ₂; on that grid the DFT inverts the IDFT exactly
when N > 2H. The coefficient layout is that of :mod:`rotordesign.hb.fourier` with the pairs of
S in place of the harmonics: [c₀₀ (k), a_s (k), b_s (k), …].

The torus is invariant under θ₂ → θ₂ + c, so ω₂ is an unknown and one phase condition fixes
θ₂'s origin: the sine coefficient of one (j, 1) component (``phase``) is zero.
:class:`TorusBalance` is the residual protocol R(x, Ω), x = (coefficients, ω₂), that
:func:`~rotordesign.continuation.arclength.trace` continues over speed; starting it at a
Neimark–Sacker point, the envelope and the CSV are in :mod:`rotordesign.hb.torus_branch`.
"""

from __future__ import annotations

from functools import cached_property

import numpy as np

from rotordesign.casadi_calls import law_jacobians, mapped
from rotordesign.hb.receptance import LinearStructure, place
from rotordesign.system import SecondOrderSystem


def wave_numbers(n_harmonics: int) -> list[tuple[int, int]]:
    """(0, 0) and the half set S of pairs (j, l), |j| + |l| ≤ H: by order, then l, then j."""
    pairs = [(0, 0)]
    for order in range(1, n_harmonics + 1):
        for l in range(0, order + 1):
            for j in sorted({order - l, -(order - l)}, reverse=True):
                if l > 0 or j > 0:
                    pairs.append((j, l))
    return pairs


class TorusBasis:
    """The two-frequency basis on an N × N grid of (θ₁, θ₂): IDFT E, DFT E⁺, ∂/∂θ₁, ∂/∂θ₂."""

    def __init__(self, n_harmonics: int, n_grid: int | None = None):
        self.n_harmonics = n_harmonics
        self.pairs = wave_numbers(n_harmonics)
        self.n_grid = n_grid or 4 * n_harmonics + 4
        if self.n_grid <= 2 * n_harmonics:
            raise ValueError(f"n_grid = {self.n_grid} ≤ 2H: the torus DFT would alias")

    @property
    def n_coef(self) -> int:
        return 2 * len(self.pairs) - 1

    def matrix(self, theta1: np.ndarray, theta2: np.ndarray) -> np.ndarray:
        """E (samples × n_coef) at the angle pairs (θ₁, θ₂)."""
        cols = [np.ones_like(theta1)]
        for j, l in self.pairs[1:]:
            phi = j * theta1 + l * theta2
            cols += [np.cos(phi), np.sin(phi)]
        return np.stack(cols, axis=1)

    @cached_property
    def grid(self) -> tuple[np.ndarray, np.ndarray]:
        t = 2 * np.pi * np.arange(self.n_grid) / self.n_grid
        a, b = np.meshgrid(t, t, indexing="ij")
        return a.ravel(), b.ravel()

    @cached_property
    def idft(self) -> np.ndarray:
        return self.matrix(*self.grid)

    @cached_property
    def dft(self) -> np.ndarray:
        w = np.full(self.n_coef, 2.0 / self.n_grid**2)
        w[0] = 1.0 / self.n_grid**2
        return w[:, None] * self.idft.T

    def derivative(self, angle: int) -> np.ndarray:
        """Coefficient map of ∂/∂θ₁ (angle 0) or ∂/∂θ₂ (angle 1): (a, b) → (n b, −n a)."""
        d = np.zeros((self.n_coef, self.n_coef))
        for s, pair in enumerate(self.pairs[1:]):
            n = pair[angle]
            d[2 * s + 1, 2 * s + 2], d[2 * s + 2, 2 * s + 1] = n, -n
        return d

    def rows(self, pair: tuple[int, int], k: int) -> tuple[slice, slice]:
        """The a and b rows of ``pair`` in a coefficient vector with k channels."""
        s = self.pairs.index(pair)
        return slice((2 * s - 1) * k, 2 * s * k), slice(2 * s * k, (2 * s + 1) * k)


def _grid_jacobian(Ep, ju, jv, E, ED) -> np.ndarray:
    """J[c, i, d, j] = Σ_s Ep[c, s] (ju[s, i, j] E[s, d] + jv[s, i, j] ED[s, d]) as one BLAS
    product: (Ep ⊗ [ju, jv]) over the 2N² samples times [E; ED]. (numpy's einsum over the same
    indices loops without BLAS: 21 ms a term at 61 coefficients and 32² samples.)"""
    c, n = Ep.shape
    k = ju.shape[1]
    jac = np.concatenate([ju, jv]).reshape(2 * n, k * k)  # (2N², k k): samples, then (i, j)
    A = (np.concatenate([Ep, Ep], axis=1)[:, :, None] * jac[None]).transpose(0, 2, 1)
    J = A.reshape(c * k * k, 2 * n) @ np.concatenate([E, ED])  # (c, i, j, d)
    return J.reshape(c, k, k, -1).transpose(0, 1, 3, 2)


class TorusBalance:
    """R(x, Ω) = 0 for x = (torus coefficients of the nonlinear coordinates, ω₂): the condensed
    two-frequency HB and the phase condition x[phase] = 0 (a residual protocol)."""

    def __init__(
        self,
        system: SecondOrderSystem,
        n_harmonics: int = 3,
        n_grid: int | None = None,
        phase: int | None = None,
    ):
        if system.speed_dependent:
            names = ", ".join(e.name for e in system.speed_dependent)
            raise ValueError(f"torus HB does not support speed-dependent elements ({names})")
        self.system, self.basis = system, TorusBasis(n_harmonics, n_grid)
        self.k, self.B = system.n_local, np.asarray(system.placement, dtype=float)
        self._lin = LinearStructure(system)
        self.phase = self.basis.rows((0, 1), self.k)[1].start if phase is None else phase

    @property
    def n_coef_unknowns(self) -> int:
        return self.k * self.basis.n_coef

    def forces(self, X: np.ndarray, speed: float, omega2: float):
        """(F, ∂F/∂X, ∂F/∂Ω, ∂F/∂ω₂) of the nonlinear forces along the torus.

        The Jacobians go through the same transforms as the forces (dF = E⁺ (∂f/∂u E + ∂f/∂v E D)
        dX), from the laws' AD Jacobians at the grid samples: no CasADi graph over the N² samples
        (building one took ~10 s at N = 16)."""
        n, k, bs = self.n_coef_unknowns, self.k, self.basis
        if not k:
            z = np.zeros(0)
            return z, np.zeros((0, 0)), z, z
        E, Ep, N = bs.idft, bs.dft, bs.idft.shape[0]
        coef = X.reshape(bs.n_coef, k)
        D = speed * bs.derivative(0) + omega2 * bs.derivative(1)
        ED = E @ D
        U, V = E @ coef, ED @ coef
        f = np.zeros((N, k))
        ju, jv = np.zeros((N, k, k)), np.zeros((N, k, k))
        for e, sl in zip(self.system.nonlinear, self.system.local_slices(), strict=True):
            m = sl.stop - sl.start
            f[:, sl] = np.asarray(mapped(e.law.function, N)(U[:, sl].T, V[:, sl].T, e.params)).T
            du, dv = law_jacobians(e.law.function, N)(U[:, sl].T, V[:, sl].T, e.params)
            ju[:, sl, sl] = np.asarray(du).reshape(m, N, m).transpose(1, 0, 2)
            jv[:, sl, sl] = np.asarray(dv).reshape(m, N, m).transpose(1, 0, 2)
        F = Ep @ f
        J = _grid_jacobian(Ep, ju, jv, E, ED)
        dV1, dV2 = E @ (bs.derivative(0) @ coef), E @ (bs.derivative(1) @ coef)
        J1 = Ep @ np.einsum("sij,sj->si", jv, dV1)
        J2 = Ep @ np.einsum("sij,sj->si", jv, dV2)
        return F.ravel(), J.reshape(n, n), J1.ravel(), J2.ravel()

    def operators(self, speed: float, omega2: float):
        """H_op, U_ext and their derivatives in Ω and ω₂ on the coefficient vector."""
        n, k, lin = self.n_coef_unknowns, self.k, self._lin
        H, dH1, dH2 = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n))
        U, dU1 = np.zeros(n), np.zeros(n)
        Bc = self.B.astype(complex)
        for j, l in self.basis.pairs:
            w = j * speed + l * omega2
            load = self._load(j, l, speed)
            solve = lin.solver(lin.K - w * w * lin.M + 1j * w * (lin.C + speed * lin.G))
            Y = solve(np.column_stack([Bc, load]))
            Hh, Uh = self.B.T @ Y[:, :k], self.B.T @ Y[:, k]
            # ∂(D⁻¹) = −D⁻¹ ∂D D⁻¹; ∂D/∂ω = −2ωM + i(C + ΩG), ∂D/∂Ω at fixed ω = iωG
            Z = solve(lin.product(-2 * w * lin.M + 1j * (lin.C + speed * lin.G), Y))
            Zg = solve(lin.product(1j * w * lin.G, Y))
            dHw, dUw = -self.B.T @ Z[:, :k], -self.B.T @ Z[:, k]
            dHg, dUg = -self.B.T @ Zg[:, :k], -self.B.T @ Zg[:, k]
            dH_1, dU_1 = j * dHw + dHg, j * dUw + dUg  # d/dΩ: ω_jl = jΩ + lω₂, and G·Ω
            if (j, l) == (1, 0) and speed:
                dU_1 = dU_1 + (lin.power / speed) * Uh  # F ∝ Ω^p
            if (j, l) == (0, 0):
                H[:k, :k], U[:k] = Hh.real, Uh.real
                continue
            a, b = self.basis.rows((j, l), k)
            place(H, a, b, Hh)
            place(dH1, a, b, dH_1)
            place(dH2, a, b, l * dHw)
            U[a], U[b] = Uh.real, -Uh.imag
            dU1[a], dU1[b] = dU_1.real, -dU_1.imag
        return H, U, dH1, dH2, dU1

    def residual(self, x: np.ndarray, speed: float):
        """R, ∂R/∂x, ∂R/∂Ω with x = (X, ω₂); R = (X − H F − U_ext, X[phase])."""
        n = self.n_coef_unknowns
        X, omega2 = x[:n], float(x[n])
        H, U, dH1, dH2, dU1 = self.operators(speed, omega2)
        F, J, J1, J2 = self.forces(X, speed, omega2)
        R = np.empty(n + 1)
        R[:n], R[n] = X - H @ F - U, X[self.phase]
        Jx = np.zeros((n + 1, n + 1))
        Jx[:n, :n] = np.eye(n) - H @ J
        Jx[:n, n] = -(dH2 @ F + H @ J2)
        Jx[n, self.phase] = 1.0
        Jl = np.zeros(n + 1)
        Jl[:n] = -(dH1 @ F + H @ J1 + dU1)
        return R, Jx, Jl

    def response(self, x: np.ndarray, speed: float, placement: np.ndarray) -> np.ndarray:
        """Phasors (pairs × m) of ``placementᵀ q`` of the full model at every pair's frequency:
        q_jl = D(ω_jl)⁻¹ (F_ext,jl + B F_nl,jl)."""
        n, k, lin = self.n_coef_unknowns, self.k, self._lin
        X, omega2 = x[:n], float(x[n])
        P = np.asarray(placement, dtype=float).reshape(self.system.n_dof, -1)
        F = self.forces(X, speed, omega2)[0].reshape(self.basis.n_coef, k)
        out = np.zeros((len(self.basis.pairs), P.shape[1]), dtype=complex)
        for s, (j, l) in enumerate(self.basis.pairs):
            w = j * speed + l * omega2
            Fh = F[0].astype(complex) if s == 0 else F[2 * s - 1] - 1j * F[2 * s]
            load = self._load(j, l, speed)
            solve = lin.solver(lin.K - w * w * lin.M + 1j * w * (lin.C + speed * lin.G))
            out[s] = P.T @ solve(load + self.B @ Fh)
        return out

    def _load(self, j: int, l: int, speed: float) -> np.ndarray:
        """The external load's phasor at the pair (j, l): the unbalance at (1, 0), the static
        load at (0, 0), none elsewhere."""
        if (j, l) == (1, 0):
            return self._lin.load(1, speed)
        if (j, l) == (0, 0):
            return self._lin.load(0, speed)
        return np.zeros(self._lin.n, dtype=complex)

    def samples(self, coef: np.ndarray, channels: int, n: int = 64) -> np.ndarray:
        """Values (n², channels) of a coefficient set on an n × n grid of the torus."""
        t = 2 * np.pi * np.arange(n) / n
        a, b = np.meshgrid(t, t, indexing="ij")
        return self.basis.matrix(a.ravel(), b.ravel()) @ np.asarray(coef).reshape(-1, channels)
