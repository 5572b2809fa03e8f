"""The linear structure at each harmonic: D_h(Ω) = K − (hΩ)² M + i hΩ (C + Ω G), its solves.

Receptances H_h = Bᵀ D_h⁻¹ B, loads U_ext,h = Bᵀ D_h⁻¹ F_h and their Ω- and design-derivatives,
from one LU of D_h per call: dense below ``DENSE_LIMIT`` DOFs; LAPACK's banded LU when the
matrices are banded, as an FE shaft in natural node order is; scipy's SuperLU otherwise (e.g.
modal damping makes C dense).

The banded path (half-bandwidth 7 for the paper rotor, 176 DOFs) is the hot spot of HB
continuation, so it calls LAPACK/BLAS directly and does nothing per call that can be done once:

* K, M, C, G are stored once in LAPACK band layout (``ab[2b + i − j, j] = A[i, j]``, b the
  half-bandwidth, b extra rows for zgbtrf's fill-in), so D_h is one 4-term combination
  ``c @ S`` that is already the Fortran-ordered array zgbtrf factors in place; ∂D_h/∂Ω likewise
  (3 terms, zgbmv layout ``a[b + i − j, j]``).
* ``Y = D⁻¹ [B F]`` by zgbtrs with the right-hand sides in place. The Ω-derivatives reuse the
  LU: ∂(D⁻¹)/∂Ω = −D⁻¹ D' D⁻¹, so Bᵀ ∂(D⁻¹)/∂Ω [B F] = −Wᵀ D' Y = −(D'ᵀ W)ᵀ Y with
  W = D⁻ᵀ B (a transposed solve with the same LU, k right-hand sides): k band products (zgbmv)
  instead of a sparse product and a second solve with k + 1 right-hand sides.
* F_h = 0 for h ≥ 2 (the load is synchronous), so those harmonics solve for B only.
* An isotropic rotor (labelled DOFs, planes (v, tz) and (w, ty) alike, coupled only by G) splits
  exactly into two half-size systems (A ∓ iΓ1) y± = b1 ± i S b2, see :mod:`rotordesign.hb.planes`.
  They are factored as one block-diagonal band matrix of half-bandwidth 3 instead of 7
  (:class:`SplitBandedLU`, which solves full-size right-hand sides wherever a :class:`BandedLU`
  would), and ``harmonic`` works in the plane basis, B, F and the recorded outputs transformed
  once (:meth:`LinearStructure._harmonic_planes`): per call the LU is ~25 instead of ~45 µs, the
  zgbtrs ~15 instead of ~25 µs; a basis change per solve (~20 µs) would eat that.

All of it is exact (identities, no approximation): it agrees with a dense solve to round-off.
Measured on the paper rotor, 1 thread, shared 2-core VM: ``harmonic(1, Ω, B, True)`` 150–210 µs
→ 113–131 µs (min over repeats; medians 300 → 200 µs), of which ~70 µs is zgbtrf + zgbtrs + zgbmv
and ~20 µs the two band combinations ``c @ S``.
With the plane split: 121–130 → 87–93 µs (min of 4000 calls; medians 230 → 160–166 µs).

HarmonicBalance takes the real operators of all harmonics from one of two fast paths built on
the matrices and solves stored here (:mod:`rotordesign.hb.fast_operators`, issue 15);
``harmonic`` and ``harmonics`` stay, as the reference and for recovery. Those paths attach
themselves (:meth:`LinearStructure.attach`), so that :meth:`~LinearStructure.transfer` also
answers from their records.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spl
from scipy.linalg import blas, lapack

from rotordesign.hb.planes import PlaneSplit, split_entries
from rotordesign.linalg import banded_lu, norm1_inverse
from rotordesign.system import SecondOrderSystem
from rotordesign.units import RPM

DENSE_LIMIT = 60  # below this many DOFs a dense solve beats scipy's sparse LU overhead
BAND_LIMIT = 1 / 8  # banded LU when the half-bandwidth is at most this fraction of the DOFs
SPLIT_REAL = 300  # from this many DOFs per half, _split_lu combines the bands in real arithmetic


def place(op: np.ndarray, a: slice, b: slice, Hh: np.ndarray) -> None:
    op[a, a], op[a, b], op[b, a], op[b, b] = Hh.real, Hh.imag, -Hh.imag, Hh.real


# --- is the linear structure held? (D_0 = K nonsingular) ---------------------------------------
# HB's 0th harmonic (the orbit's mean position) solves with D_0 = K. K is singular when a
# rigid-body motion of the rotor meets no linear stiffness (e.g. a pivot about the one stiff
# bearing, the other on an SFD with k_b = 0: the film has no static stiffness); round-off then
# makes it a tiny but nonzero pivot, and HB's Newton failed for no visible reason. The test is
# the 1-norm condition estimate of the symmetrically scaled S = D K D, D = diag|K_ii|^(-1/2)
# (translations [m] and slopes [rad] weigh alike): LAPACK's dgecon on small dense models, its
# Hager–Higham estimator (xLACN2, which dgecon and dgbcon run) with the band or sparse LU's
# solves otherwise (dgbcon itself took 2.4 ms on the 2576-DOF paper rotor, its triangular band
# solves are slow; this 0.3 ms). K is singular to working precision when rcond(S) < ε (κ ε ≥ 1:
# no correct digit in a solve; LAPACK's own criterion in xGESVX). Measured, estimate against the
# exact 1/κ₁(S) of the dense inverse: equal to 3 digits for the held rotors, within 2× for the
# singular ones; unheld (an SFD on k_b = 0 beside a 1e8 N/m bearing, the paper rotor with its
# supports 2 and 3 on k_b = 0) 4.4e-19 to 1.1e-17; held from 5.8e-14 (964 DOFs, the SFD on
# k_b = 1e3 N/m) to 1.2e-6 (the paper rotor, 176 DOFs). The smallest-to-largest pivot ratio
# of K's LU was the cheaper alternative, with less margin: 1.1e-16 to 1.7e-15 unheld.
SINGULAR_RCOND = np.finfo(float).eps


class UnheldStructure(Exception):
    """K is singular to working precision: HB's 0th harmonic is undetermined. Deliberately not a
    LinAlgError (nor RuntimeError): the continuation correctors take those for a failed step and
    would retry with smaller steps until the reason is lost."""

    def __init__(self, message: str, supports: tuple[str, ...] = (), rcond: float = 0.0):
        super().__init__(message)
        self.supports, self.rcond = supports, rcond


def stiffness_condition(K) -> tuple[float, np.ndarray, object]:
    """(rcond, d, solve): the reciprocal 1-norm condition number of the scaled stiffness
    S = D K D (D = diag ``d``, d_i = |K_ii|^(-1/2), 1 where K_ii = 0), estimated from S's LU
    (dgetrf + dgecon; dgbtrf or SuperLU + :func:`~rotordesign.linalg.norm1_inverse`), d, and
    ``solve(r)`` ≈ S⁻¹ r from the same LU (zero pivots replaced by ε · max pivot, so that a
    random r returns S's near-null vector amplified; None if SuperLU met an exactly zero pivot).
    A real LU of its own, once per structure: the solves themselves factor K as before
    (bit-identical results)."""
    from rotordesign.linalg import entries

    def regularised(pivots: np.ndarray) -> None:  # U's diagonal, its zero pivots replaced
        pivots[pivots == 0] = np.finfo(float).eps * (float(np.abs(pivots).max()) or 1.0)

    if K.shape[0] <= DENSE_LIMIT:  # dense: LAPACK's dgecon itself (fewer calls than below)
        S = K.toarray() if sp.issparse(K) else np.array(K, dtype=float)
        n = S.shape[0]
        diag = np.abs(np.diagonal(S)).copy()
        diag[diag == 0] = 1.0
        d = 1.0 / np.sqrt(diag)
        S *= d[:, None] * d[None, :]
        anorm = float(np.abs(S).sum(axis=0).max(initial=0.0))
        lu, piv, info = lapack.dgetrf(S, overwrite_a=True)
        rcond = 0.0 if info > 0 or anorm == 0 else float(lapack.dgecon(lu, anorm)[0])
        pivots = np.diagonal(lu).copy()  # (a view of a Fortran-ordered lu would be read-only)
        regularised(pivots)
        lu[np.arange(n), np.arange(n)] = pivots
        return rcond, d, lambda r: lapack.dgetrs(lu, piv, r)[0]
    rows, cols, data, (n, _) = entries(K)  # duplicates summed: each (i, j) once
    on = rows == cols
    diag = np.ones(n)
    diag[rows[on]] = np.abs(data[on])
    diag[diag == 0] = 1.0
    d = 1.0 / np.sqrt(diag)
    data = data * d[rows] * d[cols]
    anorm = float(np.bincount(cols, np.abs(data), minlength=n).max(initial=0.0))
    if anorm == 0:
        return 0.0, d, lambda r: r
    b = int(np.abs(rows - cols).max(initial=0))
    if b <= BAND_LIMIT * n:
        ab = np.zeros((3 * b + 1, n), order="F")
        ab[2 * b + rows - cols, cols] = data
        lu, piv, info = lapack.dgbtrf(ab, b, b, overwrite_ab=True)
        regularised(lu[2 * b])
        solve = lambda r, t=0: lapack.dgbtrs(lu, b, b, r, piv, trans=t)[0]  # noqa: E731
    else:
        try:
            slu = spl.splu(sp.csc_matrix((data, (rows, cols)), shape=(n, n)), permc_spec="COLAMD")
        except RuntimeError:  # an exactly zero pivot, and no near-null vector from SuperLU
            return 0.0, d, None
        info = 0
        solve = lambda r, t=0: slu.solve(r, trans="T" if t else "N")  # noqa: E731
    if info > 0:  # an exactly zero pivot
        return 0.0, d, solve
    inv = norm1_inverse(solve, lambda r: solve(r, 1), n)
    return (1.0 / (anorm * inv) if np.isfinite(inv) and inv > 0 else 0.0), d, solve


def require_held(system: SecondOrderSystem, K=None) -> float:
    """The scaled rcond of K (``system.K`` unless given, e.g. K(Ω) of tabulated bearings);
    :class:`UnheldStructure` if it is below :data:`SINGULAR_RCOND`, naming the supports that
    the near-null vector of K moves (read off one solve with a random right-hand side)."""
    K = system.K if K is None else K
    rcond, d, solve = stiffness_condition(K)
    if rcond >= SINGULAR_RCOND:
        return rcond
    names: tuple[str, ...] = ()
    sfd: set[str] = set()
    if solve is not None:
        r = np.random.default_rng(0).standard_normal(d.size)
        with np.errstate(all="ignore"):
            x = d * solve(r)  # K's near-null vector (inverse iteration, one step)
        where: dict[str, np.ndarray] = {}
        for e in system.linear:
            where.setdefault(e.support or e.name, e.placement)
        for e in system.nonlinear:
            where.setdefault(e.support or e.name, e.placement)
            if e.law.name == "sfd":
                sfd.add(e.support or e.name)
        motion = {s: float(np.linalg.norm(P.T @ x)) for s, P in where.items()}
        top = max(motion.values(), default=0.0)
        if np.isfinite(top) and top > 1e-6 * float(np.abs(x).max()):  # not a round-off motion
            names = tuple(sorted((s for s in motion if motion[s] >= 0.1 * top),
                                 key=lambda s: -motion[s]))  # fmt: skip
    moved = f"; it moves support {', '.join(names)} most" if names else ""
    who = " and ".join(names) or "the support(s) without stiffness"
    film = " (an SFD carries no static load, with or without gravity)" if sfd & set(names) else ""
    film = f", k_b > 0 [N/m]{film}"
    raise UnheldStructure(
        "the linear structure is not held: the static stiffness K is singular to working "
        f"precision (reciprocal condition number {rcond:.2g} of the scaled K, below ε = "
        f"{SINGULAR_RCOND:.2g}): a rigid-body motion that no linear support resists{moved}, so "
        "the orbit's mean position (HB's 0th harmonic, solved with K) is undetermined; give "
        f"{who} a centring spring{film}",
        names,
        rcond,
    )


class BandedLU:
    """zgbtrf's LU of one D_h (``lu``, ``piv``, half-bandwidth ``band``); callable as
    ``solve(rhs)`` like the dense and SuperLU solvers, so ``solver_h`` returns one kind of thing."""

    __slots__ = ("lu", "piv", "band")

    def __init__(self, lu: np.ndarray, piv: np.ndarray, band: int):
        self.lu, self.piv, self.band = lu, piv, band

    def solve(self, rhs: np.ndarray, trans: int = 0, overwrite: bool = False) -> np.ndarray:
        """D⁻¹ rhs (``trans=1``: D⁻ᵀ rhs). ``overwrite`` lets zgbtrs reuse a complex
        Fortran-ordered ``rhs`` in place (no copy)."""
        b = self.band
        x, info = lapack.zgbtrs(self.lu, b, b, rhs, self.piv, trans=trans, overwrite_b=overwrite)
        if info != 0:  # only for an illegal argument: the LU itself was checked
            raise np.linalg.LinAlgError(f"banded solve failed (zgbtrs info = {info})")
        return x

    __call__ = solve


class SplitBandedLU:
    """D_h of an isotropic rotor through its two half systems (:mod:`rotordesign.hb.planes`):
    ``lu`` is the LU of the block-diagonal band matrix L = diag(A − iΓ1, A + iΓ1) (n DOFs, the
    halves' half-bandwidth), one zgbtrf and one zgbtrs per solve rather than two each (a LAPACK
    band call costs per column, whatever the bandwidth). ``solve`` takes and returns full-size
    right-hand sides like :meth:`BandedLU.solve`: D⁻¹ = Πᵀ V L⁻¹ U Π, D⁻ᵀ = Πᵀ Uᵀ L⁻ᵀ Vᵀ Π."""

    __slots__ = ("lu", "split")

    def __init__(self, lu: BandedLU, split: PlaneSplit):
        self.lu, self.split = lu, split

    def solve(self, rhs: np.ndarray, trans: int = 0, overwrite: bool = False) -> np.ndarray:
        """D⁻¹ rhs (``trans=1``: D⁻ᵀ rhs). The stacked right-hand side is a fresh array, so
        ``overwrite`` is accepted for the interface only."""
        sp_, b = self.split, rhs.reshape(rhs.shape[0], -1)
        if trans == 0:
            x = sp_.out(self.lu.solve(sp_.into(b), overwrite=True))
        else:
            x = sp_.out_t(self.lu.solve(sp_.into_t(b), trans=1, overwrite=True))
        return x[:, 0] if rhs.ndim == 1 else x

    __call__ = solve


class LinearStructure:
    """K, M, C, G on one sparsity pattern, so D_h(Ω) is formed by adding data arrays.

    Small systems use dense arrays (scipy's sparse constructors cost more than the solve there);
    large ones reuse one csc template whose data array is overwritten (no re-validation).
    """

    def __init__(self, system: SecondOrderSystem):
        mats = [sp.csc_matrix(m, dtype=float) for m in (system.K, system.M, system.C, system.G)]
        n = mats[0].shape[0]
        self.n, self.dense = n, n <= DENSE_LIMIT
        self.band: int | None = None
        self.split: PlaneSplit | None = None  # the two-plane split, on the banded path only
        self.half_band: int | None = None  # its halves' half-bandwidth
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
                data = (self.K, self.M, self.C, self.G)
                self.split = split_entries([(rows, cols, d) for d in data], system.dof_labels, n)
                if self.split is not None:
                    self._store_half_bands(rows, cols)
                    if self.half_band >= bandwidth:  # e.g. DOFs not node-major: nothing gained
                        self.split = self.half_band = None
                if self.split is None:  # the full bands only where the split does not run
                    self._store_bands(rows, cols)
        exc = system.excitation
        self.f = np.asarray(exc.f_cos, dtype=float) - 1j * np.asarray(exc.f_sin, dtype=float)
        self.power = exc.power
        if self.split is not None:  # F_1 / Ω^p in the plane basis: U Π f
            self._f_planes = self.split.into(self.f[:, None])[:, 0]
        self.f_static = None if exc.f_static is None else np.asarray(exc.f_static, dtype=float)
        # D_0 = K: factored once, where first needed (static_solver), after the check that K is
        # held (require_held). HB needs it at once (its 0th harmonic, its fast paths: attach); the
        # linear unbalance response (h = 1 only) never does, and runs for an unheld rotor too.
        self._system = system
        self._static_lu: BandedLU | SplitBandedLU | object | None = None
        self._rcond: float | None = None  # see check_held
        self._last: dict[int, tuple[float, object]] = {}
        self._static_terms = None  # (H_0, U_0, 0, 0): B is fixed for a HarmonicBalance
        self._placement: tuple | None = None  # see _placement_arrays; B is fixed, as above
        self._plane_placement: tuple | None = None  # see _harmonic_planes; likewise
        self._outputs: np.ndarray | None = None  # see record_outputs
        self._outputs_planes: np.ndarray | None = None  # likewise, in the plane basis
        self._transfers: dict[tuple[int, float], tuple[np.ndarray, np.ndarray]] = {}
        self._dense_batch: tuple | None = None  # see harmonics: B, h, right-hand sides, iC, iG
        self._fast_paths: list = []  # see attach

    def check_held(self) -> float:
        """The scaled reciprocal condition number of K (computed once); raises
        :class:`UnheldStructure` if K is singular to working precision (see require_held)."""
        if self._rcond is None:
            K = self.K if self.dense else sp.csc_matrix(self._system.K, dtype=float)
            self._rcond = require_held(self._system, K)
        return self._rcond

    def static_solver(self):
        """Solver of D_0 = K, factored at the first call (after :meth:`check_held`)."""
        if self._static_lu is None:
            self.check_held()
            banded = self.band is not None
            K = self.K.astype(complex)
            self._static_lu = self._band_lu(0, 0.0) if banded else self.solver(K)
        return self._static_lu

    _static = property(static_solver)  # the name it had when factored in __init__

    @property
    def path(self) -> str:
        """Which solver path runs, for the results: the plane split switches itself off where
        the planes couple (anisotropic or cross-coupled bearings, G in-plane, ...)."""
        if self.dense:
            return "dense LU"
        if self.split is not None:
            return "banded LU, the two bending planes split"
        if self.band is not None:
            return "banded LU, planes not split (they couple, or are not alike)"
        return "sparse LU"

    def _store_bands(self, rows: np.ndarray, cols: np.ndarray) -> None:
        """Band storage of K, M, C, G (for D_h) and of M, C, G (for ∂D_h/∂Ω), each matrix stored
        as (n, width) row-major, i.e. the transpose of the Fortran-ordered (width, n) array
        LAPACK wants: a combination ``(c @ S).reshape(n, width).T`` needs no copy. Complex, so
        the combination with complex coefficients needs no cast (measured 15 vs 27 µs)."""
        n, b = self.n, self.band
        data = np.stack([self.K, self.M, self.C, self.G])
        S = np.zeros((4, n, 3 * b + 1), dtype=complex)  # zgbtrf: ab[2b + i − j, j] = A[i, j]
        S[:, cols, 2 * b + rows - cols] = data
        dS = np.zeros((3, n, 2 * b + 1), dtype=complex)  # zgbmv: a[b + i − j, j] = A[i, j]
        dS[:, cols, b + rows - cols] = data[1:]
        self._S, self._dS = S.reshape(4, -1), dS.reshape(3, -1)

    def _store_half_bands(self, rows: np.ndarray, cols: np.ndarray) -> None:
        """Band storage (as in :meth:`_store_bands`) of the half system's K1, M1, C1 and of the
        coupling G12 S, all in plane-1 indexing, and their common half-bandwidth."""
        p1, p2, sign = self.split.p1, self.split.p2, self.split.sign
        m = p1.size
        pos, plane = np.empty(self.n, dtype=int), np.zeros(self.n, dtype=int)
        pos[p1], pos[p2], plane[p2] = np.arange(m), np.arange(m), 1
        i, j = pos[rows], pos[cols]
        in1 = (plane[rows] == 0) & (plane[cols] == 0)  # K1, M1, C1
        g12 = (plane[rows] == 0) & (plane[cols] == 1)  # G12 (S on the columns)
        b = self.half_band = int(np.abs(i - j)[in1 | g12].max())
        S = np.zeros((4, m, 3 * b + 1), dtype=complex)  # zgbtrf layout
        S[:3, j[in1], 2 * b + i[in1] - j[in1]] = [self.K[in1], self.M[in1], self.C[in1]]
        S[3, j[g12], 2 * b + i[g12] - j[g12]] = self.G[g12] * sign[j[g12]]
        dS = np.ascontiguousarray(S[1:, :, b : 3 * b + 1])  # zgbmv layout of M1, C1, G12 S
        self._S_half, self._dS_half = S.reshape(4, -1), dS.reshape(3, -1)
        self._S_half_re = S.real[[0, 1, 3]].reshape(3, -1)  # K1, M1, G12 S: see _split_lu
        self._C_half_re = S.real[2].ravel()
        # K1, M1, C1, G12 S exactly symmetric (assembled so): then A ∓ iΓ1 is complex symmetric,
        # the transposed solve of _harmonic_planes is a plain one, and both share one zgbtrs
        # (read off the band storage S[·, j, 2b + i − j] = A[i, j]: A[j + d, j] = A[j, j + d] for
        # every offset d, a few array comparisons where sparse A − Aᵀ cost ~5 ms at 2576 DOFs)
        self.half_symmetric = all(
            np.array_equal(S[:, : m - d, 2 * b + d], S[:, d:, 2 * b - d]) for d in range(1, b + 1)
        )

    def _band_lu(self, h: int, w: float) -> BandedLU | SplitBandedLU:
        """zgbtrf of D_h(Ω) (or of its two half systems), built from the stored bands."""
        if self.split is not None:
            return self._split_lu(h, w)
        n, b = self.n, self.band
        c = np.array([1.0, -((h * w) ** 2), 1j * h * w, 1j * h * w * w])
        ab = (c @ self._S).reshape(n, 3 * b + 1).T  # Fortran-ordered (3b + 1, n): no copy
        return self._factor(ab, b, h, w)

    def _split_lu(self, h: int, w: float) -> SplitBandedLU:
        """The LU of diag(A − iΓ1, A + iΓ1), A ∓ iΓ1 = K1 − (hΩ)² M1 + i hΩ C1 ± hΩ² G12 S: the two
        halves' band storages side by side are the block-diagonal matrix's (entries outside a
        half are zero, so zgbtrf neither pivots nor fills across the blocks: two LUs in one)."""
        m, b = self.split.p1.size, self.half_band
        ab = np.empty((2, m * (3 * b + 1)), dtype=complex)
        if m >= SPLIT_REAL:
            # real arithmetic on the real K1, M1, C1, G12 S: the halves differ only in the real
            # part K1 − (hΩ)² M1 ± hΩ² G12 S and share the imaginary hΩ C1 (measured at 1288 +
            # 1288 DOFs: ~440 instead of ~490 µs for combination and zgbtrf; the same LU)
            a, g = (h * w) ** 2, h * w * w
            ab.real[:] = np.array([[1.0, -a, g], [1.0, -a, -g]]) @ self._S_half_re
            ab.imag[:] = (h * w) * self._C_half_re
        else:
            c = np.array([1.0, -((h * w) ** 2), 1j * h * w, h * w * w])  # −i · i hΩ² for A − iΓ1
            # one vector-matrix product per half: a (2, 4) @ S matrix product instead was
            # measured to slow the zgbtrf after it ~3× (60 vs 20 µs), though it costs ~9 µs
            np.dot(c, self._S_half, out=ab[0])
            c[3] = -c[3]
            np.dot(c, self._S_half, out=ab[1])
        return SplitBandedLU(self._factor(ab.reshape(2 * m, 3 * b + 1).T, b, h, w), self.split)

    @staticmethod
    def _factor(ab: np.ndarray, b: int, h: int, w: float) -> BandedLU:
        """zgbtrf in place of a Fortran-ordered band storage (3b + 1, ·)."""
        lu, piv, info = lapack.zgbtrf(ab, b, b, overwrite_ab=True)
        if info != 0:
            where = "the static stiffness K" if h == 0 else f"at {w * RPM:.6g} rpm, D_{h}(Ω)"
            raise np.linalg.LinAlgError(
                f"harmonic h = {h}: {where} is singular (zgbtrf info = {info}: a zero pivot, "
                "e.g. an undamped mode at exactly this frequency or an unsupported rotor)"
            )
        return BandedLU(lu, piv, b)

    def _placement_arrays(self, B: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Complex Bᵀ (C-ordered) and B (Fortran-ordered), kept for the last B seen."""
        hit = self._placement
        if hit is None or hit[0] is not B:
            Bc = np.asarray(B, dtype=complex)
            hit = self._placement = (B, np.ascontiguousarray(Bc.T), np.asfortranarray(Bc))
        return hit[1:]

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
            return self.static_solver()
        hit = self._last.get(h)
        if hit is not None and hit[0] == w:
            return hit[1]
        solve = self._band_lu(h, w) if self.band is not None else self.solver(self.dyn(h, w))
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

    def record_outputs(self, P: np.ndarray | None) -> None:
        """From now on keep Pᵀ D_h⁻¹ [B F_h] of every (h, Ω) solved, so that :meth:`recover` at
        those speeds needs no factorisation (``None`` stops and forgets). Continuation solves at
        every branch point anyway; the response there is then a product of small matrices."""
        self._outputs = None if P is None else np.asarray(P, dtype=float)
        self._transfers = {}
        for path in self._fast_paths:
            path.forget()
        # Pᵀ Πᵀ V: Pᵀ D⁻¹ [B F] = (Pᵀ Πᵀ V) L⁻¹ U Π [B F] in _harmonic_planes
        self._outputs_planes = (
            None if P is None or self.split is None else self.split.into_t(self._outputs).T
        )

    def _record(self, h: int, w: float, Y: np.ndarray, k: int, PT: np.ndarray | None = None):
        """Keep Pᵀ Y (``PT`` replaces Pᵀ when Y is in the plane basis)."""
        if self._outputs is not None:
            PY = (self._outputs.T if PT is None else PT) @ Y
            PF = PY[:, k] if Y.shape[1] > k else np.zeros(PY.shape[0], dtype=complex)
            self._transfers[h, w] = (PY[:, :k], PF)

    def harmonic(self, h: int, w: float, B: np.ndarray, derivative: bool):
        """H_h, U_ext,h and (if ``derivative``) their Ω-derivatives; h = 0 is Ω-free: cached."""
        if h == 0:
            if self._static_terms is None:
                Y = self._static_Y = self.static_solver()(
                    np.column_stack([B.astype(complex), self.load(0, w)])
                )
                k = B.shape[1]
                self._static_terms = (
                    B.T @ Y[:, :-1],
                    B.T @ Y[:, -1],
                    np.zeros((k, k)),
                    np.zeros(k),
                )
            if self._outputs is not None and (0, 0.0) not in self._transfers:
                self._record(0, 0.0, self._static_Y, B.shape[1])
            Hh, Uh, dH, dU = self._static_terms
            return (Hh, Uh, dH, dU) if derivative else (Hh, Uh, None, None)
        if self.band is not None:
            return self._harmonic_banded(h, w, B, derivative)
        solve = self.solver_h(h, w)
        F = self.load(h, w)
        Y = solve(np.column_stack([B.astype(complex), F]))
        self._record(h, w, Y, B.shape[1])
        Hh, Uh = B.T @ Y[:, :-1], B.T @ Y[:, -1]
        if not derivative:
            return Hh, Uh, None, None
        Z = solve(self.product(self.ddyn(h, w), Y))
        dF_ratio = self.power / w if h == 1 and w != 0 else 0.0  # ∂F/∂Ω = (p/Ω) F
        return Hh, Uh, -B.T @ Z[:, :-1], dF_ratio * Uh - B.T @ Z[:, -1]

    def harmonics(self, n_harmonics: int, w: float, B: np.ndarray, derivative: bool):
        """:meth:`harmonic` for h = 1..H stacked: (H_h (H, k, k), U_h (H, k), ∂H_h, ∂U_h) (the
        last two None without ``derivative``). Dense models solve all harmonics in one batched
        LAPACK call (a Duffing FRC spent 63 % of its time in one 1 × 1 solve per harmonic and
        speed); the others loop over :meth:`harmonic`."""
        k = B.shape[1]
        if not self.dense:
            out = [np.empty((n_harmonics, k, k), complex), np.empty((n_harmonics, k), complex)]
            if derivative:
                out += [np.empty((n_harmonics, k, k), complex), np.empty((n_harmonics, k), complex)]
            for j in range(n_harmonics):
                for arr, part in zip(out, self.harmonic(j + 1, w, B, derivative), strict=False):
                    arr[j] = part
            return tuple(out) if derivative else (*out, None, None)
        hit = self._dense_batch
        if hit is None or hit[0] is not B or hit[1].shape[0] != n_harmonics:
            h = np.arange(1, n_harmonics + 1, dtype=float)[:, None, None]
            rhs = np.zeros((n_harmonics, self.n, k + 1), dtype=complex)
            rhs[:, :, :k] = B  # the load column of h = 1 is set per call, the rest stays
            hit = self._dense_batch = (B, h, rhs, 1j * self.C, 1j * self.G)
        _, h, rhs, iC, iG = hit
        hw = h * w
        D = self.K + hw * (iC + w * iG - hw * self.M)  # (H, n, n)
        rhs[0, :, k] = self.load(1, w)
        Y = np.linalg.solve(D, rhs)
        if self._outputs is not None:  # as _record, all harmonics in one product
            PY = self._outputs.T @ Y
            for j in range(n_harmonics):
                self._transfers[j + 1, w] = (PY[j, :, :k], PY[j, :, k])
        BY = B.T @ Y
        Hh, Uh = BY[:, :, :k], BY[:, :, k]
        if not derivative:
            return Hh, Uh, None, None
        dD = h * (iC + (2 * w) * iG - (2 * hw) * self.M)
        BZ = B.T @ np.linalg.solve(D, dD @ Y)
        dUh = -BZ[:, :, k]
        if w != 0:
            dUh[0] += self.power / w * Uh[0]  # ∂F/∂Ω = (p/Ω) F on the loaded harmonic
        return Hh, Uh, -BZ[:, :, :k], dUh

    def _harmonic_banded(self, h: int, w: float, B: np.ndarray, derivative: bool):
        """``harmonic`` for h ≥ 1 on the banded path: see the module docstring."""
        if self.split is not None:
            return self._harmonic_planes(h, w, B, derivative)
        fac = self.solver_h(h, w)
        Bt, Bf = self._placement_arrays(B)
        n, b, k = self.n, self.band, Bt.shape[0]
        loaded = h == 1  # F_h = 0 for h ≥ 2: solve for B only
        rhs = np.empty((n, k + loaded), dtype=complex, order="F")
        rhs[:, :k] = Bf
        if loaded:
            rhs[:, k] = self.load(1, w)
        Y = fac.solve(rhs, overwrite=True)  # D⁻¹ [B F]
        self._record(h, w, Y, k)
        BY = Bt @ Y
        Hh, Uh = BY[:, :k], (BY[:, k] if loaded else np.zeros(k, dtype=complex))
        if not derivative:
            return Hh, Uh, None, None
        # Bᵀ ∂(D⁻¹)/∂Ω [B F] = −Bᵀ D⁻¹ D' Y = −(D'ᵀ W)ᵀ Y with W = D⁻ᵀ B
        W = fac.solve(Bf.copy(order="F"), trans=1, overwrite=True)
        cd = np.array([-2 * h * h * w, 1j * h, 2j * h * w])  # D' = −2h²Ω M + ih (C + 2Ω G)
        dband = (cd @ self._dS).reshape(n, 2 * b + 1).T
        return (Hh, Uh, *self._derivatives(dband, b, W, Y, Uh, w, loaded))

    def _derivatives(self, dband, b: int, W, Y, Uh, w: float, loaded: bool):
        """(∂H_h/∂Ω, ∂U_h/∂Ω) = −(D'ᵀ W)ᵀ Y, with the product by the band D' (zgbmv layout) and
        ∂F/∂Ω = (p/Ω) F on the loaded harmonic."""
        n, k = Y.shape[0], W.shape[1]
        V = np.empty((n, k), dtype=complex, order="F")
        for j in range(k):
            V[:, j] = blas.zgbmv(n, n, b, b, 1.0, dband, W[:, j], trans=1)
        P = V.T @ Y
        if not loaded:
            return -P[:, :k], np.zeros(k, dtype=complex)
        dF_ratio = self.power / w if w != 0 else 0.0
        return -P[:, :k], dF_ratio * Uh - P[:, k]

    def _harmonic_planes(self, h: int, w: float, B: np.ndarray, derivative: bool):
        """``_harmonic_banded`` in the plane basis of :mod:`rotordesign.hb.planes`: with
        D⁻¹ = Πᵀ V L⁻¹ U Π, L = diag(A − iΓ1, A + iΓ1), Bᵀ D⁻¹ [B F] = (Bᵀ Πᵀ V) L⁻¹ (U Π [B F]),
        and U Π B, Bᵀ Πᵀ V, U Π f are fixed: no basis change per call (each would cost more than
        the half-bandwidth 3 instead of 7 saves in zgbtrs). ∂D/∂Ω has the same two-plane form, so
        U Π D' Πᵀ V = L' = diag(A' − iΓ', A' + iΓ'), block-diagonal with the same band, and
        Bᵀ ∂(D⁻¹)/∂Ω [B F] = −(L'ᵀ W)ᵀ Y with Y = L⁻¹ U Π [B F], W = L⁻ᵀ (Bᵀ Πᵀ V)ᵀ."""
        lu = self.solver_h(h, w).lu
        split, n, b = self.split, self.n, self.half_band
        hit = self._plane_placement
        if hit is None or hit[0] is not B:
            VB = split.into_t(np.asarray(B, dtype=float))  # (Bᵀ Πᵀ V)ᵀ = Vᵀ Π B
            hit = self._plane_placement = (B, split.into(B), np.ascontiguousarray(VB.T), VB)
        _, UB, BV, VB = hit
        k = UB.shape[1]
        loaded = h == 1  # F_h = 0 for h ≥ 2: solve for B only
        merged = derivative and self.half_symmetric  # W = L⁻ᵀ VB = L⁻¹ VB: one zgbtrs
        rhs = np.empty((n, k + loaded + (k if merged else 0)), dtype=complex, order="F")
        rhs[:, :k] = UB
        if loaded:
            rhs[:, k] = w**self.power * self._f_planes
        if merged:
            rhs[:, k + loaded :] = VB
        Y = lu.solve(rhs, overwrite=True)  # L⁻¹ U Π [B F] (and L⁻¹ VB)
        if merged:
            Y, W = Y[:, : k + loaded], Y[:, k + loaded :]
        else:
            # both solves before any matrix product: a zgemm (BV @ Y) just before this half-band
            # zgbtrs was measured to slow it ~6× (130 vs 20 µs; a CPU-state effect)
            W = lu.solve(VB.copy(order="F"), trans=1, overwrite=True) if derivative else None
        self._record(h, w, Y, k, self._outputs_planes)
        BY = BV @ Y
        Hh, Uh = BY[:, :k], (BY[:, k] if loaded else np.zeros(k, dtype=complex))
        if not derivative:
            return Hh, Uh, None, None
        # L' = diag(−2h²Ω M1 + ih C1 ± 2hΩ G12 S), in zgbmv layout, the halves side by side
        m = split.p1.size
        cd = np.array([-2 * h * h * w, 1j * h, 2 * h * w])
        dband = np.empty((2, m * (2 * b + 1)), dtype=complex)
        np.dot(cd, self._dS_half, out=dband[0])
        cd[2] = -cd[2]
        np.dot(cd, self._dS_half, out=dband[1])
        dband = dband.reshape(n, 2 * b + 1).T
        return (Hh, Uh, *self._derivatives(dband, b, W, Y, Uh, w, loaded))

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

    def transfer(self, h: int, w: float):
        """The recorded (Pᵀ D_h⁻¹ B, Pᵀ D_h⁻¹ F_h) at (h, Ω), or None."""
        hit = self._transfers.get((h, 0.0 if h == 0 else w))
        for path in self._fast_paths:  # what the fast operator paths recorded instead
            if hit is None:
                hit = path.transfer(h, w)
        return hit

    def attach(self, path) -> None:
        """Take in a fast operator path (:mod:`rotordesign.hb.fast_operators`) that records
        transfers of its own: :meth:`transfer` then answers from them too, and
        :meth:`record_outputs` resets them (``path.forget()``). The paths serve harmonic balance,
        whose 0th harmonic needs D_0 = K (RealOperators builds it in, never asking for
        :meth:`static_solver`): K is checked here (:class:`UnheldStructure` if it is singular)."""
        self.check_held()
        self._fast_paths.append(path)

    def recover(self, h: int, w: float, B: np.ndarray, Fnl_h: np.ndarray, P: np.ndarray):
        """Pᵀ q_h with q_h = D_h⁻¹ (F_h + B F_nl,h): recorded transfers if any, else a solve."""
        hit = self.transfer(h, w)
        if hit is not None and P is self._outputs:
            return hit[0] @ Fnl_h + hit[1]
        solve = self.solver_h(h, w)
        q = solve(self.load(h, w) + B @ Fnl_h)
        return P.T @ q
