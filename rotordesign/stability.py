"""Stability of HB periodic solutions by Floquet multipliers of the full model.

The variational equation about the HB orbit is linear and T-periodic,

    M δq'' + (C + Ω G − B ∂f/∂v(t) Bᵀ) δq' + (K − B ∂f/∂u(t) Bᵀ) δq = 0,

with ∂f/∂u, ∂f/∂v from the force laws' AD Jacobians along the HB orbit u(t) = Bᵀ q(t). The
monodromy matrix Φ (2n × 2n) is the product of one-step maps over a period: on dense models the
exponential midpoint rule expm(h A(t_j+½)) (exact for constant coefficients: stiff, damped modes
decay instead of sitting near −1 as the trapezoidal rule leaves them); on large sparse models the
average-acceleration (trapezoidal) rule with one sparse LU and a rank-k Woodbury update per step.
Both are symmetric, so Richardson extrapolation over N and 2N steps gives fourth order. Stable
means every multiplier μ (eigenvalue of Φ) has |μ| < 1 + tol.

For large models :func:`reduced_system` keeps the low modes plus static attachment modes of the
nonlinear coordinates (what ``frc`` uses). Stability only changes at bifurcations, so
:func:`label_branch` can evaluate a few points per segment between folds and bisect on a change
(a Neimark–Sacker or period-doubling point) instead of every point.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spl

from rotordesign.hb.fourier import basis_matrix
from rotordesign.hb.residual import HarmonicBalance

DENSE_LIMIT = 60


@dataclass(frozen=True)
class StabilityModel:
    """What the Floquet computation needs of a :class:`HarmonicBalance` (duck-typed): a
    system, its placement B, the number of local coordinates, H and the Fourier basis. Lets a
    reduced model be used without building its AFT function."""

    system: object
    B: np.ndarray
    k: int
    n_harmonics: int
    basis: object


def floquet_multipliers(
    hb: HarmonicBalance,
    x: np.ndarray,
    speed: float,
    n_steps: int = 32,
    richardson: bool = True,
    method: str = "auto",
) -> np.ndarray:
    """Eigenvalues of the monodromy matrix about the HB solution ``x`` at ``speed`` [rad/s].

    ``method``: "exponential" (exponential midpoint rule, dense models: exact for constant
    coefficients, so stiff modes decay as they should), "trapezoid" (average acceleration; dense or
    sparse + Woodbury), "auto" = exponential up to ``DENSE_LIMIT`` DOFs. Both are symmetric
    second-order rules whose error expands in even powers of h, so ``richardson`` combines n_steps
    and 2·n_steps as (4 Φ_2N − Φ_N)/3 (fourth order): near a fold the critical multiplier is then
    accurate to ~1e-5 instead of ~1e-2.
    """
    if method == "auto":
        method = "exponential" if hb.system.n_dof <= DENSE_LIMIT else "trapezoid"
    if richardson:
        phi = (
            4 * monodromy(hb, x, speed, 2 * n_steps, method)
            - monodromy(hb, x, speed, n_steps, method)
        ) / 3
    else:
        phi = monodromy(hb, x, speed, n_steps, method)
    mu = np.linalg.eigvals(phi)
    if not np.all(np.isfinite(mu)):
        raise RuntimeError(f"non-finite Floquet multipliers at {speed * 30 / np.pi:.2f} rpm")
    return mu


def monodromy(
    hb: HarmonicBalance, x: np.ndarray, speed: float, n_steps: int, method: str = "trapezoid"
) -> np.ndarray:
    """Monodromy matrix (2n × 2n, state (q, q')) over one period in n_steps steps."""
    system, B, k = hb.system, hb.B, hb.k
    n, h = system.n_dof, 2 * np.pi / speed / n_steps
    if method == "exponential":
        tau_mid = 2 * np.pi * (np.arange(n_steps) + 0.5) / n_steps
        return _monodromy_exponential(system, B, *_linearisation(hb, x, speed, tau_mid), speed, h)
    if method != "trapezoid":
        raise ValueError(f"method must be exponential, trapezoid or auto, got {method!r}")
    tau = 2 * np.pi * np.arange(n_steps + 1) / n_steps
    dfdu, dfdv = _linearisation(hb, x, speed, tau)
    if n <= DENSE_LIMIT:
        return _monodromy_dense(system, B, dfdu, dfdv, speed, h)
    M, K = sp.csc_matrix(system.M), sp.csc_matrix(system.K)
    C0 = sp.csc_matrix(system.damping(speed))
    Q, V = np.hstack([np.eye(n), np.zeros((n, n))]), np.hstack([np.zeros((n, n)), np.eye(n)])
    Kq = lambda j, X: K @ X - B @ (dfdu[j] @ (B.T @ X))  # noqa: E731
    Cv = lambda j, X: C0 @ X - B @ (dfdv[j] @ (B.T @ X))  # noqa: E731
    lu = spl.splu(sp.csc_matrix(M + 0.5 * h * C0 + 0.25 * h * h * K))
    Z = lu.solve(B)
    BZ = B.T @ Z
    for j in range(n_steps):
        rhs = M @ V - 0.5 * h * Cv(j, V) - 0.5 * h * Kq(j, Q) - 0.5 * h * Kq(j + 1, Q + 0.5 * h * V)
        W = 0.5 * h * dfdv[j + 1] + 0.25 * h * h * dfdu[j + 1]  # S = S0 − B W Bᵀ: Woodbury
        y = lu.solve(rhs)
        V_new = y + Z @ np.linalg.solve(np.eye(k) - W @ BZ, W @ (B.T @ y)) if k else y
        Q = Q + 0.5 * h * (V + V_new)
        V = V_new
    return np.vstack([Q, V])


def _monodromy_dense(system, B, dfdu, dfdv, speed, h):
    """Small models: all step matrices at once (batched solves), multiplied as a binary tree."""
    n = system.n_dof
    M, K = sp.csc_matrix(system.M).toarray(), sp.csc_matrix(system.K).toarray()
    C0 = sp.csc_matrix(system.damping(speed)).toarray()
    Kt = K - np.einsum("ia,jab,kb->jik", B, dfdu, B)
    Ct = C0 - np.einsum("ia,jab,kb->jik", B, dfdv, B)
    S = M + 0.5 * h * Ct[1:] + 0.25 * h * h * Kt[1:]
    P = np.linalg.solve(S, M - 0.5 * h * Ct[:-1] - 0.25 * h * h * Kt[1:])
    R = -0.5 * h * np.linalg.solve(S, Kt[:-1] + Kt[1:])
    eye = np.broadcast_to(np.eye(n), P.shape)
    return _chain(np.block([[eye + 0.5 * h * R, 0.5 * h * (eye + P)], [R, P]]))


def _monodromy_exponential(system, B, dfdu, dfdv, speed, h):
    """Π expm(h A(t_mid)): the exponential midpoint rule, coefficients frozen at mid-step."""
    import scipy.linalg as sl

    n = system.n_dof
    M, K = sp.csc_matrix(system.M).toarray(), sp.csc_matrix(system.K).toarray()
    C0 = sp.csc_matrix(system.damping(speed)).toarray()
    Kt = K - np.einsum("ia,jab,kb->jik", B, dfdu, B)
    Ct = C0 - np.einsum("ia,jab,kb->jik", B, dfdv, B)
    A = np.zeros((Kt.shape[0], 2 * n, 2 * n))
    A[:, :n, n:] = np.eye(n)
    A[:, n:, :n] = -np.linalg.solve(M, Kt)
    A[:, n:, n:] = -np.linalg.solve(M, Ct)
    return _chain(sl.expm(h * A))


def _chain(A: np.ndarray) -> np.ndarray:
    """A[N−1] ⋯ A[1] A[0] as a binary tree of batched products."""
    while A.shape[0] > 1:
        if A.shape[0] % 2:
            A = np.concatenate([A[:-2], (A[-1] @ A[-2])[None]])
            continue
        A = A[1::2] @ A[0::2]  # later steps on the left
    return A[0]


def _linearisation(hb: HarmonicBalance, x: np.ndarray, speed: float, tau: np.ndarray):
    k = hb.k
    if k == 0:
        z = np.zeros((tau.size, 0, 0))
        return z, z
    E = basis_matrix(hb.n_harmonics, tau)
    coef = x.reshape(hb.basis.n_coef, k)
    u, v = E @ coef, speed * (E @ (hb.basis.d_tau @ coef))
    _, du, dv = hb.system.local_force.map(tau.size)(u.T, v.T)
    du = np.asarray(du).reshape(k, tau.size, k).transpose(1, 0, 2)
    dv = np.asarray(dv).reshape(k, tau.size, k).transpose(1, 0, 2)
    return du, dv


def is_stable(multipliers: np.ndarray, tol: float = 1e-6) -> bool:
    return bool(np.max(np.abs(multipliers)) < 1.0 + tol)


def label_branch(
    evaluate: Callable[[int], bool],
    n_points: int,
    fold_indices: Sequence[int] = (),
    mode: str = "all",
    per_segment: int = 3,
) -> np.ndarray:
    """Stable flag of every branch point; fold points are marginal and labelled unstable.

    ``mode="all"`` evaluates every point. ``mode="segments"`` evaluates ``per_segment`` points in
    each stretch between folds (always the ones next to each fold) and, where two samples
    disagree, bisects to the switch, so the labels are exact up to the bisection.
    """
    stable = np.zeros(n_points, dtype=bool)
    folds = sorted(set(int(i) for i in fold_indices))
    if mode == "all":
        for i in range(n_points):
            stable[i] = i not in folds and evaluate(i)
        return stable
    if mode != "segments":
        raise ValueError(f"mode must be 'all' or 'segments', got {mode!r}")
    bounds = [-1, *folds, n_points]
    for lo, hi in zip(bounds[:-1], bounds[1:], strict=True):
        first, last = lo + 1, hi - 1
        if first > last:
            continue
        idx = sorted(set(np.linspace(first, last, max(per_segment, 2)).round().astype(int)))
        labels = {i: evaluate(i) for i in idx}
        stable[idx[0]] = labels[idx[0]]
        for a, b in zip(idx[:-1], idx[1:], strict=True):
            lo_, hi_ = a, b
            while labels[lo_] != labels[hi_] and hi_ - lo_ > 1:  # bisect to the switch
                m = (lo_ + hi_) // 2
                labels[m] = evaluate(m)
                if labels[m] == labels[lo_]:
                    lo_ = m
                else:
                    hi_ = m
            stable[a : lo_ + 1] = labels[a]
            stable[hi_ : b + 1] = labels[b]
            stable[lo_ + 1 : hi_] = labels[a]  # empty unless the labels agreed
    return stable


def reduced_system(system, speed_max: float, n_harmonics: int = 1, factor: float = 20.0):
    """Modal reduction for stability of large models: low modes + static attachment modes.

    Keeps every undamped mode of (K, M) below max(factor, 2H + 2) × ``speed_max`` (at least 20)
    and the static shapes K⁻¹B of the nonlinear coordinates, so their quasi-static flexibility is
    exact. The Floquet multipliers that can cross the unit circle belong to modes that the
    T-periodic coefficients (harmonics up to 2H of Ω) can couple; modes far above are omitted.
    """
    import scipy.linalg as sl

    from rotordesign.system import NonlinearElement, SecondOrderSystem

    dense = lambda A: sp.csc_matrix(A).toarray()  # noqa: E731
    M, K, C, G = dense(system.M), dense(system.K), dense(system.C), dense(system.G)
    w2, phi = sl.eigh(K, M)
    w_cut = max(factor, 2 * n_harmonics + 2) * speed_max
    keep = max(int(np.sum(w2 <= w_cut**2)), min(20, len(w2)))
    attach = np.linalg.solve(K, system.placement) if system.n_local else np.zeros((system.n_dof, 0))
    modes = phi[:, :keep]  # M-orthonormal
    # M-orthogonalise the attachment shapes against the kept modes and drop the directions that
    # are (numerically) already in their span — or shared by an SFD and a cubic law on one
    # support — so that TᵀMT stays well conditioned (a near-dependent column made the reduced
    # eigh fail with "not positive definite" on the paper rotor with an SFD at support 2)
    rest = attach - modes @ (modes.T @ M @ attach)
    if rest.shape[1]:
        lam, V = sl.eigh(rest.T @ M @ rest)
        scale = max(float(np.max(np.abs(np.diag(attach.T @ M @ attach)))), np.finfo(float).tiny)
        ok = lam > 1e-12 * scale
        rest = rest @ V[:, ok] / np.sqrt(lam[ok])
    T = np.hstack([modes, rest])
    _, z = sl.eigh(T.T @ K @ T, T.T @ M @ T)  # M-orthonormal basis of the span
    T = T @ z
    nl = tuple(
        NonlinearElement(e.name, e.law, e.params, T.T @ e.placement) for e in system.nonlinear
    )
    exc = system.excitation
    return SecondOrderSystem(
        T.T @ M @ T, T.T @ C @ T, T.T @ G @ T, T.T @ K @ T,
        type(exc)(T.T @ exc.f_cos, T.T @ exc.f_sin, exc.power,
                  None if exc.f_static is None else T.T @ exc.f_static),
        nl,
    )  # fmt: skip
