"""Fourier operators for harmonic balance: coefficient layout, IDFT/DFT matrices, AFT.

A periodic signal of k channels with H harmonics of τ = Ωt is stored harmonic-major,

    X = [c_0 (k), a_1 (k), b_1 (k), a_2 (k), b_2 (k), ..., a_H (k), b_H (k)],
    u(τ) = c_0 + Σ_h a_h cos hτ + b_h sin hτ,

so ``X.reshape(2H+1, k)`` has one row per coefficient. Its complex phasor at harmonic h is
U_h = a_h − i b_h (u = Re Σ U_h e^{ihτ}). Time samples τ_j = 2πj/N, j = 0..N−1; with N ≥ 2H+1
the DFT below inverts the IDFT exactly, and N ≥ 4H+1 makes it alias-free for cubic terms.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import casadi as ca
import numpy as np


@dataclass(frozen=True)
class FourierBasis:
    n_harmonics: int
    n_time: int

    def __post_init__(self) -> None:
        if self.n_harmonics < 0:
            raise ValueError("n_harmonics must be ≥ 0")
        if self.n_time < 2 * self.n_harmonics + 1:
            raise ValueError(
                f"n_time = {self.n_time} < 2H + 1 = {2 * self.n_harmonics + 1}: the DFT would alias"
            )

    @property
    def n_coef(self) -> int:
        return 2 * self.n_harmonics + 1

    @cached_property
    def tau(self) -> np.ndarray:
        return 2 * np.pi * np.arange(self.n_time) / self.n_time

    @cached_property
    def idft(self) -> np.ndarray:
        """E (N × 2H+1): time samples = E @ coefficient rows."""
        return basis_matrix(self.n_harmonics, self.tau)

    @cached_property
    def dft(self) -> np.ndarray:
        """E⁺ (2H+1 × N): the exact inverse of ``idft`` on band-limited signals."""
        w = np.full(self.n_coef, 2.0 / self.n_time)
        w[0] = 1.0 / self.n_time
        return w[:, None] * self.idft.T

    @cached_property
    def d_tau(self) -> np.ndarray:
        """Coefficient map of d/dτ: (a_h, b_h) → (h b_h, −h a_h)."""
        d = np.zeros((self.n_coef, self.n_coef))
        for h in range(1, self.n_harmonics + 1):
            d[2 * h - 1, 2 * h] = h
            d[2 * h, 2 * h - 1] = -h
        return d

    def time_series(self, coef: np.ndarray, k: int, tau: np.ndarray | None = None) -> np.ndarray:
        """Samples (len(tau) × k) of the signal with coefficient vector ``coef`` (layout above)."""
        E = self.idft if tau is None else basis_matrix(self.n_harmonics, tau)
        return E @ np.asarray(coef).reshape(self.n_coef, k)

    def phasors(self, coef: np.ndarray, k: int) -> np.ndarray:
        """Complex phasors U_h = a_h − i b_h, (H+1 × k); row 0 is the static term."""
        c = np.asarray(coef).reshape(self.n_coef, k)
        out = np.empty((self.n_harmonics + 1, k), dtype=complex)
        out[0] = c[0]
        out[1:] = c[1::2] - 1j * c[2::2]
        return out


def basis_matrix(n_harmonics: int, tau: np.ndarray) -> np.ndarray:
    tau = np.asarray(tau, dtype=float)
    cols = [np.ones_like(tau)]
    for h in range(1, n_harmonics + 1):
        cols += [np.cos(h * tau), np.sin(h * tau)]
    return np.stack(cols, axis=1)


def from_phasors(phasors: np.ndarray) -> np.ndarray:
    """Inverse of :meth:`FourierBasis.phasors`: (H+1 × k) complex → coefficient vector."""
    p = np.asarray(phasors)
    n_h, k = p.shape[0] - 1, p.shape[1]
    c = np.empty((2 * n_h + 1, k))
    c[0] = p[0].real
    c[1::2] = p[1:].real
    c[2::2] = -p[1:].imag
    return c.ravel()


def aft_expression(basis: FourierBasis, force, X, speed, k: int):
    """Fourier coefficients of ``force(u, v)`` along the orbit X, as a CasADi expression.

    ``force(U, V) -> F`` acts on (k × N) matrices of time samples (columns = instants); the
    velocity is Ω du/dτ. Works for SX and MX, so parameters inside ``force`` may stay symbolic.
    """
    coef = ca.reshape(X, k, basis.n_coef)  # column h = coefficient row h (column-major reshape)
    E = ca.DM(basis.idft.T)
    U = ca.mtimes(coef, E)
    V = speed * ca.mtimes(coef, ca.DM((basis.idft @ basis.d_tau).T))
    F = force(U, V)
    return ca.reshape(ca.mtimes(F, ca.DM(basis.dft.T)), k * basis.n_coef, 1)
