"""Simple branch points: where another branch crosses a traced one, and how to get onto it.

Along a branch of R(x, λ) = 0, det [J; tᵀ] (J the n × (n + 1) Jacobian, t the tangent) keeps its
sign through folds and flips at a simple branch point (Allgower & Georg, Numerical Continuation
Methods, §8.1); :func:`~rotordesign.continuation.arclength.trace` records between which two points
it flipped. Here the point is located on the branch by regula falsi on det [J(y); t₀ᵀ], t₀ fixed
(a smooth function of the arclength that vanishes at the branch point, where J loses rank).

There the null space of J is two-dimensional; it holds both branches' tangents. The crossing
branch is reached from the point moved by h along the unit vector of that plane orthogonal to
this branch's tangent, corrected on the hyperplane normal to it: the hyperplane meets the other
branch at O(h) from the branch point and this one only at O(√h) (this one is tangent to it), so
Newton lands on the other branch. Both sides are returned: a pitchfork's two halves, or the two
ends of a transcritical crossing.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import lapack

from rotordesign.continuation.arclength import (
    Branch,
    Problem,
    Scaled,
    Settings,
    hermite,
    hermite_slope,
    lu_sign,
)


@dataclass(frozen=True)
class CrossingStart:
    """A point on the crossing branch near a branch point, and the way away from it."""

    x: np.ndarray
    lam: float
    direction: np.ndarray  # in (x, λ), pointing away from the branch point
    branch_point: tuple[np.ndarray, float]  # (x, λ) of the located branch point
    singular_ratio: float  # σ_min / σ_max of J there: ≪ 1 at a genuine branch point


def crossing_starts(
    problem: Problem,
    branch: Branch,
    j: int,
    x_scale,
    lam_scale: float,
    r_scale=None,
    settings: Settings | None = None,
    offset: float | None = None,
) -> list[CrossingStart]:
    """Start points on the branch that crosses ``branch`` between its points j − 1 and j.

    ``offset``: the distance h from the branch point (scaled units); default half the step
    between the two points. Returns up to two starts (one per side); an empty list if the
    correction fails on both sides.
    """
    settings = settings or Settings()
    S = Scaled(problem, x_scale, lam_scale, x_scale if r_scale is None else r_scale)
    ya, yb = S.join(branch.x[j - 1], branch.lam[j - 1]), S.join(branch.x[j], branch.lam[j])
    t0 = (yb - ya) / np.linalg.norm(yb - ya)
    y_bp = locate(S, ya, yb, settings)
    _, sv, Vt = np.linalg.svd(S.eval(y_bp)[1])
    plane = Vt[-2:]  # orthonormal rows: the null space of J at the branch point (2-D there)
    c = plane @ t0  # this branch's tangent in the plane (the secant: [J; t₀] is singular here)
    t2 = plane.T @ np.array([-c[1], c[0]])  # the plane's direction orthogonal to it
    t2 /= np.linalg.norm(t2)
    h = 0.5 * np.linalg.norm(yb - ya) if offset is None else offset
    x_bp, lam_bp = S.split(y_bp)
    ratio = float(sv[-1] / sv[0]) if sv[0] else 0.0
    starts = []
    for sign in (1.0, -1.0):
        out = S.correct(y_bp + sign * h * t2, t2, settings)
        if out is None or np.linalg.norm(out[0] - y_bp - sign * h * t2) > settings.reach * h:
            continue
        y = out[0]
        away = S.tangent(out[1], y - y_bp)
        x, lam = S.split(y)
        dx, dlam = S.split(away)
        starts.append(CrossingStart(x, lam, np.append(dx, dlam), (x_bp, lam_bp), ratio))
    return starts


@dataclass(frozen=True)
class Located:
    """A branch point located between two branch points (scaled coordinates)."""

    y: np.ndarray  # on the branch, on the corrector's tolerance
    exact: bool  # False: the search stopped early (``reason``); y is its best point so far
    lam_range: tuple[float, float] = (np.nan, np.nan)  # λ of the bracket's ends left round y
    reason: str = ""  # why it stopped early
    failed_at: float = np.nan  # λ of the point that could not be corrected


def locate(S: Scaled, ya: np.ndarray, yb: np.ndarray, settings: Settings) -> np.ndarray:
    """The branch point between two branch points ya, yb (scaled): :func:`locate_point`'s y
    (a RuntimeError if it could not be located to the end)."""
    found = locate_point(S, ya, yb, settings)
    if not found.exact:
        raise RuntimeError(f"{found.reason} while locating a branch point")
    return found.y


def locate_point(S: Scaled, ya: np.ndarray, yb: np.ndarray, settings: Settings) -> Located:
    """The branch point between two branch points ya, yb (scaled) whose det [J; tᵀ] differ in
    sign: the zero of g(s) = det [J(y(s)); t₀ᵀ], t₀ the unit chord, y(s) on the branch and on the
    hyperplane through ya + s t₀ normal to t₀, by Illinois regula falsi on s ∈ (0, |yb − ya|).

    Each y(s) is corrected from the cubic Hermite curve through the two points of the branch
    either side of s found so far, with their tangents (first ya and yb), not from the chord:
    next to the branch point the hyperplane meets the crossing branch too, and [J; t₀ᵀ] is
    singular at the point itself, so Newton from a predictor the chord's sagitta off the branch
    can converge onto the crossing branch, whose g has the other sign; regula falsi then closes
    on the edge between the two basins, where Newton fails (a trial rotor's period-2 branch:
    "corrector failed while locating a branch point"). A point farther than ``settings.reach``
    × the step between ya and yb from its predictor is refused as off the branch (as a step of
    the continuation would be; nearer than that, next to the branch point, the corrector's
    tolerance fixes a point only to its square root there, R being quadratic in the distance).

    The continuation saw det [J; tᵀ] flip with each point's own tangent. With t₀ in its place
    the flip can be missing where the branch turns sharply between the two points (a fold next
    to the branch point: then g has the same sign at both ends and regula falsi would
    extrapolate off the bracket). There the branch point is taken where J comes nearest to
    losing rank: the least smallest singular value of J(y(s)), by golden section on s.

    If a point cannot be corrected before the bracket closes, the search stops there: ``exact``
    False, y its point where |g| (or σ_min) was least, ``lam_range`` the bracket left.
    """
    t0 = (yb - ya) / np.linalg.norm(yb - ya)
    s1 = float(t0 @ (yb - ya))
    known: list[tuple[float, np.ndarray, np.ndarray]] = []  # (s, y, unit tangent) by s

    def at(s, end=None):
        pred, direction = (end, t0) if end is not None else _predict(known, s, ya, t0)
        out = S.correct(pred, t0, settings)
        if out is None:
            raise _Stop("corrector failed", S.split(pred)[1])
        y = out[0]
        if end is None and np.linalg.norm(y - pred) > settings.reach * s1:
            raise _Stop("corrector left the branch", S.split(pred)[1])
        g, t = _det_and_tangent(out[1], t0, direction)
        if all(sk != s for sk, _, _ in known):
            known.append((s, y, t))
            known.sort(key=lambda e: e[0])
        return y, g

    (ya_c, ga), (yb_c, gb) = at(0.0, ya), at(s1, yb)
    if ga * gb > 0:
        return _least_singular(S, s1, at, known)
    a, b, side = 0.0, s1, 0
    best = (ya_c, ga) if abs(ga) <= abs(gb) else (yb_c, gb)
    for _ in range(60):
        s = b - gb * (b - a) / (gb - ga) if gb != ga else 0.5 * (a + b)
        try:
            y, g = at(s)
        except _Stop as stop:
            return _stopped(S, best[0], known, a, b, stop)
        best = min(best, (y, g), key=lambda e: abs(e[1]))
        if g == 0.0 or abs(b - a) < 1e-12 * abs(s1):
            break
        if np.sign(g) == np.sign(gb):
            b, gb = s, g
            ga, side = (0.5 * ga if side == -1 else ga), -1
        else:
            a, ga = s, g
            gb, side = (0.5 * gb if side == 1 else gb), 1
    return Located(y, True)


def _stopped(S: Scaled, y: np.ndarray, known, a: float, b: float, stop: _Stop) -> Located:
    """The search's result where it stopped at ``stop``: its best point y, in the bracket
    (a, b) of s."""
    lam = tuple(S.split(e[1])[1] for e in known if e[0] in (a, b))
    return Located(y, False, (min(lam), max(lam)), stop.args[0], stop.args[1])


def _predict(known, s: float, ya: np.ndarray, t0: np.ndarray):
    """(predictor on the hyperplane t₀ · (y − ya) = s, the branch's direction there): the cubic
    Hermite curve through the known points of the branch either side of s with their tangents
    (the chord's point plus the curve's offset normal to t₀; on a straight branch exactly the
    chord's point)."""
    k = next((i for i, e in enumerate(known) if e[0] > s), len(known) - 1)
    (sa, y_a, t_a), (sb, y_b, t_b) = known[max(k, 1) - 1], known[max(k, 1)]
    gap = float(np.linalg.norm(y_b - y_a))
    u = (s - sa) / (sb - sa)
    off = hermite(y_a, t_a, y_b, t_b, gap, u) - ya
    pred = ya + s * t0 + (off - (t0 @ off) * t0)  # on the hyperplane of s (a line: its chord)
    direction = hermite_slope(y_a, t_a, y_b, t_b, gap, u)
    return pred, direction / np.linalg.norm(direction)


def _det_and_tangent(J: np.ndarray, t0: np.ndarray, direction: np.ndarray):
    """(det [J; t₀ᵀ], the unit null vector of J oriented along ``direction``), from one LU:
    [J; t₀ᵀ] v = e solves J v = 0 (t₀ · v = 1)."""
    A, e = np.vstack([J, t0]), np.zeros(J.shape[0] + 1)
    e[-1] = 1.0
    lu, piv, v, info = lapack.dgesv(A, e)
    if info > 0:  # an exactly zero pivot: det = 0, the null space (2-D) from the SVD
        v = np.linalg.svd(J)[2][-1]
        return 0.0, v if v @ direction > 0 else -v
    det = lu_sign(lu, piv) * float(np.prod(np.abs(lu.diagonal())))
    v = v / np.linalg.norm(v)
    return det, v if v @ direction > 0 else -v


class _Stop(RuntimeError):
    """A point of the search could not be corrected onto the branch: (what, its λ)."""


def _least_singular(S: Scaled, s1: float, at, known) -> Located:
    """The point y(s), s ∈ [0, s1], where σ_min(J(y(s))) is least (golden section, 60 steps)."""

    def sigma(s: float, y=None) -> tuple[float, np.ndarray]:
        y = at(s)[0] if y is None else y
        return float(np.linalg.svd(S.eval(y)[1], compute_uv=False)[-1]), y

    r = 0.5 * (np.sqrt(5.0) - 1.0)
    a, b = 0.0, s1
    seen = [sigma(0.0, known[0][1]), sigma(s1, known[-1][1])]  # the two ends: known already
    try:
        c, d = b - r * (b - a), a + r * (b - a)
        (fc, yc), (fd, yd) = sigma(c), sigma(d)
        seen += [(fc, yc), (fd, yd)]
        for _ in range(60):
            if abs(b - a) < 1e-12 * abs(s1):
                break
            if fc < fd:
                b, d, fd, yd = d, c, fc, yc
                c = b - r * (b - a)
                fc, yc = sigma(c)
                seen.append((fc, yc))
            else:
                a, c, fc, yc = c, d, fd, yd
                d = a + r * (b - a)
                fd, yd = sigma(d)
                seen.append((fd, yd))
    except _Stop as stop:
        return _stopped(S, min(seen, key=lambda e: e[0])[1], known, a, b, stop)
    return Located(min([(fc, yc), (fd, yd), *seen[:2]], key=lambda e: e[0])[1], True)
