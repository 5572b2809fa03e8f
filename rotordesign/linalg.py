"""Banded LU through LAPACK, shared by the Newmark effective stiffness and the HB receptances.

An FE shaft with nodes in axial order is banded (half-bandwidth 7 for the paper rotor); at this
size scipy's SuperLU is dominated by Python overhead, LAPACK's gbtrf/gbtrs are not.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy.linalg import lapack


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
