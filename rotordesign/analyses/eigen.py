"""Eigensolvers of the rotor's quadratic eigenproblem (λ² M + λ D + K) φ = 0, D = C + Ω G.

First-order form A x = λ B x, x = [φ; λφ], A = [[0, I], [−K, −D]], B = [[I, 0], [0, M]].
Dense: LAPACK on B⁻¹A. Sparse: ARPACK on the shift-invert operator (A − σB)⁻¹ B, applied with
one LU of the n×n matrix P(σ) = K + σD + σ²M (block elimination of the 2n system):
(A − σB) y = b  ⇔  P(σ) y₁ = −b₂ − (D + σM) b₁,  y₂ = b₁ + σ y₁.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import scipy.linalg as la
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.optimize import brentq, linear_sum_assignment

RIGID = 1e-6  # [rad/s]: |λ| below this is a rigid-body mode (free rotor)
_GBSV = la.get_lapack_funcs("gbsv", dtype=complex)
DENSE_LIMIT = 64  # DOFs above which "auto" uses ARPACK (measured crossover ≈ 70 DOFs, 1 thread)


def dense_modes(M, D, K, sigma: float = -1.0) -> tuple[np.ndarray, np.ndarray]:
    """All 2n eigenvalues and their displacement parts φ (n, 2n), by dense shift-invert.

    LAPACK runs on the explicit (A − σB)⁻¹B. Near-zero eigenvalues — the rigid-body modes of
    a free rotor, a defective λ = 0 that B⁻¹A would smear to ≈ √ε·ω_max — come out with an
    error of ≈ √ε·|σ|, so σ = −1 rad/s leaves them below 1e-6 rad/s (see ``RIGID``).
    """
    n = M.shape[0]
    Md, Dd, Kd = (np.asarray(A.toarray() if sp.issparse(A) else A, dtype=float) for A in (M, D, K))
    lu = la.lu_factor(Kd + sigma * Dd + sigma**2 * Md, check_finite=False)
    X1 = -la.lu_solve(lu, Dd + sigma * Md, check_finite=False)  # y1 from x1
    X2 = -la.lu_solve(lu, Md, check_finite=False)  # y1 from x2
    op = np.block([[X1, X2], [np.eye(n) + sigma * X1, sigma * X2]])
    nu, Y = la.eig(op, check_finite=False, overwrite_a=True)
    ok = np.abs(nu) > 0
    return sigma + 1.0 / nu[ok], Y[:n, ok]


class NumericallySingular(RuntimeError):
    """P(σ) is singular to working precision (an LU pivot below n ε times the largest)."""


def numerically_singular(lu) -> bool:
    """Whether a SuperLU factorisation's matrix is singular to working precision: its smallest
    pivot |U_ii| is at most n ε max |U_jj|, below the LU's own backward error (n ε ‖P‖).

    This is how a positive semi-definite K shows itself (a free rotor, or one held at one
    bearing only: the rigid-body motions the supports leave free). Assembled in floating point,
    such a K is singular only to rounding (K z ≈ ε ‖K‖ for its rigid motion z), so SuperLU
    factors it without complaint — pivots ≈ 1e-18 ‖K‖ — and its solves are noise along z.
    """
    return small_pivots(lu) > 0


def small_pivots(lu) -> int:
    """How many of a SuperLU factorisation's pivots |U_ii| are at most n ε max |U_jj| (the test
    of :func:`numerically_singular`; for a K: its rigid-body motions)."""
    d = np.abs(lu.U.diagonal())
    return int(np.count_nonzero(d <= d.size * np.finfo(float).eps * d.max())) if d.size else 0


def rigid_shift(M, K) -> float:
    """Shift [rad/s] for ARPACK when K is singular (rigid-body modes at λ ≈ 0).

    The rigid eigenvalues of the stored matrices are known only to ≈ √(ε ‖K‖ / ‖M‖) (the
    rounding of K along the rigid motion; measured 1.8e-3 rad/s where this gives 1.3e-3 for a
    rotor held at one bearing). The shift is 100 times that: outside that noise, far below
    any flexible mode it is used for (0.13 rad/s there, 472 rad/s the first flexible mode).
    Real and positive: P(σ) = K + σD + σ²M then has Re xᴴP(σ)x ≥ σ² xᴴMx > 0 for a passive
    rotor (K, C positive semi-definite, G skew), so it is never singular.
    """
    scale = lambda A: float(abs(sp.csc_matrix(A)).max())  # noqa: E731
    return 100.0 * float(np.sqrt(np.finfo(float).eps * scale(K) / scale(M)))


def rigid_modes(lam: np.ndarray, phi: np.ndarray, M, K) -> np.ndarray:
    """Mask of the eigenpairs that are rigid-body modes: |λ| ≤ ``RIGID``, or — the test for a
    K singular only to rounding — both |φᴴKφ| and |λ|² |φᴴMφ| at most n ε ‖K‖ ‖φ‖² (entrywise
    max ‖K‖, the bound of the singularity test :func:`numerically_singular`): φ is a motion K
    does not resist, and λ is zero to that precision.

    Measured on a rotor held at one bearing (132 DOFs): its rigid λ at 5e-4…2e-3 rad/s, the
    bound on λ 0.10 rad/s, the first flexible mode 472 rad/s. The first test keeps a weak
    support's slow gyroscopic precession (k_b = 1 N/m: λ ≈ 4e-3 rad/s at 300 rad/s, φᴴKφ
    2.5 times the bound) a mode; the second keeps a spinning free rotor's nutation (a rigid
    motion, λ ≈ iΩ J_p/J) one once it is above the bound (≈ 40 rpm there)."""
    n = M.shape[0]
    M, K = sp.csc_matrix(M), sp.csc_matrix(K)
    k_max = float(np.abs(K.data).max(initial=0.0))
    norm2 = np.einsum("ij,ij->j", phi.conj(), phi).real
    floor = n * np.finfo(float).eps * k_max * norm2
    mass = np.abs(np.einsum("ij,ij->j", phi.conj(), M @ phi))
    out = (np.abs(lam) <= RIGID) | (np.abs(lam) ** 2 * mass <= floor)
    low = np.flatnonzero(out)  # φᴴKφ only where λ passed: none on a held rotor
    if low.size:
        stiff = np.abs(np.einsum("ij,ij->j", phi[:, low].conj(), K @ phi[:, low]))
        out[low] = (np.abs(lam[low]) <= RIGID) | (stiff <= floor[low])
    return out


def backward_errors(M, D, K, lam: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """‖P(λ)φ‖₁ / ((‖K‖₁ + |λ| ‖D‖₁ + |λ|² ‖M‖₁) ‖φ‖₁) of each eigenpair (column of φ)."""
    M, D, K = (sp.csc_matrix(A) for A in (M, D, K))
    nK, nD, nM = (spla.norm(A, 1) for A in (K, D, M))
    r = K @ phi + (D @ phi) * lam + (M @ phi) * lam**2
    a = np.abs(lam)
    return np.abs(r).sum(0) / ((nK + a * nD + a**2 * nM) * np.abs(phi).sum(0))


def refine_modes(M, D, K, lam: np.ndarray, phi: np.ndarray, rigid: np.ndarray, steps: int = 3):
    """The non-rigid eigenpairs refined by inverse subspace iteration on the quadratic problem.

    Shift-invert about a shift this close to the rigid eigenvalues leaves the others with
    errors of 1e-4…1e-8 relative (measured: shift 0.13 … 100 rad/s; the operator is far from
    normal). Each cluster of eigenvalues within 1e-3 relative (one mode, or the pair of an
    isotropic rotor at rest, degenerate) is refined together: ``steps`` of V ← P(μ)⁻¹P'(μ)V
    about their mean μ (one complex LU), then the quadratic problem projected on V (a
    Rayleigh–Ritz step: a degenerate pair comes out as such, with two independent shapes).
    The projection keeps the structure: each matrix's symmetric part projects to a Hermitian
    matrix and its skew part (gyroscopic, circulatory) to a skew-Hermitian one, rounding
    removed — so a passive rotor's projected problem is passive and an undamped mode stays
    undamped (without it the nutation of the reported rotor, undamped, came out at
    ζ = ±7e-9). A refined pair replaces the shift-invert one only if its backward error
    (:func:`backward_errors`) is no larger.
    """
    M, D, K = (sp.csc_matrix(A, dtype=float) for A in (M, D, K))
    parts = [(0.5 * (A + A.T), 0.5 * (A - A.T)) for A in (M, D, K)]

    def project(V, sym, skew):
        S, W = V.conj().T @ (sym @ V), V.conj().T @ (skew @ V)
        return 0.5 * (S + S.conj().T) + 0.5 * (W - W.conj().T)

    lam, phi = lam.copy(), phi.copy()
    left = [int(j) for j in np.flatnonzero(~rigid)]
    while left:
        j = left[0]
        cl = [i for i in left if abs(lam[i] - lam[j]) <= 1e-3 * abs(lam[j])]
        left = [i for i in left if i not in cl]
        mu = complex(np.mean(lam[cl]))
        try:
            lu = spla.splu((K + mu * D + mu**2 * M).tocsc())
        except RuntimeError:  # μ an eigenvalue to machine precision: nothing to refine
            continue
        V = phi[:, cl]
        for _ in range(steps):
            V, _ = la.qr(lu.solve(np.asarray(D @ V + 2 * mu * (M @ V))), mode="economic")
        m = len(cl)
        Mk, Dk, Kk = (project(V, *pair) for pair in parts)
        Z, eye = np.zeros((m, m)), np.eye(m)
        nu, Y = la.eig(np.block([[Z, eye], [-Kk, -Dk]]), np.block([[eye, Z], [Z, Mk]]))
        near = np.argsort(np.abs(nu - mu))[:m]
        new_lam, new_phi = nu[near], V @ Y[:m, near]
        old = backward_errors(M, D, K, lam[cl], phi[:, cl])
        new = backward_errors(M, D, K, new_lam, new_phi)
        if np.all(np.isfinite(new)) and new.max() <= old.max():
            # each old pair its own refined one, nearest overall (a degenerate pair: either way)
            _, order = linear_sum_assignment(np.abs(lam[cl][:, None] - new_lam[None, :]))
            lam[cl], phi[:, cl] = new_lam[order], new_phi[:, order]
    return lam, phi


def shift_invert(M, D, K, sigma: complex, check: bool = False) -> spla.LinearOperator:
    """The operator x ↦ (A − σB)⁻¹ B x; its eigenvalues ν give λ = σ + 1/ν. ``check``: raise
    :class:`NumericallySingular` if P(σ) is singular to working precision."""
    n = M.shape[0]
    M, D, K = (sp.csc_matrix(A) for A in (M, D, K))
    P = (K + sigma * D + sigma**2 * M).tocsc()
    lu = spla.splu(P)
    if check and numerically_singular(lu):
        raise NumericallySingular("P(σ) singular to working precision")
    DsM = (D + sigma * M).tocsr()
    Mr = M.tocsr()

    def matvec(x: np.ndarray) -> np.ndarray:
        x = np.asarray(x).ravel()
        b1, b2 = x[:n], Mr @ x[n:]
        y1 = lu.solve(-(b2 + DsM @ b1))
        return np.concatenate([y1, b1 + sigma * y1])

    dtype = np.result_type(P.dtype, np.float64)
    return spla.LinearOperator((2 * n, 2 * n), matvec=matvec, dtype=dtype)


def start_vector(size: int) -> np.ndarray:
    """ARPACK's start vector: pseudo-random (no mode is missed by symmetry) but fixed, so the
    same inputs give the same numbers in every run and every worker process."""
    return np.random.default_rng(20240613).standard_normal(size)


def sparse_modes(
    M, D, K, n_pairs: int, sigma: complex = 0.0, info: dict | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """The ≈ 2·n_pairs eigenvalues nearest σ and their φ (n, k); dense if ARPACK fails.

    About σ = 0 with K singular to working precision (rigid-body modes), ARPACK runs about
    :func:`rigid_shift` instead and the flexible eigenpairs are refined
    (:func:`refine_modes`); the rigid ones come out at ≈ 0 (see :func:`rigid_modes`).
    ``info`` (a dict), if given, gets ``"singular"``: whether P(σ) was singular (exactly or
    to working precision)."""
    n = M.shape[0]
    k = min(2 * n_pairs, 2 * n - 2)
    rigid = False
    info = {} if info is None else info
    info["singular"] = False
    try:
        op = shift_invert(M, D, K, sigma, check=sigma == 0)
    except NumericallySingular:  # K singular to rounding only: SuperLU factors it, uselessly
        rigid, sigma = True, rigid_shift(M, K)
        info["singular"] = True
        op = shift_invert(M, D, K, sigma)
    except RuntimeError:  # P(σ) exactly singular, e.g. K of a free rotor at σ = 0
        info["singular"] = True
        return dense_modes(M, D, K)
    v0 = start_vector(2 * n)
    # ARPACK now and then stalls on conjugate pairs at one subspace size and not at another;
    # any ARPACK error (no convergence, or e.g. -8 from its internal LAPACK call) falls back.
    # About the rigid shift the cluster of near-defective rigid eigenvalues needs the larger
    # subspace from the start (measured, 80-element pinned-free beam per plane: 223 ms at
    # 2k + 1, 9 ms at 3k + 20; the reported rotor per plane: no convergence, then 7 ms)
    sizes = (3 * k + 20, 4 * k + 40) if rigid else (max(2 * k + 1, 20), 3 * k + 20)
    for ncv in sizes:
        try:
            nu, Y = spla.eigs(op, k=k, which="LM", ncv=min(2 * n, ncv), v0=v0)
        except spla.ArpackError:
            continue
        lam, phi = sigma + 1.0 / nu, Y[:n]
        if rigid:
            lam, phi = refine_modes(M, D, K, lam, phi, rigid_modes(lam, phi, M, K))
        return lam, phi
    return dense_modes(M, D, K)


def mac(a: np.ndarray, b: np.ndarray) -> float:
    """Modal assurance criterion |aᴴb|² / (|a|²|b|²) (complex shapes)."""
    return float(abs(np.vdot(a, b)) ** 2 / (np.vdot(a, a).real * np.vdot(b, b).real))


def branch_mode(pencil: Pencil, speed: float, sigma: complex, ref: np.ndarray):
    """Eigenpair at ``speed`` near shift σ that best correlates with shape ``ref``."""
    M, D, K = pencil.matrices(speed)
    lam, phi = sparse_modes(M, D, K, n_pairs=2, sigma=sigma)
    up = np.flatnonzero(lam.imag > 0)
    best = up[int(np.argmax([mac(phi[:, j], ref) for j in up]))]
    return lam[best], phi[:, best], mac(phi[:, best], ref)


class Pencil:
    """P(λ) = K(Ω) + λ(C(Ω) + ΩG) + λ²M on one shared sparsity pattern: forming it is vector ops.

    K(Ω), C(Ω) are the constant K, C plus, for each speed-dependent linear element (a bearing or
    seal tabulated over speed), B k(Ω) Bᵀ and B c(Ω) Bᵀ: each stored as its k×k outer products
    B_i B_jᵀ on the pattern, so forming them is a small product per speed.

    A banded P (the usual case: beam elements couple neighbouring nodes only, so the half
    bandwidth is 7) is solved by LAPACK's banded LU, ≈ 20× faster than SuperLU at n ≈ 200.
    """

    def __init__(self, M, C, G, K, elements: Sequence = ()):
        mats = [sp.csc_matrix(A, dtype=float) for A in (M, C, G, K)]
        self.elements = tuple(elements)
        outer = [sp.csc_matrix(np.abs(e.placement) @ np.abs(e.placement).T) for e in elements]
        pattern = sum([abs(A) for A in mats] + outer).tocsc()
        pattern.eliminate_zeros()
        pattern.sort_indices()
        self.indices, self.indptr, self.shape = pattern.indices, pattern.indptr, pattern.shape
        rows, cols = pattern.nonzero()
        order = np.lexsort((rows, cols))  # csc order: by column, then row
        self.rows, self.cols = rows[order], cols[order]
        self.data = [np.asarray(A.tocsr()[self.rows, self.cols]).ravel() for A in mats]
        # per element: (k, k, nnz) data of B_i B_jᵀ on the pattern
        self._outer = [
            np.einsum("ri,rj->ijr", e.placement[self.rows], e.placement[self.cols])
            for e in elements
        ]
        self.M, self.C, self.G, self.K = (A.tocsr() for A in mats)
        bw = int(np.abs(self.rows - self.cols).max(initial=0))
        self.bandwidth = bw if 4 * (2 * bw + 1) < self.shape[0] else None

    def _extra(self, speed: float) -> tuple[np.ndarray, np.ndarray] | None:
        """Data of Σ B k(Ω) Bᵀ and Σ B c(Ω) Bᵀ over the speed-dependent elements, or None."""
        if not self.elements:
            return None
        k = sum(np.einsum("ij,ijr->r", e.stiffness(speed), o)
                for e, o in zip(self.elements, self._outer, strict=True))  # fmt: skip
        c = sum(np.einsum("ij,ijr->r", e.damping(speed), o)
                for e, o in zip(self.elements, self._outer, strict=True))  # fmt: skip
        return k, c

    def values(self, lam: complex, speed: float) -> np.ndarray:
        m, c, g, k = self.data
        extra = self._extra(speed)
        if extra is not None:
            k, c = k + extra[0], c + extra[1]
        return k + lam * (c + speed * g) + lam**2 * m

    def matrices(self, speed: float):
        """Sparse M, D(Ω) = C(Ω) + ΩG and K(Ω) (for ARPACK)."""
        extra = self._extra(speed)
        D, K = self.C + speed * self.G, self.K
        if extra is not None:
            pattern = (self.indices, self.indptr)
            K = K + sp.csc_matrix((extra[0], *pattern), shape=self.shape)
            D = D + sp.csc_matrix((extra[1], *pattern), shape=self.shape)
        return self.M, D, K

    def solve(self, lam: complex, speed: float, rhs: np.ndarray) -> np.ndarray:
        """P(λ)⁻¹ rhs; raises RuntimeError if P(λ) is exactly singular."""
        data = self.values(lam, speed)
        if self.bandwidth is None:
            P = sp.csc_matrix((data, self.indices, self.indptr), shape=self.shape)
            return spla.splu(P).solve(rhs)
        bw = self.bandwidth  # LAPACK gbsv storage: A[i, j] at ab[2 bw + i − j, j]
        ab = np.zeros((3 * bw + 1, self.shape[0]), dtype=complex)
        ab[2 * bw + self.rows - self.cols, self.cols] = data
        *_, x, info = _GBSV(bw, bw, ab, np.asarray(rhs, dtype=complex))
        if info != 0:
            raise RuntimeError(f"banded LU: P(λ) singular (LAPACK gbsv info = {info})")
        return x

    def dP(self, lam: complex, speed: float, phi: np.ndarray) -> np.ndarray:
        """P'(λ) φ = (C(Ω) + ΩG) φ + 2λ M φ."""
        out = self.C @ phi + speed * (self.G @ phi) + 2 * lam * (self.M @ phi)
        for e in self.elements:
            out = out + e.placement @ (e.damping(speed) @ (e.placement.T @ phi))
        return out


