"""Stability of HB periodic solutions by Floquet multipliers of the full model.

The variational equation about the HB orbit is linear and T-periodic (T = 2π/Ω, or ν · 2π/Ω for
a sub-harmonic orbit of base frequency Ω/ν, see :func:`period`),

    M δq'' + (C + Ω G − B ∂f/∂v(t) Bᵀ) δq' + (K − B ∂f/∂u(t) Bᵀ) δq = 0,

with ∂f/∂u, ∂f/∂v from the force laws' AD Jacobians along the HB orbit u(t) = Bᵀ q(t). The
monodromy matrix Φ (2n × 2n) is the product of one-step maps over a period. Three rules:

* "etd" (default for dense models): the state matrix splits as A(t) = A₀ + P Q(t) Rᵀ, A₀ with the
  period-mean of the force Jacobians and a rank-k periodic remainder acting through the
  nonlinear coordinates only. A₀ is integrated exactly (one matrix exponential per period, not per
  step), the remainder by exponential time differencing with its forcing interpolated linearly
  over each step (the φ₁, φ₂ weights come from the same exponential). Stiff, damped modes decay
  exactly as they should, and a step costs one 2n × 2n product — or, with few nonlinear
  coordinates (2n ≥ 16k, a reduced rotor model), no product of step maps at all: Φ from a block
  triangular system in the 2k coordinates at the nodes (:func:`_etd_products`).
* "exponential": the exponential midpoint rule Π expm(h A(t_j+½)), one exponential per step
  (an independent check of "etd", ~5× slower).
* "trapezoid": the average-acceleration rule with one sparse LU and a rank-k Woodbury update per
  step, for large sparse models used directly.

All three are symmetric second-order rules whose error expands in even powers of h, so
Richardson extrapolation over N and 2N steps gives fourth order. Stable means every multiplier μ
(eigenvalue of Φ) has |μ| < 1 + tol.

For large models :func:`reduced_system` keeps the low modes plus static attachment modes of the
nonlinear coordinates (what ``frc`` uses). Stability only changes at bifurcations, so
:func:`label_branch` can evaluate a few points per segment between folds and bisect on a change
(a Neimark–Sacker or period-doubling point) instead of every point.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import casadi as ca
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spl
from scipy.linalg.blas import dtrsm

from rotordesign.casadi_calls import Buffered, law_jacobians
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
    divisor: int = 1  # the orbit's period in revolutions (a sub-harmonic HB: base frequency Ω/ν)


def floquet_model(hb, speed_max: float):
    """What the Floquet multipliers of ``hb``'s solutions are computed on: ``hb`` itself, or for
    a large model (above ``DENSE_LIMIT`` DOFs) the low modes plus attachment modes of
    :func:`reduced_system` up to ``speed_max`` [rad/s], with the same HB basis and period."""
    system = hb.system
    if system.n_dof <= DENSE_LIMIT:
        return hb
    nu = getattr(hb, "divisor", 1)  # a sub-harmonic HB: base frequency Ω/ν
    reduced = reduced_system(system, speed_max, max(hb.n_harmonics // nu, 1))
    return StabilityModel(reduced, reduced.placement, hb.k, hb.n_harmonics, hb.basis, nu)


def period(hb, speed: float) -> float:
    """The orbit's period [s] at spin speed ``speed`` [rad/s]: ν · 2π/Ω for a model whose HB has
    base frequency Ω/ν (``divisor`` ν; 1 for synchronous HB). The variational equation keeps the
    spin speed in its gyroscopic term (``system.damping(speed)``) whatever the period."""
    return 2 * np.pi * getattr(hb, "divisor", 1) / speed


def floquet_multipliers(
    hb: HarmonicBalance,
    x: np.ndarray,
    speed: float,
    n_steps: int = 32,
    richardson: bool = True,
    method: str = "auto",
) -> np.ndarray:
    """Eigenvalues of the monodromy matrix about the HB solution ``x`` at ``speed`` [rad/s].

    ``method``: "etd", "exponential" or "trapezoid" (see the module docstring); "auto" = etd up
    to ``DENSE_LIMIT`` DOFs, trapezoid (sparse) above. All are exact for constant coefficients
    except the trapezoid's Cayley map. ``richardson`` combines n_steps and 2·n_steps as
    (4 Φ_2N − Φ_N)/3 (fourth order): near a fold the critical multiplier is then accurate to
    ~1e-5 instead of ~1e-2.
    """
    if richardson:
        phi_n, phi_2n = monodromy_pair(hb, x, speed, n_steps, method)
        phi = (4 * phi_2n - phi_n) / 3
    else:
        phi = monodromy(hb, x, speed, n_steps, method)
    return _multipliers(phi, speed)


def monodromy_pair(
    hb: HarmonicBalance, x: np.ndarray, speed: float, n_steps: int, method: str = "auto"
) -> tuple[np.ndarray, np.ndarray]:
    """(Φ_N, Φ_2N), N = n_steps, for Richardson extrapolation (see :func:`monodromy_levels`)."""
    return tuple(monodromy_levels(hb, x, speed, n_steps, 2, method))


def monodromy_levels(
    hb: HarmonicBalance,
    x: np.ndarray,
    speed: float,
    n_steps: int,
    levels: int,
    method: str = "auto",
) -> list[np.ndarray]:
    """[Φ_N, Φ_2N, …, Φ_{2^(L−1)N}], N = n_steps, L = levels. ETD computes all from one
    linearisation on 2^(L−1)N + 1 nodes and one matrix exponential (each coarser level's is the
    square of the finer one's)."""
    if method == "auto":
        method = "etd" if hb.system.n_dof <= DENSE_LIMIT else "trapezoid"
    if method != "etd":
        return [monodromy(hb, x, speed, n_steps * 2**j, method) for j in range(levels)]
    n_fine = n_steps * 2 ** (levels - 1)
    tau = 2 * np.pi * np.arange(n_fine + 1) / n_fine
    dfdu, dfdv = _linearisation(hb, x, speed, tau)
    h = period(hb, speed) / n_fine
    system = hb.system.at_speed(speed)  # bearings tabulated over speed: frozen at this one
    return _monodromy_etd(system, hb.B, dfdu, dfdv, speed, h, levels)[::-1]


def monodromy(
    hb: HarmonicBalance, x: np.ndarray, speed: float, n_steps: int, method: str = "trapezoid"
) -> np.ndarray:
    """Monodromy matrix (2n × 2n, state (q, q')) over one period in n_steps steps."""
    system, B, k = hb.system.at_speed(speed), hb.B, hb.k  # tabulated bearings frozen at Ω
    n, h = system.n_dof, period(hb, speed) / n_steps
    if method == "auto":
        method = "etd" if n <= DENSE_LIMIT else "trapezoid"
    if method == "exponential":
        tau_mid = 2 * np.pi * (np.arange(n_steps) + 0.5) / n_steps
        return _monodromy_exponential(system, B, *_linearisation(hb, x, speed, tau_mid), speed, h)
    if method not in ("trapezoid", "etd"):
        raise ValueError(f"method must be etd, exponential, trapezoid or auto, got {method!r}")
    tau = 2 * np.pi * np.arange(n_steps + 1) / n_steps
    dfdu, dfdv = _linearisation(hb, x, speed, tau)
    if method == "etd":
        return _monodromy_etd(system, B, dfdu, dfdv, speed, h)
    if n <= DENSE_LIMIT:
        return _monodromy_dense(system, B, dfdu, dfdv, speed, h)
    M, K = sp.csc_matrix(system.M), sp.csc_matrix(system.stiffness(speed))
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
    M, K, C0 = _dense(system.M), _dense(system.stiffness(speed)), _dense(system.damping(speed))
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
    M, K, C0 = _dense(system.M), _dense(system.stiffness(speed)), _dense(system.damping(speed))
    Kt = K - np.einsum("ia,jab,kb->jik", B, dfdu, B)
    Ct = C0 - np.einsum("ia,jab,kb->jik", B, dfdv, B)
    A = np.zeros((Kt.shape[0], 2 * n, 2 * n))
    A[:, :n, n:] = np.eye(n)
    A[:, n:, :n] = -np.linalg.solve(M, Kt)
    A[:, n:, n:] = -np.linalg.solve(M, Ct)
    return _chain(sl.expm(h * A))


def _monodromy_etd(system, B, dfdu, dfdv, speed, h, levels: int = 0, chain: bool = True):
    """Exponential time differencing on A(t) = A₀ + P Q(t) Rᵀ (module docstring).

    With q(t) = Q(t) Rᵀ z the periodic part of the nonlinear force's linearisation (k values) and
    P = [0; M⁻¹B], one step is exact for q linear over the step:
    z₊ = E z + W₁ q + W₂ q₊, E = e^{hA₀}, W₁ = h(φ₁ − φ₂)(hA₀)P, W₂ = hφ₂(hA₀)P, all read off
    one exponential of an augmented matrix (Higham, Functions of Matrices, thm 10.11). q₊
    depends on z₊ only through the 2k values Rᵀz₊, so the implicit step is a 2k × 2k solve.

    ``levels`` > 0: the list [Φ_h, Φ_2h, Φ_4h, …] of that length, each coarser one on every
    other node of the finer one with the same A₀, whose augmented exponential is the square of
    the finer one's. ``chain=False`` (with levels = 0): the step maps (N, 2n, 2n), not their
    product (to follow a Floquet mode through the period).
    """
    import scipy.linalg as sl

    n, k = system.n_dof, B.shape[1]
    m = 2 * n
    M, K, C0 = _dense(system.M), _dense(system.stiffness(speed)), _dense(system.damping(speed))
    du_bar, dv_bar = dfdu[:-1].mean(axis=0), dfdv[:-1].mean(axis=0)  # nodes 0..N−1: one period
    Minv = np.linalg.solve(M, np.hstack([K - B @ du_bar @ B.T, C0 - B @ dv_bar @ B.T, B]))
    X = np.zeros((m + 2 * k, m + 2 * k))  # h [[A₀, P, 0], [0, 0, I/h], [0, 0, 0]]
    X[:n, n:m] = h * np.eye(n)
    X[n:m, :m] = -h * Minv[:, :m]  # −M⁻¹K̄, −M⁻¹C̄
    X[n:m, m : m + k] = h * Minv[:, m:]  # P = M⁻¹B
    X[m : m + k, m + k :] = np.eye(k)
    Q = np.concatenate([dfdu - du_bar, dfdv - dv_bar], axis=2)  # (N+1, k, 2k)
    R = np.zeros((2 * k, m))  # Rᵀ z = (u, v) of the nonlinear coordinates
    R[:k, :n], R[k:, n:] = B.T, B.T
    Ex = sl.expm(X)
    if not chain:
        return _etd_steps(Ex, h, h, Q, R, m, k)
    exs = [Ex]  # the augmented exponentials of the steps h, 2h, 4h, …
    for _ in range(max(levels, 1) - 1):
        exs.append(exs[-1] @ exs[-1])
    if m < LIFT_RATIO * 2 * k:  # few states per nonlinear coordinate: the maps' product is faster
        out = [
            _chain(_etd_steps(ex, 2.0**j * h, h, Q[:: 2**j], R, m, k)) for j, ex in enumerate(exs)
        ]
    else:
        out = _etd_products(exs, h, Q, R, m, k)
    return out if levels else out[0]


def _etd_steps(Ex, step, h, Q, R, m, k):
    """The step maps (N, m, m), N = len(Q) − 1, from the augmented exponential Ex of the step
    ``step``: its blocks are e^{τA₀}, τφ₁P and τ²φ₂P/h (τ = step; X was built with I/h in its
    corner). Step j: z₊ = (I + W₂ gain_j Rᵀ)(E + W₁ Q_j Rᵀ) z (q₊ = gain_j Rᵀ(E + W₁ Q_j Rᵀ) z,
    gain_j = Q_{j+1} (I − RᵀW₂ Q_{j+1})⁻¹), i.e. E + [W₁, W₂] [Q_j Rᵀ; gain_j Rᵀ(E + W₁ Q_j Rᵀ)],
    formed with 2k-row products only."""
    E, F1, W2 = Ex[:m, :m], Ex[:m, m : m + k], Ex[:m, m + k :] * (h / step)
    W1 = F1 - W2
    lhs = np.eye(2 * k) - (R @ W2) @ Q[1:]
    gain = np.linalg.solve(lhs.transpose(0, 2, 1), Q[1:].transpose(0, 2, 1)).transpose(0, 2, 1)
    n_steps = Q.shape[0] - 1
    Z = np.empty((n_steps, 2 * k, 4 * k))  # Y_j = Z_j [Rᵀ; RᵀE] (2k × m) with the above
    Z[:, :k, : 2 * k] = Q[:-1]
    Z[:, :k, 2 * k :] = 0.0
    Z[:, k:, : 2 * k] = gain @ ((R @ W1) @ Q[:-1])
    Z[:, k:, 2 * k :] = gain
    Y = Z.reshape(n_steps * 2 * k, 4 * k) @ np.vstack([R, R @ E])
    steps = np.matmul(np.hstack([W1, W2]), Y.reshape(n_steps, 2 * k, m))
    steps += E
    return steps


# the step maps are not multiplied (_etd_products) for m ≥ LIFT_RATIO · 2k states (measured
# break-even at m ≈ 8 · 2k: 48 states, 6 coordinates), in chunks of up to LIFT_STEPS steps
# (the triangular system's size grows as N)
LIFT_RATIO = 8
LIFT_STEPS = 16


def _etd_products(exs, h, Q, R, m, k):
    """Φ of every level j (step 2ʲh on the nodes Q[::2ʲ], augmented exponential exs[j]) without
    multiplying the N step maps together (N − 1 products of m × m each).

    With s_i = Rᵀ z_i the 2k nonlinear coordinates at node i and q_i = Q_i s_i, the steps read
    z_{i+1} = E z_i + W₁ q_i + W₂ q_{i+1}, so z_i = E^i z₀ + Σ_{l<i} E^{i−1−l} (W₁ q_l + W₂ q_{l+1})
    and s_i = Rᵀ z_i is a block lower triangular system for s_1..s_N (its diagonal blocks
    I − RᵀW₂ Q_i are the implicit steps' 2k × 2k systems; forward substitution would be the
    step-by-step recursion), then Φ = E^N + Σ_l (E^{N−1−l} W₁ + E^{N−l} W₂) Q_l s_l. Its blocks
    need Rᵀ E^p (2k rows) and E^p W (2k columns) only, by doubling with E^(2^i), and E^N; all
    levels share the finest step's E = e^{hA₀} (E of the step 2ʲh is E^(2ʲ)), so Rᵀ E^p is
    computed once. More than LIFT_STEPS steps are taken in chunks of that many (the chunks'
    maps multiplied): the system's size and cost grow as N² and N² m."""
    n_fine, r = Q.shape[0] - 1, 2 * k
    pows = [ex[:m, :m] for ex in exs]  # E^(2^i): the exponentials' leading blocks, then squares
    chunks = [min(LIFT_STEPS, n_fine >> j) for j in range(len(exs))]  # steps per chunk
    span = max(c << j for j, c in enumerate(chunks))  # the longest chunk, in fine steps
    while 2 ** len(pows) <= span:
        pows.append(pows[-1] @ pows[-1])
    P = _doubled(R, pows, span + 1).reshape(span + 1, r, m)  # Rᵀ E^p, p = 0..span
    Ws = []
    for j, ex in enumerate(exs):
        W = ex[:m, m:].copy()  # [W₁, W₂]: τφ₁P − W₂ and W₂ = τ²φ₂P/h · h/τ
        W[:, k:] *= 1 / 2**j
        W[:, :k] -= W[:, k:]
        Ws.append(W)
    # the implicit steps' systems I − RᵀW₂ Q_i (node i ≥ 1) of every level, inverted at once
    nodes = [Q[2**j :: 2**j] for j in range(len(exs))]
    lhs = [np.eye(r) - (R @ W[:, k:]) @ q for W, q in zip(Ws, nodes, strict=True)]
    D_inv = np.linalg.inv(np.concatenate(lhs)) if k else np.zeros((n_fine, 0, 0))
    out, start = [], 0
    for j, (W, c) in enumerate(zip(Ws, chunks, strict=True)):
        Qj, d = Q[:: 2**j], 2**j
        N = Qj.shape[0] - 1
        Pj = P[: c * d + 1 : d]  # Rᵀ E_j^p, p = 0..c
        C = _doubled(W.T, [E.T for E in pows[j:]], c).reshape(c, r, m)  # (E_j^p W)ᵀ, p < c
        maps = []
        for a in range(0, N, c):
            b = min(a + c, N)
            E_c = _power(pows, (b - a) * d)
            if not k:
                maps.append(E_c)
                continue
            maps.append(_lifted(Qj[a : b + 1], Pj, C, E_c, D_inv[start + a : start + b], W, R))
        start += N
        out.append(maps[0] if len(maps) == 1 else _chain(np.array(maps)))
    return out


def _lifted(Q, P, C, E_N, D_inv, W, R):
    """Φ over the N = len(Q) − 1 steps of Q (see :func:`_etd_products`): P[p] = Rᵀ E^p and
    C[p] = (E^p W)ᵀ for p < N, E_N = E^N, D_inv[i] = (I − RᵀW₂ Q_{i+1})⁻¹."""
    N, k = Q.shape[0] - 1, Q.shape[1]
    r, m = 2 * k, R.shape[1]
    T = (P[: N + 1].reshape((N + 1) * r, m) @ W).reshape(N + 1, r, r)  # Rᵀ E^p [W₁, W₂]
    S = T[:-1, :, k:].copy()  # coefficient of q_l in s_i, p = i − l: RᵀE^{p−1}W₁ + RᵀE^pW₂
    S[1:] += T[:-2, :, :k]
    SQ = S.reshape(N * r, k) @ Q[1:].transpose(1, 0, 2).reshape(k, N * r)  # S_p Q_l
    flat, below = _lower_blocks(N, r)
    q0 = Q[0] @ R  # q₀ = Q₀ Rᵀ z₀
    # block rows i = 1..N of [L | rhs], L strictly lower (l < i), scaled by D_i⁻¹
    Lr = np.empty((N * r, N * r + m))
    np.multiply(np.take(SQ, flat), below, out=Lr[:, : N * r])
    Lr[:, N * r :] = P[1 : N + 1].reshape(N * r, m) + T[:-1, :, :k].reshape(N * r, k) @ q0
    Lr = np.matmul(D_inv, Lr.reshape(N, r, -1)).reshape(N * r, -1)
    # (I − D⁻¹L) s = D⁻¹ rhs, unit lower triangular, solved transposed: sᵀ (I − ·)ᵀ = ·ᵀ
    L = np.negative(Lr[:, : N * r])
    s = dtrsm(1.0, L.T, Lr[:, N * r :].T, side=1, lower=0, diag=1).T.reshape(N, r, m)
    q = np.concatenate([q0[None], np.matmul(Q[1:], s)])  # (N + 1, k, m)
    D = np.zeros((N + 1, k, m))  # (E^{N−1−l} W₁ + E^{N−l} W₂)ᵀ
    D[:-1] = C[N - 1 :: -1, :k]
    D[1:] += C[N - 1 :: -1, k:]
    return E_N + D.reshape((N + 1) * k, m).T @ q.reshape((N + 1) * k, m)


def _power(pows, p: int):
    """E^p from pows[i] = E^(2^i)."""
    bits = [i for i in range(p.bit_length()) if p >> i & 1]
    out = pows[bits[0]]
    for i in bits[1:]:
        out = pows[i] @ out
    return out


def _doubled(S, pows, count):
    """[S; S E; S E²; …] (count blocks of S's rows) by doubling: pows[i] = E^(2^i)."""
    rows = S.shape[0]
    out = np.empty((count * rows, S.shape[1]))
    out[:rows], have = S, rows
    for E2 in pows:
        if have >= count * rows:
            break
        c = min(have, count * rows - have)
        np.matmul(out[:c], E2, out=out[have : have + c])
        have += c
    return out


_LOWER: dict[tuple[int, int], tuple[np.ndarray, np.ndarray]] = {}


def _lower_blocks(N: int, r: int):
    """Block (i, l) (1 ≤ l ≤ i ≤ N, r × r) of the system for s_1..s_N is S_{i−l} Q_l, read off
    SQ[(p, a), (l, c)] = S_p Q_l: the flat indices into SQ, and 1 strictly below the block
    diagonal (l < i), 0 on and above it (the diagonal blocks are scaled to I)."""
    hit = _LOWER.get((N, r))
    if hit is None:
        i, a = np.divmod(np.arange(N * r), r)
        lag = np.maximum(i[:, None] - i[None, :], 0)  # (row, col) → p = i − l
        flat = (lag * r + a[:, None]) * (N * r) + np.arange(N * r)[None, :]
        below = (i[:, None] > i[None, :]).astype(float)
        if len(_LOWER) > 16:
            _LOWER.clear()
        hit = _LOWER[N, r] = (flat, below)
    return hit


def _dense(A) -> np.ndarray:
    """A as a dense array: a sparse round trip costs ~0.1 ms, as much as a small model's step
    maps, and a monodromy needs three."""
    return A.toarray() if sp.issparse(A) else np.asarray(A, dtype=float)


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
    E = _basis_at(hb.n_harmonics, tau)
    coef = x.reshape(hb.basis.n_coef, k)
    u, v = E @ coef, (2 * np.pi / period(hb, speed)) * (E @ (hb.basis.d_tau @ coef))
    N, system = tau.size, hb.system
    du, dv = np.zeros((N, k, k)), np.zeros((N, k, k))  # block diagonal: one block per element
    for e, sl in zip(system.nonlinear, system.local_slices(), strict=True):
        P = np.broadcast_to(e.params[:, None], (e.params.size, N))  # mapped: one per sample
        ju, jv = _law_jacobians(e.law.function, N)(u[:, sl].T, v[:, sl].T, P)
        m = sl.stop - sl.start  # (m, N·m) = N blocks side by side → (N, m, m)
        du[:, sl, sl] = ju.reshape(m, N, m).transpose(1, 0, 2)
        dv[:, sl, sl] = jv.reshape(m, N, m).transpose(1, 0, 2)
    return du, dv


# A monodromy is evaluated at a few dozen points per branch with the same samples each time:
# the basis at the sample times and the laws' buffered Jacobian Functions are built once (a
# plain CasADi call costs ~50–150 µs, the buffered one ~5 µs; see casadi_calls.py).
_BASES: dict[tuple[int, bytes], np.ndarray] = {}
_JACOBIANS: dict[tuple[int, int], tuple] = {}


def _basis_at(n_harmonics: int, tau: np.ndarray) -> np.ndarray:
    key = (n_harmonics, tau.tobytes())
    E = _BASES.get(key)
    if E is None:
        if len(_BASES) > 64:
            _BASES.clear()
        E = _BASES[key] = basis_matrix(n_harmonics, tau)
    return E


def _law_jacobians(f, n: int) -> Buffered:
    hit = _JACOBIANS.get((id(f), n))
    if hit is None or hit[0] is not f:  # f kept alive, so its id is not reused meanwhile
        if len(_JACOBIANS) > 64:
            _JACOBIANS.clear()
        g = law_jacobians(f, n)
        args = g.sx_in() if g.is_a("SXFunction") else g.mx_in()
        dense = ca.Function("dense_jacobians", args, [ca.densify(o) for o in g(*args)])
        hit = _JACOBIANS[id(f), n] = (f, Buffered(dense))  # dense: a fixed (m, N·m) layout
    return hit[1]


@dataclass(frozen=True)
class PointStability:
    """The Floquet multipliers of one periodic solution, converged as :func:`point_stability`
    says, and how many lie outside the unit circle (|μ| ≥ 1 + tol)."""

    multipliers: np.ndarray
    n_steps: int  # N: the multipliers are the Richardson estimate of 2N and 4N steps
    tol: float = 1e-6

    @property
    def n_unstable(self) -> int:
        return int(np.sum(np.abs(self.multipliers) >= 1 + self.tol))

    @property
    def stable(self) -> bool:
        return self.n_unstable == 0


def point_stability(
    hb: HarmonicBalance, x: np.ndarray, speed: float, tol: float = 1e-6, n_max: int = 256
) -> PointStability:
    """Floquet multipliers with the step count doubled until the stability label is certain.

    Two Richardson estimates, R₁ from (N, 2N) and R₂ from (2N, 4N) steps. Each multiplier of R₂
    is compared with the nearest one of R₁: in the asymptotic range that distance is R₁'s error,
    ~16× R₂'s. The label is trusted once every multiplier of R₂ is farther from the circle
    |μ| = 1 + tol than that distance and R₁ and R₂ count as many multipliers outside it;
    otherwise N is doubled. Per multiplier, not by the spectral radius: at too few steps a
    critical real multiplier can sit, unresolved, below a well-converged complex pair and the
    radius converge to the wrong mode (weak-film SFD at support 3, H = 3: ρ − 1 = −0.074 at
    8/16 and 16/32 steps, +0.014 converged). The finest of the three step counts starts at the
    AFT's samples per period (16 at H = 1): the HB orbit is resolved no finer than that. Away
    from bifurcations that first try decides; next to a fold it refines to 128 or 256 steps.
    Returns R₂ (and N): :func:`multipliers_at` with that N gives the same estimate elsewhere.
    """
    n = 4
    while 4 * n < hb.basis.n_time:
        n *= 2
    while True:
        phi_n, phi_2n, phi_4n = monodromy_levels(hb, x, speed, n, 3)
        mu1 = _multipliers((4 * phi_2n - phi_n) / 3, speed)
        mu2 = _multipliers((4 * phi_4n - phi_2n) / 3, speed)
        change = _matched_change(mu2, mu1)
        margin = np.abs(np.abs(mu2) - (1 + tol))
        outside = np.sum(np.abs(mu2) >= 1 + tol)
        certain = np.all(margin > change) and outside == np.sum(np.abs(mu1) >= 1 + tol)
        if certain or 4 * n >= n_max:
            return PointStability(mu2, n, tol)
        n *= 2


def _matched_change(mu2: np.ndarray, mu1: np.ndarray) -> np.ndarray:
    """|μ₂ − μ₁| of each multiplier of μ₂ and its own counterpart in μ₁, the pairs matched one to
    one (least total distance): by nearest neighbour, two of μ₂ could claim one of μ₁ and an
    unresolved multiplier look converged (a 92-DOF rotor at H = 3: the critical real multiplier
    0.9796 at 32/64 steps sat next to a pair 0.982 at 16/32 and passed as certain, while it is
    1.0256 converged)."""
    from scipy.optimize import linear_sum_assignment

    d = np.abs(mu2[:, None] - mu1[None, :])
    rows, cols = linear_sum_assignment(d)
    out = np.empty(mu2.size)
    out[rows] = d[rows, cols]
    return out


def stable_point(
    hb: HarmonicBalance, x: np.ndarray, speed: float, tol: float = 1e-6, n_max: int = 256
) -> bool:
    """Stability label with the step count doubled until it is certain (:func:`point_stability`)."""
    return point_stability(hb, x, speed, tol, n_max).stable


def multipliers_at(hb: HarmonicBalance, x: np.ndarray, speed: float, n_steps: int) -> np.ndarray:
    """The multipliers as :func:`point_stability` estimates them at its N = ``n_steps``: the
    Richardson combination of 2N and 4N steps (for locating a bifurcation between two points)."""
    return floquet_multipliers(hb, x, speed, 2 * n_steps, richardson=True)


def floquet_mode(
    hb: HarmonicBalance, x: np.ndarray, speed: float, mu: complex, n_steps: int = 64
) -> tuple[complex, np.ndarray]:
    """The Floquet mode of the multiplier nearest ``mu`` in the nonlinear coordinates.

    δu(t) = e^{βt} p(t) with p T-periodic, β = ln μ / T (principal branch); returns (β, P):
    the Fourier coefficients P[m] (m = −M..M, M = n_steps // 2 − 1, rows; k columns) of p, so
    that δu(t) = Σ_m P[m] e^{(β + i m ω) t}, ω = 2π / T the orbit's base frequency. The mode is
    followed through one period by the ETD step maps (exact for the linearised equation up to
    the steps' h² error); its phase and scale are those of the eigenvector of Φ.
    """
    tau = 2 * np.pi * np.arange(n_steps + 1) / n_steps
    dfdu, dfdv = _linearisation(hb, x, speed, tau)
    T = period(hb, speed)
    h = T / n_steps
    system = hb.system.at_speed(speed)  # bearings tabulated over speed: frozen at this one
    steps = _monodromy_etd(system, hb.B, dfdu, dfdv, speed, h, chain=False)
    lam, vec = np.linalg.eig(_chain(steps))
    j = int(np.argmin(np.abs(lam - mu)))
    z, n = vec[:, j], hb.system.n_dof
    samples = np.empty((n_steps, hb.k), dtype=complex)
    for i in range(n_steps):
        samples[i] = hb.B.T @ z[:n]
        z = steps[i] @ z
    beta = np.log(lam[j]) / T
    t = tau[:-1] * T / (2 * np.pi)
    p = samples * np.exp(-beta * t)[:, None]
    coef = np.fft.fft(p, axis=0) / n_steps  # p_j = Σ_m P_m e^{i m τ_j}
    M = n_steps // 2 - 1
    return complex(beta), np.concatenate([coef[-M:], coef[: M + 1]])


MAX_GAP = 8  # "segments": samples at most this many points apart where a multiplier is NEAR
NEAR = 0.1  # ... the unit circle: ||μ| − 1| below this at either end of an interval
CROSSING_SAFETY = 2.0  # a multiplier's path between two samples taken ≤ this × its chord


def _sample_branch(
    evaluate, n_points: int, fold_indices, mode: str, per_segment: int, spectrum=None,
    tol: float = 1e-6,
) -> list:  # fmt: skip
    """``evaluate(i)`` (a label) at every point or by segments between folds; None at the folds
    (not evaluated).

    By segments: ``per_segment`` points in each stretch, then every interval between two
    evaluated points is halved while their labels differ, or while ``spectrum(i)`` (the
    multipliers, after ``evaluate(i)``) says a multiplier may have left and re-entered the
    circle |μ| = 1 + tol in between (:func:`_may_cross`), or while it is longer than
    ``MAX_GAP`` points and a multiplier at either end lies within ``NEAR`` of the circle (always,
    without ``spectrum``). So a stretch where stability is lost and regained (a period-doubling
    or Neimark–Sacker window between two samples) is found, and so is a second change between
    two samples whose labels differ; a branch whose multipliers all stay well inside the circle
    (a damped rotor away from its bifurcations) is settled by the first few.
    """
    labels: list = [None] * n_points
    folds = sorted(set(int(i) for i in fold_indices))
    if mode == "all":
        for i in range(n_points):
            labels[i] = None if i in folds else evaluate(i)
        return labels
    if mode != "segments":
        raise ValueError(f"mode must be 'all' or 'segments', got {mode!r}")
    bounds = [-1, *folds, n_points]
    for lo, hi in zip(bounds[:-1], bounds[1:], strict=True):
        first, last = lo + 1, hi - 1
        if first > last:
            continue
        idx = sorted(set(np.linspace(first, last, max(per_segment, 2)).round().astype(int)))
        seen = {i: evaluate(i) for i in idx}
        pending = list(zip(idx[:-1], idx[1:], strict=True))
        while pending:
            a, b = pending.pop()
            if b - a < 2:
                continue
            if seen[a] != seen[b] or _unresolved(spectrum, a, b, tol):
                m = (a + b) // 2
                seen[m] = evaluate(m)
                pending += [(a, m), (m, b)]
        keys = sorted(seen)
        for a, b in zip(keys[:-1], keys[1:], strict=True):
            labels[a:b] = [seen[a]] * (b - a)  # labels agree where a gap is left (b − a > 1)
        labels[keys[-1]] = seen[keys[-1]]
    return labels


def _unresolved(spectrum, a: int, b: int, tol: float) -> bool:
    """Whether the interval between the evaluated points a < b (equal labels) needs a sample
    inside (:func:`_sample_branch`)."""
    if spectrum is None:
        return b - a > MAX_GAP
    mu_a, mu_b = spectrum(a), spectrum(b)
    if _may_cross(mu_a, mu_b, tol):
        return True
    near = min(np.min(np.abs(np.abs(mu) - 1.0), initial=np.inf) for mu in (mu_a, mu_b))
    return b - a > MAX_GAP and near < NEAR


def _may_cross(mu_a: np.ndarray, mu_b: np.ndarray, tol: float) -> bool:
    """Whether some multiplier may have crossed the circle |μ| = 1 + tol (out and back, or an
    odd number of times) between two points with these multipliers.

    The moduli sorted in descending order are continuous along the branch; for the k-th to reach
    the circle in between, it travels at least its distance from the circle at both ends. With
    its path no longer than ``CROSSING_SAFETY`` × the change of the modulus between the ends,
    that cannot happen unless the change is at least half the sum of those distances. Moduli,
    not positions: a lightly damped multiplier that turns fast along the circle (its phase is
    ω T, T = 2π/Ω) does not come nearer to it.
    """
    r = 1.0 + tol
    ra, rb = -np.sort(-np.abs(mu_a)), -np.sort(-np.abs(mu_b))
    return bool(np.any(CROSSING_SAFETY * np.abs(rb - ra) >= np.abs(ra - r) + np.abs(rb - r)))


def _multipliers(phi: np.ndarray, speed: float) -> np.ndarray:
    mu = np.linalg.eigvals(phi)
    if not np.all(np.isfinite(mu)):
        raise RuntimeError(f"non-finite Floquet multipliers at {speed * 30 / np.pi:.2f} rpm")
    return mu


def is_stable(multipliers: np.ndarray, tol: float = 1e-6) -> bool:
    return bool(np.max(np.abs(multipliers)) < 1.0 + tol)


def label_branch(
    evaluate: Callable[[int], bool],
    n_points: int,
    fold_indices: Sequence[int] = (),
    mode: str = "all",
    per_segment: int = 3,
    spectrum: Callable[[int], np.ndarray] | None = None,
) -> np.ndarray:
    """Stable flag of every branch point; fold points are marginal and labelled unstable.

    ``mode="all"`` evaluates every point. ``mode="segments"`` evaluates ``per_segment`` points in
    each stretch between folds (always the ones next to each fold) and halves every interval
    where two samples disagree, where it is longer than ``MAX_GAP`` points (only near the unit
    circle, given ``spectrum(i)``, the multipliers of an evaluated point) or where a multiplier
    may have crossed the circle and come back (:func:`_sample_branch`), so the labels are exact
    up to the bisection.
    """
    labels = _sample_branch(evaluate, n_points, fold_indices, mode, per_segment, spectrum)
    return np.array([bool(v) for v in labels], dtype=bool)


def count_branch(
    evaluate: Callable[[int], int],
    n_points: int,
    fold_indices: Sequence[int] = (),
    mode: str = "all",
    per_segment: int = 3,
    spectrum: Callable[[int], np.ndarray] | None = None,
) -> np.ndarray:
    """Like :func:`label_branch` with ``evaluate(i)`` the number of unstable multipliers: the
    bisection then also finds a change on an unstable stretch (a second pair leaving the circle).
    Fold points get −1 (not evaluated)."""
    labels = _sample_branch(evaluate, n_points, fold_indices, mode, per_segment, spectrum)
    return np.array([-1 if v is None else int(v) for v in labels], dtype=int)


def reduced_system(system, speed_max: float, n_harmonics: int = 1, factor: float = 20.0):
    """Modal reduction for stability of large models: low modes + static attachment modes.

    Keeps every undamped mode of (K, M) below max(factor, 2H + 2) × ``speed_max`` (at least 20)
    and the static shapes K⁻¹B of the nonlinear coordinates, so their quasi-static flexibility is
    exact. The Floquet multipliers that can cross the unit circle belong to modes that the
    T-periodic coefficients (harmonics up to 2H of Ω) can couple; modes far above are omitted.

    Sparse throughout (cost ∝ n): the low modes by shift-invert Lanczos (:func:`low_modes`) —
    of one bending plane where K and M split into two identical planes
    (:mod:`rotordesign.hb.planes`; the other plane's modes are its mirror images, so no doubled
    eigenvalue reaches Lanczos) — and K⁻¹B by one LU (:func:`_lu`: banded for an FE shaft).
    """
    import scipy.linalg as sl

    from rotordesign.hb.planes import split_entries
    from rotordesign.linalg import entries
    from rotordesign.system import LinearElement, NonlinearElement, SecondOrderSystem

    M, K, C, G = (sp.csc_matrix(A, dtype=float) for A in (system.M, system.K, system.C, system.G))
    n = K.shape[0]
    # bearings tabulated over speed (not in K): the basis from K at mid-range, their static
    # shapes kept too, and they stay elements of the reduced system (projected exactly)
    tabulated = system.speed_dependent
    Kb = sp.csc_matrix(system.stiffness(0.5 * speed_max), dtype=float) if tabulated else K
    w_cut = max(factor, 2 * n_harmonics + 2) * speed_max
    n_min = min(20, n)
    ke, me = entries(Kb)[:3], entries(M)[:3]
    none = (np.zeros(0, dtype=int), np.zeros(0, dtype=int), np.zeros(0))
    split = split_entries([ke, me, ke, none], system.dof_labels, n)  # K, M only
    if split is None:
        modes = low_modes(Kb, M, w_cut**2, n_min)
    else:
        p1, p2 = split.p1, split.p2
        if p1.size <= DENSE_MODES:  # the same entries, without sparse fancy indexing (~0.1 ms)
            Kh, Mh = (_dense(A)[np.ix_(p1, p1)] for A in (Kb, M))
        else:
            Kh, Mh = Kb[p1][:, p1], M[p1][:, p1]
        half = low_modes(Kh, Mh, w_cut**2, (n_min + 1) // 2)
        modes = np.zeros((n, 2 * half.shape[1]))
        modes[p1, : half.shape[1]] = half
        modes[p2, half.shape[1] :] = split.sign[:, None] * half  # K2 = S K1 S, M2 = S M1 S
    placement = np.hstack([system.placement] + [e.placement for e in tabulated])
    attach = _lu(Kb).solve(placement) if placement.shape[1] else np.zeros((n, 0))
    # M-orthogonalise the attachment shapes against the kept modes and drop the directions that
    # are (numerically) already in their span — or shared by an SFD and a cubic law on one
    # support — so that TᵀMT stays well conditioned (a near-dependent column made the reduced
    # eigh fail with "not positive definite" on the paper rotor with an SFD at support 2)
    M_attach = M @ attach
    rest = attach - modes @ (modes.T @ M_attach)
    if rest.shape[1]:
        lam, V = sl.eigh(rest.T @ (M @ rest))
        scale = max(float(np.max(np.abs(np.diag(attach.T @ M_attach)))), np.finfo(float).tiny)
        ok = lam > 1e-12 * scale
        rest = rest @ V[:, ok] / np.sqrt(lam[ok])
    T = np.hstack([modes, rest])
    KT, MT = Kb @ T, M @ T
    _, z = sl.eigh(T.T @ KT, T.T @ MT)  # M-orthonormal basis of the span
    T = T @ z
    nl = tuple(
        NonlinearElement(e.name, e.law, e.params, T.T @ e.placement) for e in system.nonlinear
    )
    exc = system.excitation
    project = lambda A: T.T @ (A @ T)  # noqa: E731
    return SecondOrderSystem(
        project(M), project(C), project(G), project(K),
        type(exc)(T.T @ exc.f_cos, T.T @ exc.f_sin, exc.power,
                  None if exc.f_static is None else T.T @ exc.f_static),
        nl,
        linear=tuple(LinearElement(e.name, e.support, T.T @ e.placement, e.k, e.c)
                     for e in tabulated),
    )  # fmt: skip


DENSE_MODES = 200  # up to this many DOFs, LAPACK's dense eigh beats shift-invert Lanczos


def low_modes(K, M, w2_max: float, n_min: int) -> np.ndarray:
    """M-orthonormal undamped modes of (K, M) (sparse, or dense up to ``DENSE_MODES`` DOFs; K
    positive definite) with ω² < w2_max, at least ``n_min`` of them, in ascending order, (n × m).

    Dense up to ``DENSE_MODES`` DOFs; above, ARPACK in shift-invert mode about 0 (one LU of K,
    :func:`_lu`; M-products by BLAS's band product for a banded M) for a growing number of
    modes until the last one found lies above w2_max. ARPACK failures (no convergence, or errors
    such as "no shifts could be applied") are retried with a larger Krylov space and then
    answered by the dense solve, which always works.
    """
    import scipy.linalg as sl

    n = K.shape[0]
    n_min = min(n_min, n)
    if n > DENSE_MODES:
        count, lu = max(n_min, 20), _lu(K)
        op = spl.LinearOperator((n, n), matvec=lu.solve, dtype=float)
        M_op = _band_operator(M)
        v0 = np.ones(n)  # deterministic start: the same modes every run
        while count < n // 2:
            found = _arpack_modes(K, M_op, op, count, v0)
            if found is None:
                break  # ARPACK failed twice: dense below
            w2, phi = found
            if w2[-1] >= w2_max:
                keep = max(int(np.searchsorted(w2, w2_max)), n_min)
                return phi[:, :keep]
            count *= 2
    Kd, Md = _dense(K), _dense(M)
    w2, phi = sl.eigh(Kd, Md, subset_by_value=(-np.inf, w2_max))
    if w2.size < n_min:
        w2, phi = sl.eigh(Kd, Md, subset_by_index=(0, n_min - 1))
    return phi


BAND_LU = 32  # half-bandwidths up to this: LAPACK's banded LU (an FE shaft in node order)


def _lu(A):
    """A solver of the real sparse A (``.solve(rhs)``): LAPACK's banded LU for a narrow band (an
    FE shaft in node order; as exact as SuperLU, without its per-solve overhead: ARPACK's
    shift-invert calls it dozens of times, 0.40 → 0.03 ms per solve at 1288 DOFs), SuperLU with
    the fill-reducing order otherwise."""
    from rotordesign.linalg import half_bandwidth, sparse_banded_lu

    A = sp.csc_matrix(A)
    band = half_bandwidth(A)
    if band <= BAND_LU:
        return _Solver(sparse_banded_lu(A, "the stiffness K (stability reduction)"))
    return spl.splu(A, permc_spec="COLAMD")


@dataclass(frozen=True)
class _Solver:
    solve: Callable[[np.ndarray], np.ndarray]


def _band_operator(M):
    """M as a LinearOperator with BLAS's band product for a narrow band (ARPACK's generalised
    shift-invert mode asks for ~3 M-products per solve), else M itself."""
    from rotordesign.linalg import half_bandwidth, sparse_banded_matvec

    band = half_bandwidth(M)
    if band > BAND_LU:
        return M
    return spl.LinearOperator(M.shape, matvec=sparse_banded_matvec(M), dtype=float)


def _arpack_modes(K, M, op, count: int, v0: np.ndarray):
    """The ``count`` lowest modes by shift-invert eigsh (ascending, M-orthonormal), or None if
    ARPACK fails even with a doubled Krylov space."""
    n = K.shape[0]
    for ncv in (min(n - 1, max(2 * count + 1, 20)), min(n - 1, 4 * count + 1)):
        try:
            w2, phi = spl.eigsh(K, count, M, sigma=0.0, which="LM", OPinv=op, v0=v0, ncv=ncv)
        except (spl.ArpackNoConvergence, spl.ArpackError):
            continue
        order = np.argsort(w2)
        return w2[order], phi[:, order]
    return None
