"""The linear structure at each harmonic: D_h(Ω) = K − (hΩ)² M + i hΩ (C + Ω G), its solves.

Receptances H_h = Bᵀ D_h⁻¹ B, loads U_ext,h = Bᵀ D_h⁻¹ F_h and their Ω- and design-derivatives,
from one LU of D_h per call: dense below ``DENSE_LIMIT`` DOFs; LAPACK's banded LU (zgbtrf) when
the matrices are banded, as an FE shaft in natural node order is (half-bandwidth 7 for the paper
rotor: measured 4× cheaper per factorisation than SuperLU, whose Python overhead dominates at
this size); scipy's SuperLU otherwise (e.g. modal damping makes C dense).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spl

from rotordesign.linalg import banded_lu
from rotordesign.system import SecondOrderSystem

DENSE_LIMIT = 60  # below this many DOFs a dense solve beats scipy's sparse LU overhead
BAND_LIMIT = 1 / 8  # banded LU when the half-bandwidth is at most this fraction of the DOFs


def place(op: np.ndarray, a: slice, b: slice, Hh: np.ndarray) -> None:
    op[a, a], op[a, b], op[b, a], op[b, b] = Hh.real, Hh.imag, -Hh.imag, Hh.real


class LinearStructure:
    """K, M, C, G on one sparsity pattern, so D_h(Ω) is formed by adding data arrays.

    Small systems use dense arrays (scipy's sparse constructors cost more than the solve there);
    large ones reuse one csc template whose data array is overwritten (no re-validation).
    """

    def __init__(self, system: SecondOrderSystem):
        mats = [sp.csc_matrix(m, dtype=float) for m in (system.K, system.M, system.C, system.G)]
        n = mats[0].shape[0]
        self.n, self.dense = n, n <= DENSE_LIMIT
        if self.dense:
            self.K, self.M, self.C, self.G = (m.toarray() for m in mats)
        else:
            pattern = sp.csc_matrix(sum(abs(m) for m in mats) + sp.identity(n, format="csc"))
            pattern.sort_indices()
            rows = pattern.indices
            cols = np.repeat(np.arange(n), np.diff(pattern.indptr))
            self.K, self.M, self.C, self.G = (
                np.asarray(m.tocsr()[rows, cols]).ravel() for m in mats
            )
            self._template = sp.csc_matrix(
                (np.zeros(rows.size, dtype=complex), rows, pattern.indptr), shape=(n, n)
            )
            self._product = self._template.copy()
            bandwidth = int(np.abs(rows - cols).max())
            self.order = "NATURAL" if bandwidth < n // 4 else "COLAMD"
            # banded LU when the band is narrow: LAPACK storage ab[kl + ku + i − j, j] = A[i, j]
            self.band = bandwidth if bandwidth <= BAND_LIMIT * n else None
            if self.band is not None:
                self._band_index = (2 * bandwidth + rows - cols, cols)
        exc = system.excitation
        self.f = np.asarray(exc.f_cos, dtype=float) - 1j * np.asarray(exc.f_sin, dtype=float)
        self.power = exc.power
        self.f_static = None if exc.f_static is None else np.asarray(exc.f_static, dtype=float)
        self._static = self.solver(self.K.astype(complex))  # D_0 = K: factor once
        self._last: dict[int, tuple[float, object]] = {}
        self._static_terms = None  # (H_0, U_0, 0, 0): B is fixed for a HarmonicBalance

    def matrix(self, data: np.ndarray):
        if self.dense:
            return data
        self._template.data = data.astype(complex)  # splu copies what it needs
        return self._template

    def solver(self, data: np.ndarray):
        if self.dense:
            return lambda rhs: np.linalg.solve(data, rhs)
        if self.band is not None:
            return self._banded_solver(data)
        return spl.splu(self.matrix(data), permc_spec=self.order, diag_pivot_thresh=0.1).solve

    def _banded_solver(self, data: np.ndarray):
        b = self.band
        ab = np.zeros((3 * b + 1, self.n), dtype=complex, order="F")
        ab[self._band_index] = data
        return banded_lu(ab, b, b, "dynamic stiffness")

    def solver_h(self, h: int, w: float):
        """Solver of D_h(Ω); the last factorisation per harmonic is kept, since recovery and
        design derivatives at an accepted point reuse the corrector's final one."""
        if h == 0:
            return self._static
        hit = self._last.get(h)
        if hit is not None and hit[0] == w:
            return hit[1]
        solve = self.solver(self.dyn(h, w))
        self._last[h] = (w, solve)
        return solve

    def dyn(self, h: int, w: float) -> np.ndarray:
        """Data of D_h(Ω) = K − (hΩ)² M + i hΩ (C + Ω G)."""
        return self.K - (h * w) ** 2 * self.M + 1j * h * w * (self.C + w * self.G)

    def ddyn(self, h: int, w: float) -> np.ndarray:
        """Data of ∂D_h/∂Ω."""
        return -2 * h * h * w * self.M + 1j * h * (self.C + 2 * w * self.G)

    def product(self, data: np.ndarray, Y: np.ndarray) -> np.ndarray:
        if self.dense:
            return data @ Y
        self._product.data = data  # same pattern: overwrite the data, skip re-validation
        return self._product @ Y

    def load(self, h: int, w: float) -> np.ndarray:
        if h == 1:
            return w**self.power * self.f
        if h == 0 and self.f_static is not None:
            return self.f_static.astype(complex)
        return np.zeros(self.n, dtype=complex)

    def harmonic(self, h: int, w: float, B: np.ndarray, derivative: bool):
        """H_h, U_ext,h and (if ``derivative``) their Ω-derivatives; h = 0 is Ω-free: cached."""
        if h == 0:
            if self._static_terms is None:
                Y = self._static(np.column_stack([B.astype(complex), self.load(0, w)]))
                k = B.shape[1]
                self._static_terms = (
                    B.T @ Y[:, :-1],
                    B.T @ Y[:, -1],
                    np.zeros((k, k)),
                    np.zeros(k),
                )
            Hh, Uh, dH, dU = self._static_terms
            return (Hh, Uh, dH, dU) if derivative else (Hh, Uh, None, None)
        solve = self.solver_h(h, w)
        F = self.load(h, w)
        Y = solve(np.column_stack([B.astype(complex), F]))
        Hh, Uh = B.T @ Y[:, :-1], B.T @ Y[:, -1]
        if not derivative:
            return Hh, Uh, None, None
        Z = solve(self.product(self.ddyn(h, w), Y))
        dF_ratio = self.power / w if h == 1 and w != 0 else 0.0  # ∂F/∂Ω = (p/Ω) F
        return Hh, Uh, -B.T @ Z[:, :-1], dF_ratio * Uh - B.T @ Z[:, -1]

    def design_derivative(self, h, w, B, dK, dM, dC, dG, df):
        solve = self.solver_h(h, w)
        Y = solve(np.column_stack([B.astype(complex), self.load(h, w)]))
        n = self.n
        dD = sp.csc_matrix((n, n), dtype=complex)
        for m, coef in ((dK, 1.0), (dM, -((h * w) ** 2)), (dC, 1j * h * w), (dG, 1j * h * w * w)):
            if m is not None:
                dD = dD + coef * sp.csc_matrix(m)
        dFh = np.zeros(n, dtype=complex)
        if df is not None and h == 1:
            dFh = w**self.power * (np.asarray(df[0]) - 1j * np.asarray(df[1]))
        Z = solve(np.column_stack([dD @ Y, dFh]))
        return -B.T @ Z[:, : B.shape[1]], B.T @ (Z[:, -1] - Z[:, -2])

    def recover(self, h: int, w: float, B: np.ndarray, Fnl_h: np.ndarray, P: np.ndarray):
        solve = self.solver_h(h, w)
        q = solve(self.load(h, w) + B @ Fnl_h)
        return P.T @ q
