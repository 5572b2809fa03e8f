"""A branch point in closed form, for the continuation and bifurcation tests."""

from __future__ import annotations

import numpy as np

from rotordesign.continuation import Settings, trace


class CurvedCrossing:
    """R = (x − λ²)(λ − x/10) (analytic): the parabola x = λ² is crossed at (0, 0) by the line
    λ = x/10, nearly at right angles."""

    def residual(self, x, lam):
        z = x[0]
        a, b = z - lam * lam, lam - 0.1 * z
        return np.array([a * b]), np.array([[b - 0.1 * a]]), np.array([-2 * lam * b + a])


def broken_branch():
    """(problem, branch, j): the parabola traced, and a problem whose residual cannot be
    evaluated strictly inside the bracket [λ_{j−1}, λ_j] of its branch point (a ValueError, as a
    failed HB evaluation)."""
    br = trace(CurvedCrossing(), np.array([1.0]), (-1.0, 1.0), 1.0,
               settings=Settings(step=0.1, step_max=0.1))  # fmt: skip
    j = br.branch_points[0]
    lo, hi = br.lam[j - 1], br.lam[j]

    class Broken(CurvedCrossing):
        def residual(self, x, lam):
            if lo < lam < hi:
                raise ValueError("cannot evaluate")
            return super().residual(x, lam)

    return Broken(), br, j
