"""Euler–Bernoulli beam element and Hermite shape functions (SPEC §1).

Per plane the element DOFs are [v_i, θ_i, v_j, θ_j] with θ = ∂v/∂x; both planes (v, θz) and
(w, θy) use the same sign convention, so they share one set of element matrices. The functions
work on floats and on CasADi symbols alike (only arithmetic is used), which is how point elements
placed *inside* an element stay smooth in their position.
"""

from __future__ import annotations

import numpy as np


def hermite(xi, l):
    """Shape functions N(ξ) and their x-derivatives N'(ξ) for an element of length ``l``."""
    n = [1 - 3 * xi**2 + 2 * xi**3, l * (xi - 2 * xi**2 + xi**3), 3 * xi**2 - 2 * xi**3,
         l * (xi**3 - xi**2)]  # fmt: skip
    dn = [(-6 * xi + 6 * xi**2) / l, 1 - 4 * xi + 3 * xi**2, (6 * xi - 6 * xi**2) / l,
          3 * xi**2 - 2 * xi]  # fmt: skip
    return n, dn


def beam_stiffness(E: float, I: float, l: float) -> np.ndarray:
    return (E * I / l**3) * np.array(
        [
            [12, 6 * l, -12, 6 * l],
            [6 * l, 4 * l**2, -6 * l, 2 * l**2],
            [-12, -6 * l, 12, -6 * l],
            [6 * l, 2 * l**2, -6 * l, 4 * l**2],
        ]
    )


def beam_translational_mass(rho: float, A: float, l: float) -> np.ndarray:
    return (rho * A * l / 420) * np.array(
        [
            [156, 22 * l, 54, -13 * l],
            [22 * l, 4 * l**2, 13 * l, -3 * l**2],
            [54, 13 * l, 156, -22 * l],
            [-13 * l, -3 * l**2, -22 * l, 4 * l**2],
        ]
    )


def beam_slope_matrix(l: float) -> np.ndarray:
    """S = ∫ N'ᵀ N' dx: rotary inertia is ρI·S, the gyroscopic coupling 2ρI·S."""
    return (1 / (30 * l)) * np.array(
        [
            [36, 3 * l, -36, 3 * l],
            [3 * l, 4 * l**2, -3 * l, -(l**2)],
            [-36, -3 * l, 36, -3 * l],
            [3 * l, -(l**2), -3 * l, 4 * l**2],
        ]
    )


def plane_dofs(node_i: int) -> tuple[np.ndarray, np.ndarray]:
    """Global indices of an element's v-plane [v_i, θz_i, v_j, θz_j] and w-plane DOFs."""
    i, j = 4 * node_i, 4 * (node_i + 1)
    return np.array([i, i + 2, j, j + 2]), np.array([i + 1, i + 3, j + 1, j + 3])
