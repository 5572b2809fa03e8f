"""Pseudo-arclength continuation of R(x, λ) = 0: predictor–corrector with step control.

The predictor follows the tangent (with the curvature of the last step). The corrector solves R = 0
on a hyperplane through the predicted point: the one of constant λ where the branch is not close to
turning (|t_λ| ≥ ``Settings.fix_lam_above``), since a problem whose λ-dependent part is costly
(HB: one factorisation of the linear structure per speed) then evaluates it once per step, else
the one normal to the tangent (Keller's pseudo-arclength). Both give exact branch points. A
constant-λ corrector that fails, or lands farther than ``fix_lam_reach`` × step from the predicted
point (it might have reached another branch at that λ), is redone on the tangent hyperplane; a
point farther than ``reach`` × step from the prediction on that plane is refused too and the step
shrunk (Newton that travels far may have converged on another branch). Folds are detected by the
sign of t_λ and refined on tangent hyperplanes.

Knows a residual protocol only (:class:`Problem`), not harmonic balance. Works in scaled variables
y = (x / x_scale, λ / λ_scale) with residual R / r_scale, so that amplitudes of 1e-5 m and speeds of
500 rad/s weigh alike. Every corrector iterate is checked for finiteness and for the residual; a
``check(x, λ)`` callback may stop the branch with a reason (e.g. an ε limit).
"""

from __future__ import annotations

import enum
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
from scipy.linalg import lapack

from rotordesign.continuation.events import refine_fold