def refine(pencil: Pencil, speed: float, lam: complex, phi: np.ndarray, c: np.ndarray):
    """Newton on P(λ)φ = 0, cᵀφ = 1 from a close guess: one (banded) LU per step.

    The Newton step reduces to u = P(λ)⁻¹ P'(λ) φ, λ ← λ − 1/(cᵀu), φ ← u/(cᵀu) (inverse
    iteration with a quadratically converging eigenvalue update). Converged when the update is
    below 1e-10 |λ| (the floor set by rounding in P, measured ≈ 1e-12 at 176 DOFs), or once it
    is below 1e-7 |λ| and no longer shrinking: the floor rises with the mesh (K's entries grow
    as h⁻³; ≈ 1e-9 at 1300 DOFs, where the 1e-10 test alone ran all 20 steps and failed);
    None if it diverges or stalls above that.
    """
    last = np.inf
    for _ in range(20):
        try:
            u = pencil.solve(lam, speed, pencil.dP(lam, speed, phi))
        except RuntimeError:  # exactly singular: λ is an eigenvalue to machine precision
            return lam, phi
        cu = c @ u
        step = 1.0 / cu
        lam, phi = lam - step, u / cu
        if not np.isfinite(lam):
            return None
        size = abs(step) / abs(lam)
        if size <= 1e-10 or (size <= 1e-7 and size > 0.5 * last):
            return lam, phi
        last = size
    return None


