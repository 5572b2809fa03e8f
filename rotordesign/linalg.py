"""Banded LU through LAPACK, shared by the Newmark effective stiffness and the HB receptances.

An FE shaft with nodes in axial order is banded (half-bandwidth 7 for the paper rotor); at this
size scipy's SuperLU is dominated by Python overhead, LAPACK's gbtrf/gbtrs are not.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import scipy.sparse as sp
from scipy.linalg import blas, lapack


def banded_lu(ab: np.ndarray, kl: int, ku: int, what: str) -> Callable[[np.ndarray], np.ndarray]:
    """Factorise A given in LAPACK band storage ``ab[kl + ku + i − j, j] = A[i, j]`` (shape
    (2kl + ku + 1, n), real or complex) and return ``solve(rhs)``; ``what`` names A in errors."""
    complex_ = np.iscomplexobj(ab)
    gbtrf, gbtrs = (lapack.zgbtrf, lapack.zgbtrs) if complex_ else (lapack.dgbtrf, lapack.dgbtrs)
    lu, piv, info = gbtrf(ab, kl, ku, overwrite_ab=True)
    if info != 0:
        raise np.linalg.LinAlgError(f"{what} is singular (gbtrf info = {info})")
    dtype = complex if complex_ else float

    def solve(rhs: np.ndarray) -> np.ndarray:
        x, info = gbtrs(lu, kl, ku, np.asarray(rhs, dtype=dtype), piv)
        if info != 0:
            raise np.linalg.LinAlgError(f"banded solve of the {what} failed (gbtrs info = {info})")
        return x

    return solve


def entries(A) -> tuple[np.ndarray, np.ndarray, np.ndarray, tuple[int, int]]:
    """(rows, cols, data, shape) of the sparse (or dense) A, duplicates summed; read off a
    canonical csc matrix's arrays (no COO conversion)."""
    A = sp.csc_matrix(A)
    A.sum_duplicates()
    cols = np.repeat(np.arange(A.shape[1]), np.diff(A.indptr))
    return A.indices, cols, A.data, A.shape


def half_bandwidth(A) -> int:
    """max |i − j| over the stored entries of the sparse (or dense) matrix A."""
    rows, cols, _, _ = entries(A)
    return int(np.abs(rows - cols).max(initial=0))


def sparse_banded_lu(A, what: str) -> Callable[[np.ndarray], np.ndarray]:
    """:func:`banded_lu` of the sparse (or dense) real or complex A, its band storage built from
    its entries."""
    rows, cols, data, shape = entries(A)
    b = int(np.abs(rows - cols).max(initial=0))
    ab = np.zeros((3 * b + 1, shape[1]), dtype=data.dtype, order="F")
    ab[2 * b + rows - cols, cols] = data
    return banded_lu(ab, b, b, what)


def sparse_banded_matvec(A) -> Callable[[np.ndarray], np.ndarray]:
    """x ↦ A x for a real sparse (or dense) A by BLAS's band product dgbmv: a few µs where a
    scipy.sparse product costs tens (ARPACK's generalised mode calls it for every M-product)."""
    rows, cols, data, (m, n) = entries(A)
    b = int(np.abs(rows - cols).max(initial=0))
    a = np.zeros((2 * b + 1, n), order="F")  # dgbmv: a[b + i − j, j] = A[i, j]
    a[b + rows - cols, cols] = data
    return lambda x: blas.dgbmv(m, n, b, b, 1.0, a, x)


def norm1_inverse(solve, solve_t, n: int) -> float:
    """‖A⁻¹‖₁ estimated from solves with A and Aᵀ: Hager's method with Higham's refinements,
    LAPACK's xLACN2 (which xGECON and xGBCON call); a lower bound, exact more often than not."""
    x = np.full(n, 1.0 / n)
    y = solve(x)
    est = float(np.abs(y).sum())
    if n == 1 or not np.isfinite(est):
        return est if np.isfinite(est) else np.inf
    sign = np.where(y >= 0, 1.0, -1.0)
    z = solve_t(sign)
    j = int(np.argmax(np.abs(z)))
    for _ in range(4):
        x = np.zeros(n)
        x[j] = 1.0
        y = solve(x)
        new = float(np.abs(y).sum())
        if not np.isfinite(new):
            return np.inf
        new_sign = np.where(y >= 0, 1.0, -1.0)
        if new <= est or np.array_equal(new_sign, sign):
            est = max(est, new)
            break
        est, sign = new, new_sign
        z = solve_t(sign)
        last, j = j, int(np.argmax(np.abs(z)))
        if abs(z[last]) == abs(z[j]):
            break
    alt = solve((-1.0) ** np.arange(n) * (1.0 + np.arange(n) / (n - 1)))  # Higham's test vector
    return max(est, 2.0 * float(np.abs(alt).sum()) / (3 * n))