class Problem(Protocol):
    def residual(self, x: np.ndarray, lam: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """R, ∂R/∂x, ∂R/∂λ."""
        ...

    # optional: ``describe(lam) -> str`` names λ in messages in the user's terms ("4347.6 rpm");
    # without it they say "λ = 455.283"


def describe(problem: Problem, lam: float) -> str:
    """λ as the problem names it in messages (see :class:`Problem`)."""
    name = getattr(problem, "describe", None)
    return name(lam) if callable(name) else f"λ = {lam:.6g}"


class Status(enum.Enum):
    COMPLETED = "reached the end of the parameter range"
    STOPPED = "stopped by the validity check"
    STEP_TOO_SMALL = "step size fell below step_min (corrector kept failing)"
    MAX_STEPS = "max_steps reached before the end of the range"
    CLOSED = "the branch closed on itself (returned to its start)"


@dataclass(frozen=True)
class Settings:
    step: float = 0.01  # initial arclength step, scaled units (λ range ≈ 1)
    step_min: float = 1e-7
    step_max: float = 0.05
    max_steps: int = 5000
    tol: float = 1e-10  # scaled residual (relative to r_scale)
    max_iter: int = 10
    fast_iter: int = 3  # corrector iterations at or below which the step grows
    grow: float = 1.5
    shrink: float = 0.5
    max_turn_deg: float = 20.0  # reject a step whose tangent turns more than this
    max_dlam: float = np.inf  # largest λ increment per step, scaled (λ range = 1)
    fix_lam_above: float = 0.05  # |t_λ| from which the corrector holds λ (> 1: always Keller's)
    fix_lam_reach: float = 0.25  # ... if it lands within this × step of the predicted point
    reach: float = 0.5  # any corrected point farther than this × step from the prediction: reject
    # largest sagitta of a step (scaled units): the next step is kept ≤ √(8 chord_tol / κ), κ the
    # curvature of the last one, so a polyline through the points stays within chord_tol of the
    # branch, with long steps where it is straight (inf: steps set by step_max and the corrector)
    chord_tol: float = math.inf


@dataclass(frozen=True)
class Fold:
    index: int  # position of the fold point in the branch arrays
    x: np.ndarray
    lam: float
    kind: str  # "max" (λ has a local maximum along the branch) or "min"


@dataclass(frozen=True)
class Branch:
    x: np.ndarray  # (n_points, n)
    lam: np.ndarray  # (n_points,)
    tangent_lam: np.ndarray  # λ component of the unit scaled tangent at each point
    folds: tuple[Fold, ...]
    status: Status
    message: str = ""
    iterations: int = 0  # total corrector iterations
    extra: dict = field(default_factory=dict)
    # index of the first point after each sign change of det [J; tᵀ]: a simple branch point
    # (another branch crosses this one) lies between it and the point before
    branch_points: tuple[int, ...] = ()


class Scaled:
    """The problem seen in scaled variables y = (x/xs, λ/ls), residual R/rs."""

    def __init__(self, problem: Problem, x_scale, lam_scale: float, r_scale):
        self.problem, self.ls = problem, float(lam_scale)
        self.xs = np.asarray(x_scale, dtype=float)
        self.rs = np.asarray(r_scale, dtype=float)
        self._rs_column = np.reshape(self.rs, (-1, 1))

    def split(self, y: np.ndarray) -> tuple[np.ndarray, float]:
        return y[:-1] * self.xs, float(y[-1] * self.ls)

    def join(self, x: np.ndarray, lam: float) -> np.ndarray:
        return np.append(x / self.xs, lam / self.ls)

    def eval(self, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        x, lam = self.split(y)
        R, Jx, Jl = self.problem.residual(x, lam)
        J = np.empty((Jx.shape[0], Jx.shape[1] + 1))
        np.multiply(Jx, self.xs, out=J[:, :-1])  # written in place: no temporaries per call
        np.multiply(Jl, self.ls, out=J[:, -1])
        J /= self._rs_column
        return R / self.rs, J

    def tangent(self, J: np.ndarray, previous: np.ndarray) -> np.ndarray:
        return self.oriented_tangent(J, previous)[0]

    def oriented_tangent(self, J: np.ndarray, previous: np.ndarray) -> tuple[np.ndarray, float]:
        """The unit tangent t (J t = 0, t · previous > 0) and the sign of det [J; tᵀ].

        v = [J; pᵀ]⁻¹ e solves J v = 0 with p · v = 1, and [J; vᵀ] = [J; pᵀ] + e (v − p)ᵀ, so
        det [J; vᵀ] = det [J; pᵀ] (1 + (v − p) · v) = det [J; pᵀ] |v|²: the sign is read off the
        LU of this solve (what :func:`orientation` would factorise again), and t = v / |v|.
        """
        A, b = np.empty((J.shape[0] + 1, J.shape[1])), np.zeros(J.shape[0] + 1)
        A[:-1], A[-1], b[-1] = J, previous, 1.0
        lu, piv, v, info = lapack.dgesv(A, b)
        if info > 0:
            raise np.linalg.LinAlgError(f"singular bordered system (dgesv info = {info})")
        norm = math.sqrt(float(v @ v))
        return v / norm if v @ previous > 0 else -v / norm, lu_sign(lu, piv)

    def noise(self, y: np.ndarray, R: np.ndarray) -> float:
        """The round-off in the residual R evaluated at y: |R(λ + d) + R(λ − d) − 2 R(λ)| / 2
        with d = 1e-8 of λ, the second difference, whose exact part (R_λλ d²) is far below
        round-off while the three evaluations' round-off is independent (for a problem that
        factorises per λ, as HB does, three factorisations). Where the linear structure is
        ill-conditioned (a lightly damped linear mode near the speed: cond(D) ≈ 2.5e9 on a ROSS
        rotor with undamped bearings and an SFD) the residual cannot get below ~1e-9 and the
        corrector failed there at tol 1e-10 while Newton solved every speed; it is accepted at
        that measured floor instead (:meth:`correct`)."""
        d = 1e-8 * max(abs(float(y[-1])), 1.0)
        out = []
        for step in (d, -d):
            yp = y.copy()
            yp[-1] += step
            try:
                out.append(self.eval(yp)[0])
            except (RuntimeError, ValueError, np.linalg.LinAlgError):
                return 0.0
        noise = np.abs(out[0] + out[1] - 2 * R).max() / 2
        return float(noise) if np.isfinite(noise) else 0.0

    def correct(self, y_pred: np.ndarray, t: np.ndarray, settings: Settings):
        """Newton on [R(y); tᵀ(y − y_pred)] = 0. Returns (y, J, iterations) or None.

        ``t`` is the hyperplane's normal: the tangent, or e_λ to hold λ at its predicted value.

        A point is accepted only on its own evaluated residual (finite, below tol; or below
        10·tol once the Newton update has stalled at round-off; or, stalled, within 10× of the
        residual's own round-off, :meth:`noise`, where that exceeds tol), never on a predicted
        one.
        """
        y, stalled, noise = y_pred.copy(), False, None
        A = b = None  # the bordered system [J; tᵀ], allocated at the first Newton update
        for it in range(settings.max_iter + 1):
            try:
                R, J = self.eval(y)
            except (RuntimeError, ValueError, np.linalg.LinAlgError):
                return None
            res = float(np.abs(R).max()) if R.size else 0.0
            if not (math.isfinite(res) and math.isfinite(float(J.sum()))):  # NaN/inf propagate
                return None
            if res < settings.tol or (stalled and res < 10 * settings.tol):
                return y, J, max(it, 1)
            if stalled and res < NOISE_MAX:  # Newton no longer moves y: is R at its round-off?
                noise = self.noise(y, R) if noise is None else noise
                if res < 10 * noise:
                    return y, J, max(it, 1)
            if A is None:
                A, b = np.empty((J.shape[0] + 1, J.shape[1]), order="F"), np.empty(J.shape[0] + 1)
                A[-1] = t
            A[:-1] = J
            np.negative(R, out=b[:-1])
            b[-1] = -(t @ (y - y_pred))
            dy = solve_small(A, b)
            if not math.isfinite(float(dy.sum())):
                return None
            y = y + dy
            stalled = float(np.abs(dy).max()) < 1e-3 * settings.tol**0.5
        return None


NOISE_MAX = 1e-6  # a residual this large is no round-off: never accepted on noise alone


def orientation(J: np.ndarray, t: np.ndarray) -> float:
    """Sign of det [J; tᵀ]. Along a branch with its tangent kept continuous it keeps its sign
    through folds and flips at simple branch points (Allgower & Georg, Numerical Continuation
    Methods, §8.1). From LAPACK's LU directly (the sign of the pivots' product and of the row
    permutation): a third of numpy's det. (``trace`` has it from its tangent solve instead:
    :meth:`Scaled.oriented_tangent`.)"""
    A = np.empty((J.shape[0] + 1, J.shape[1]), order="F")
    A[:-1], A[-1] = J, t
    lu, piv, info = lapack.dgetrf(A, overwrite_a=True)
    if info > 0:  # an exactly zero pivot: det = 0
        return 0.0
    return lu_sign(lu, piv)


def lu_sign(lu: np.ndarray, piv: np.ndarray) -> float:
    """Sign of the determinant from LAPACK's LU: pivots' signs and the row swaps."""
    negative = int(np.count_nonzero(lu.diagonal() < 0)) + int(
        np.count_nonzero(piv - _arange(piv.size))
    )
    return -1.0 if negative % 2 else 1.0


_ARANGE: dict[int, np.ndarray] = {}


def _arange(n: int) -> np.ndarray:
    a = _ARANGE.get(n)
    if a is None:
        a = _ARANGE[n] = np.arange(n, dtype=np.int32)
    return a


def curvature_step(t0: np.ndarray, t1: np.ndarray, chord: float, settings: Settings) -> float:
    """The step whose sagitta κ h² / 8 is ``settings.chord_tol`` on a curve of the curvature
    κ = (angle between the unit tangents t0, t1) / chord of the last step; within
    [step_min, step_max]."""
    turn = math.acos(min(max(float(t0 @ t1), -1.0), 1.0))
    if turn == 0.0:
        return settings.step_max
    h = math.sqrt(8.0 * settings.chord_tol * chord / turn)
    return min(max(h, settings.step_min), settings.step_max)


def _distance(a: np.ndarray, b: np.ndarray) -> float:
    d = a - b
    return math.sqrt(float(d @ d))


def _near_segment(p: np.ndarray, a: np.ndarray, b: np.ndarray, length: float, r: float) -> bool:
    """Whether p lies within r of the segment [a, b] of that length; most calls (a branch far
    from its start) are settled by |p − a| − length > r without the projection."""
    return _distance(p, a) - length <= r and segment_distance(p, a, b) < r


def segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    """Distance from p to the segment [a, b]."""
    d = b - a
    dd = float(d @ d)
    s = min(max(float((p - a) @ d) / dd, 0.0), 1.0) if dd > 0 else 0.0
    r = p - a - s * d
    return math.sqrt(float(r @ r))


def solve_small(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """A⁻¹ b by LAPACK's dgesv directly: 3 µs instead of numpy's 11 µs at n ≈ 7, which matters
    at a few hundred corrector iterations per branch. Raises LinAlgError if A is singular."""
    lu, piv, x, info = lapack.dgesv(A, b)
    if info > 0:
        raise np.linalg.LinAlgError(f"singular bordered system (dgesv info = {info})")
    return x


def predict(y: np.ndarray, t: np.ndarray, h: float, last) -> np.ndarray:
    """The point at arclength h ahead: the cubic Hermite curve through the previous point and
    this one (positions and unit tangents, chord length as arclength) extrapolated, error O(h⁴);
    the tangent line at the first step."""
    if last is None:
        return y + h * t
    y0, t0 = last
    dy = y - y0
    L = math.sqrt(float(dy @ dy))
    if L == 0.0:
        return y + h * t
    return hermite(y0, t0, y, t, L, 1.0 + h / L)


def hermite(y0: np.ndarray, t0: np.ndarray, y1: np.ndarray, t1: np.ndarray, L: float, u: float):
    """The cubic Hermite curve through y0 (u = 0) and y1 (u = 1) with unit tangents t0, t1 and
    chord length L as arclength, at u (u > 1: extrapolated, as :func:`predict` does)."""
    h00, h10, h01, h11 = (
        2 * u**3 - 3 * u**2 + 1,
        u**3 - 2 * u**2 + u,
        3 * u**2 - 2 * u**3,
        u**3 - u**2,
    )
    return h00 * y0 + h10 * L * t0 + h01 * y1 + h11 * L * t1


def hermite_slope(y0: np.ndarray, t0: np.ndarray, y1: np.ndarray, t1: np.ndarray, L: float,
                  u: float) -> np.ndarray:  # fmt: skip
    """d/du of :func:`hermite` (the curve's direction at u, not normalised)."""
    d00, d10, d01, d11 = 6 * u**2 - 6 * u, 3 * u**2 - 4 * u + 1, 6 * u - 6 * u**2, 3 * u**2 - 2 * u
    return d00 * y0 + d10 * L * t0 + d01 * y1 + d11 * L * t1


def newton_fixed(problem: Problem, x0: np.ndarray, lam: float, r_scale=1.0, tol=1e-10, max_iter=30):
    """Solve R(x, λ) = 0 at fixed λ; raises RuntimeError with the last residual if it fails."""
    x = np.array(x0, dtype=float)
    res = np.inf
    for _ in range(max_iter):
        R, Jx, _ = problem.residual(x, lam)
        res = np.max(np.abs(R / r_scale)) if R.size else 0.0
        if not np.isfinite(res):
            break
        if res < tol:
            return x
        x = x - np.linalg.solve(Jx, R)
    raise RuntimeError(f"Newton at {describe(problem, lam)} failed (scaled residual {res:.3g})")


def trace(
    problem: Problem,
    x0: np.ndarray,
    lam_range: tuple[float, float],
    x_scale,
    lam_scale: float | None = None,
    r_scale=None,
    settings: Settings = Settings(),
    check: Callable[[np.ndarray, float], str | None] | None = None,
    on_point: Callable[[float], None] | None = None,
    lam_start: float | None = None,
    direction: np.ndarray | None = None,
) -> Branch:
    """Trace the branch from λ = lam_range[0] towards lam_range[1] (either order), x0 a guess.

    ``lam_start`` and ``direction`` (a vector in (x, λ)) start it elsewhere inside the interval
    and in a given direction instead, e.g. on a branch found at a branch point (see
    :mod:`rotordesign.continuation.branch_points`); a branch that comes back to its start ends
    there (status CLOSED).
    Points outside the λ interval end the branch (the last point lands exactly on the bound).
    ``check`` sees every point that would enter the branch: the start, each accepted step, each
    refined fold and the point landed on the bound. A reason from it ends the branch (status
    STOPPED) before that point, except at the start: a start that fails gives a one-point branch.
    """
    lam0, lam1 = map(float, lam_range)
    lo, hi = min(lam0, lam1), max(lam0, lam1)
    ls = lam_scale or (hi - lo)
    rs = x_scale if r_scale is None else r_scale
    S = Scaled(problem, x_scale, ls, rs)
    lam0 = lam0 if lam_start is None else float(lam_start)
    x = newton_fixed(problem, x0, lam0, rs, settings.tol)
    y = y_start = S.join(x, lam0)
    J0 = S.eval(y)[1]
    ref = np.append(np.zeros(x.size), np.sign(lam1 - lam0) or 1.0)
    if direction is not None:
        ref = S.join(direction[:-1], direction[-1])
    t, orient = S.oriented_tangent(J0, ref)
    branch_points = []
    ys, ts, folds = [y], [t], []
    h, status, message, total_it = settings.step, Status.MAX_STEPS, "", 0
    last = None  # (y, t) of the previous accepted point: the predictor's Hermite cubic
    e_lam = np.append(np.zeros(x.size), 1.0)
    reason = check(x, lam0) if check is not None else None
    if reason:
        status, message = Status.STOPPED, reason
    while not reason and len(ys) < settings.max_steps:
        h = min(h, max(settings.max_dlam / max(abs(t[-1]), 1e-12), settings.step_min))
        y_pred = predict(y, t, h, last)
        out = None
        if abs(t[-1]) >= settings.fix_lam_above:
            out = S.correct(y_pred, e_lam, settings)
            if out is not None and _distance(out[0], y_pred) > settings.fix_lam_reach * h:
                out = None  # far along λ = const: maybe another branch; take Keller's plane
        if out is None:
            out = S.correct(y_pred, t, settings)
            if out is not None and _distance(out[0], y_pred) > settings.reach * h:
                out = None  # Newton travelled far on the plane: maybe another branch; shrink
        if out is not None:
            y_new, J_new, it = out
            t_new, o = S.oriented_tangent(J_new, t)  # o: flips at a branch point, not a fold
            if t_new @ t < np.cos(np.radians(settings.max_turn_deg)):
                out = None
        if out is None:
            h *= settings.shrink
            if h < settings.step_min:
                status = Status.STEP_TOO_SMALL
                message = f"corrector failed near {describe(problem, S.split(y)[1])}"
                break
            continue
        total_it += it
        lam_new, chord_new = S.split(y_new)[1], _distance(y_new, y)
        if lam_new > hi or lam_new < lo:  # land on the bound at fixed λ, then stop
            bound = hi if lam_new > hi else lo
            frac = (bound - S.split(y)[1]) / (lam_new - S.split(y)[1])
            xb = newton_fixed(problem, S.split(y + frac * (y_new - y))[0], bound, rs, settings.tol)
            reason = check(xb, bound) if check is not None else None
            if reason:
                status, message = Status.STOPPED, reason
                break
            ys.append(S.join(xb, bound))
            ts.append(t_new)
            status = Status.COMPLETED
            break
        reason = check(*S.split(y_new)) if check is not None else None
        if reason:
            status, message = Status.STOPPED, reason
            break
        if np.sign(t_new[-1]) != np.sign(t[-1]) and t[-1] != 0:
            yf, tf = refine_fold(S, y, t, float(t @ (y_new - y)), settings)  # y_new: on that plane
            reason = check(*S.split(yf)) if check is not None else None
            if reason:  # the fold lies beyond the limit: the branch ends before it
                status, message = Status.STOPPED, reason
                break
            folds.append(Fold(len(ys), *S.split(yf), "max" if t[-1] > 0 else "min"))
            ys.append(yf)
            ts.append(tf)
        if o != orient and orient != 0:
            branch_points.append(len(ys))
        orient = o
        if len(ys) > 4 and _near_segment(y_start, y, y_new, chord_new, 0.5 * h):
            ys.append(y_start)  # back at the start: a closed curve, e.g. between two branch points
            ts.append(ts[0])
            status = Status.CLOSED
            break
        ys.append(y_new)
        ts.append(t_new)
        if on_point is not None:
            on_point(lam_new)
        last = (y, t)
        y, t, chord = y_new, t_new, chord_new
        if it <= settings.fast_iter:
            h = min(h * settings.grow, settings.step_max)
        elif it > settings.max_iter // 2:
            h = max(h * settings.shrink, settings.step_min)
        if math.isfinite(settings.chord_tol) and chord > 0:
            h = min(h, curvature_step(last[1], t, chord, settings))
    Y = np.array(ys)
    return Branch(
        x=Y[:, :-1] * S.xs,
        lam=Y[:, -1] * ls,
        tangent_lam=np.array([tt[-1] for tt in ts]),
        folds=tuple(folds),
        status=status,
        message=message or status.value,
        iterations=total_it,
        branch_points=tuple(branch_points),
    )