def damped_crossing(pencil: Pencil, seed: float, ref: np.ndarray, rtol: float = 1e-9):
    """Root Ω of Im λ(Ω) − Ω on the branch through the undamped crossing ``seed`` [rad/s].

    λ(Ω) is followed by Newton (:func:`refine`) from the last converged pair, and checked by
    mode-shape correlation with ``ref``; ARPACK restarts it if Newton stalls or jumps branch.
    """
    c = ref.conj() / np.vdot(ref, ref)
    state = {"lam": 1j * seed, "phi": ref}
    sigma = seed * (0.02 + 1j)  # ARPACK shift: right of the axis, so P(σ) is never singular

    def eigenpair(speed: float):
        got = refine(pencil, speed, state["lam"], state["phi"], c)
        if got is None or mac(got[1], ref) < 0.5:
            lam, phi, _ = branch_mode(pencil, speed, sigma, ref)
            got = refine(pencil, speed, lam, phi / (c @ phi), c) or (lam, phi)
        corr = mac(got[1], ref)
        if corr < 0.5:
            raise RuntimeError(
                f"critical speed near {seed * 30 / np.pi:.1f} rpm: lost the branch at "
                f"{speed * 30 / np.pi:.1f} rpm (mode-shape correlation {corr:.2f} < 0.5)"
            )
        state["lam"], state["phi"] = got
        return got

    def g(speed: float) -> float:
        return eigenpair(speed)[0].imag - speed

    delta = 0.005
    for _ in range(8):  # widen until the branch crosses the 1× line
        a, b = seed * (1 - delta), seed * (1 + delta)
        ga, gb = g(a), g(b)
        if ga * gb <= 0:
            break
        delta *= 2
    else:
        raise RuntimeError(
            f"critical speed near {seed * 30 / np.pi:.1f} rpm: the damped branch does not "
            f"cross the 1× line within ±{100 * delta:.0f} % (heavily damped mode?)"
        )
    root = brentq(g, a, b, xtol=rtol * seed, rtol=4 * np.finfo(float).eps)
    lam, phi = eigenpair(root)
    return root, lam, phi
