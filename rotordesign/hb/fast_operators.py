"""The fast paths by which HarmonicBalance gets the real operators of all harmonics at once.

:meth:`HarmonicBalance.receptance <rotordesign.hb.HarmonicBalance.receptance>` needs, at every
new speed, the real block operators H_op, U_ext (and their Ω-derivatives) on the HB coefficient
layout. The reference way is :meth:`LinearStructure.harmonic
<rotordesign.hb.receptance.LinearStructure.harmonic>` / ``harmonics``: the complex H_h, U_h of
each harmonic, reassembled into real 2k × 2k blocks. Where that per-call overhead dominated the
HB residual (issue 15), one of two strategies here builds the real operators directly instead
(``harmonic`` and ``harmonics`` stay, as the reference and for recovery):

* :class:`RealOperators`, small dense models (n (2H + 1) ≤ ``REAL_LIMIT``, the Duffing
  oscillator): the real block-diagonal A(Ω) of all harmonics from three stored matrices, one
  dgesv and one dgetrs; H_op, U_ext come out in the HB layout.
* :class:`PlaneOperators`, the plane split with complex-symmetric halves
  (:mod:`rotordesign.hb.planes`): solves for the r plane-1 DOFs that B touches (r = 1 for an SFD:
  2 right-hand sides instead of 5) and maps the halves' receptances onto the real 2k × 2k blocks
  with one fixed matrix.

Both record only what the response needs (a few rows), converted for a whole branch at once by
their ``recorded_responses``. Measured, residual at a new speed: Duffing H = 7 ~300 → ~90 µs,
paper rotor ~410 → ~240 µs (medians of 1200 and 900 calls, 1 thread).

A strategy works on the :class:`~rotordesign.hb.receptance.LinearStructure` it is made for
(its stored matrices, plane-split bands, LU per harmonic and recorded outputs) and attaches
itself to it, so that ``LinearStructure.transfer`` / ``recover`` also answer from its records
and ``LinearStructure.record_outputs`` resets them. HarmonicBalance holds the strategy
(:func:`fast_operators`); receptance.py does not import this module.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import blas, lapack

from rotordesign.hb.receptance import LinearStructure
from rotordesign.units import RPM

REAL_LIMIT = 64  # dense models with n (2H + 1) at most this: one real LU of all harmonics


def fast_operators(lin, n_harmonics: int, k: int) -> RealOperators | PlaneOperators | None:
    """The fast path that serves ``lin`` with H = ``n_harmonics`` and k local coordinates,
    attached to it, or None (the generic per-harmonic path; e.g. a SpeedDependentStructure)."""
    if not isinstance(lin, LinearStructure):
        return None
    for path in (RealOperators, PlaneOperators):
        if path.serves(lin, n_harmonics, k):
            return path(lin)
    return None


def _selection(P: np.ndarray):
    """What gives Pᵀ X: None for the identity, row indices r (Pᵀ X = X[r]: a gather, exact) when
    every column of P is a unit vector, as a placement that picks DOFs is, else Pᵀ itself."""
    rows = np.argmax(np.abs(P), axis=0)
    if not np.array_equal(P, np.eye(P.shape[0])[:, rows]):
        return np.ascontiguousarray(P.T)
    return None if np.array_equal(rows, np.arange(P.shape[0])) else rows


def _pick(select, X: np.ndarray) -> np.ndarray:
    """Pᵀ X with ``select`` from :func:`_selection`."""
    if select is None:
        return X
    return select @ X if select.ndim == 2 else X[select]


class RealOperators:
    """The dense small-model path: the real operators of all harmonics (h = 0 included) from one
    real LU of their block-diagonal A(Ω) (:meth:`operators`)."""

    def __init__(self, lin: LinearStructure):
        self.lin = lin
        self._fixed: tuple | None = None  # see _setup
        self._recorded: dict[float, np.ndarray] = {}  # Ω → recorded P_allᵀ A⁻¹ [B_all F]
        self._outputs_kept: tuple | None = None  # see _output_rows
        lin.attach(self)

    @staticmethod
    def serves(lin: LinearStructure, n_harmonics: int, k: int) -> bool:
        """Whether this path serves ``lin`` at this size (small dense models)."""
        small = lin.n * (2 * n_harmonics + 1) <= REAL_LIMIT
        return lin.dense and small and k > 0 and n_harmonics > 0

    def forget(self) -> None:
        """Drop the records (:meth:`LinearStructure.record_outputs` calls this)."""
        self._recorded = {}

    def _setup(self, n_harmonics: int, B: np.ndarray) -> tuple:
        """What :meth:`operators` needs that does not depend on Ω, for the last B and H."""
        lin = self.lin
        hit = self._fixed
        if hit is not None and hit[0] is B and hit[1] == n_harmonics:
            return hit
        n, k, nc = lin.n, B.shape[1], 2 * n_harmonics + 1
        N = n * nc
        # A(Ω) = A_K + Ω A_C + Ω² A_Q on the coefficient layout of :mod:`.fourier` (q's rows
        # c_0, a_1, b_1, ...): block 0 is K, block h the real form [[Dr, Di], [−Di, Dr]] of D_h
        # acting on (a_h, b_h) (Q_h = a_h − i b_h), Dr = K − h²Ω² M, Di = hΩ C + hΩ² G
        S = np.zeros((3, nc, n, nc, n))
        S[0, range(nc), :, range(nc), :] = lin.K
        for h in range(1, n_harmonics + 1):
            a, b = 2 * h - 1, 2 * h
            S[1, a, :, b, :], S[1, b, :, a, :] = h * lin.C, -h * lin.C
            S[2, a, :, a, :] = S[2, b, :, b, :] = -(h * h) * lin.M
            S[2, a, :, b, :], S[2, b, :, a, :] = h * lin.G, -h * lin.G
        # stored transposed: the combination reshaped C-ordered is Aᵀ, so A is Fortran-ordered
        ST = np.ascontiguousarray(S.reshape(3, N, N).transpose(0, 2, 1)).reshape(3, -1)
        rhs = np.zeros((N, k * nc + 1), order="F")  # [B_all, F]: the load column set per call
        rhs[:, : k * nc] = np.kron(np.eye(nc), B)
        if lin.f_static is not None:
            rhs[:n, -1] = lin.f_static
        select = _selection(np.kron(np.eye(nc), B))  # rows of A⁻¹ [B F] that B_allᵀ picks
        f = np.concatenate([lin.f.real, -lin.f.imag])  # F_1 / Ω^p on (a_1, b_1)
        # per call: [A; −A'] = [[1, Ω, Ω²], [0, −1, −2Ω]] A_(K,C,Q), one product into a buffer
        coef, AA = np.array([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0]]), np.empty((2, N * N))
        hit = self._fixed = (B, n_harmonics, ST, rhs, select, k * nc, f, coef, AA)
        return hit

    def operators(self, n_harmonics: int, w: float, B: np.ndarray, derivative: bool):
        """(H_op, U_ext, ∂H_op/∂Ω, ∂U_ext/∂Ω) of :class:`~rotordesign.hb.HarmonicBalance` in its
        real coefficient layout, from one real LU of the block-diagonal A(Ω) of all harmonics
        (h = 0 included): H_op = B_allᵀ A⁻¹ B_all, U_ext = B_allᵀ A⁻¹ F, ∂(A⁻¹) = −A⁻¹ A' A⁻¹.

        For a small dense model (the 1-DOF Duffing: 15 × 15) one LAPACK dgesv of all harmonics
        at once costs less than the per-call NumPy overhead of H complex solves and their real
        2k × 2k reassembly (issue 15: ~220 → ~50 µs per new speed; each NumPy call costs 1–3 µs
        here, so the calls are few). Partial pivoting never leaves a block of a block-diagonal
        matrix, so this is each harmonic's own real LU. The outputs are fresh arrays (views of
        LAPACK's results), never the buffers reused at the next call."""
        lin = self.lin
        _, _, ST, rhs, select, m, f, coef, AA = self._setup(n_harmonics, B)
        n, N = lin.n, rhs.shape[0]
        coef[0, 1], coef[0, 2], coef[1, 2] = w, w * w, -2 * w
        np.dot(coef, ST, out=AA)
        np.multiply(f, w**lin.power, out=rhs[n : 3 * n, -1])
        lu, piv, X, info = lapack.dgesv(AA[0].reshape(N, N).T, rhs, overwrite_a=True)
        if info != 0:
            raise np.linalg.LinAlgError(
                f"the dynamic stiffness at {w * RPM:.6g} rpm is singular (dgesv info = {info}: "
                "a zero pivot, e.g. an undamped mode at exactly a harmonic of this speed)"
            )
        if lin._outputs is not None:
            self._recorded[w] = self._output_rows(n_harmonics) @ X
        BX = _pick(select, X)
        Hop, U = BX[:, :m], BX[:, m]
        if not derivative:
            return Hop, U, None, None
        Z = lapack.dgetrs(lu, piv, AA[1].reshape(N, N).T.dot(X), overwrite_b=True)[0]  # −A⁻¹ A' X
        BZ = _pick(select, Z)
        dHop, dU = BZ[:, :m], BZ[:, m]
        if w != 0 and lin.power:  # ∂F_1/∂Ω = (p/Ω) F_1 on the loaded harmonic
            k = B.shape[1]
            dU[k : 3 * k] += lin.power / w * U[k : 3 * k]
        return Hop, U, dHop, dU

    def _output_rows(self, n_harmonics: int) -> np.ndarray:
        """P_allᵀ for the recorded outputs P (n × m) in the real layout, kept."""
        lin = self.lin
        hit = self._outputs_kept
        if hit is None or hit[0] != n_harmonics or hit[1] is not lin._outputs:
            nc = 2 * n_harmonics + 1
            PT = np.ascontiguousarray(np.kron(np.eye(nc), lin._outputs).T)
            hit = self._outputs_kept = (n_harmonics, lin._outputs, PT)
        return hit[2]

    def transfer(self, h: int, w: float):
        """:meth:`LinearStructure.transfer` (h, Ω) from the recorded P_allᵀ A⁻¹ [B_all F] of
        :meth:`operators`:
        the a-columns of the real block of D_h⁻¹ B hold (Re, −Im) of the complex one."""
        PX = self._recorded.get(w)
        if PX is None:
            return None
        m, k = self.lin._outputs.shape[1], self._fixed[0].shape[1]
        if h == 0:
            return PX[:m, :k] + 0j, PX[:m, -1] + 0j
        ra, rb, ca = (2 * h - 1) * m, 2 * h * m, (2 * h - 1) * k
        T = PX[ra : ra + m, ca : ca + k] - 1j * PX[rb : rb + m, ca : ca + k]
        return T, PX[ra : ra + m, -1] - 1j * PX[rb : rb + m, -1]

    def recorded_responses(self, speeds, F: np.ndarray, n_harmonics: int, k: int):
        """Pᵀ q_h (p × H+1 × m phasors) at the points with nonlinear-force coefficients F
        (p × k(2H + 1)) from what :meth:`operators` recorded, all points in a few batched
        products; None unless every speed was recorded so.
        (The per-point, per-harmonic :meth:`transfer` conversion cost ~15 µs a call: more
        than the solve it saves, at every point of a branch.)"""
        p = len(speeds)
        if self._recorded and all(w in self._recorded for w in speeds):
            PX = np.array([self._recorded[w] for w in speeds])  # (p, m nc, k nc + 1)
            c = (np.matmul(PX[:, :, :-1], F[:, :, None])[:, :, 0] + PX[:, :, -1]).reshape(
                p, 2 * n_harmonics + 1, -1
            )
            return np.concatenate([c[:, :1] + 0j, c[:, 1::2] - 1j * c[:, 2::2]], axis=1)
        return None


class _PlaneOps:
    """What :meth:`PlaneOperators.operators` keeps per placement B and H."""

    __slots__ = ("B", "H", "rhs", "qrows", "r", "McT", "template", "dest", "src", "N", "gp",
                 "gm", "dS", "width", "mask", "half_of")  # fmt: skip

    def __init__(self, *values):
        for name, value in zip(self.__slots__, values, strict=True):
            setattr(self, name, value)


class PlaneOperators:
    """The plane-split path: the real operators of an isotropic rotor with complex-symmetric
    halves, built from the few rows of the halves' solves that B touches (:meth:`operators`)."""

    def __init__(self, lin: LinearStructure):
        self.lin = lin
        self._ops: _PlaneOps | None = None  # see _setup
        self._recorded: dict[tuple[int, float], np.ndarray] = {}  # (h, Ω) → recorded products
        self._outputs_kept: tuple | None = None  # see _output_rows
        lin.attach(self)

    @staticmethod
    def serves(lin: LinearStructure, n_harmonics: int, k: int) -> bool:
        """Whether this path serves ``lin`` (isotropic, symmetric halves) at this size (H = 0
        has no harmonic to solve: the generic path)."""
        return lin.split is not None and lin.half_symmetric and k > 0 and n_harmonics > 0

    def forget(self) -> None:
        """Drop the records (:meth:`LinearStructure.record_outputs` calls this)."""
        self._recorded = {}

    def _setup(self, n_harmonics: int, B: np.ndarray) -> _PlaneOps:
        """What :meth:`operators` needs that does not depend on Ω, for the last B and H.

        With b1 = B[p1] = Q α, S b2 = S B[p2] = Q β (Q the unit vectors on the r plane-1 DOFs
        that B touches, α, β exact), U Π B = ½ [Q γ+; Q γ−] and Vᵀ Π B = [Q γ−; Q γ+],
        γ± = α ± iβ, so with [Y+; Y−] = L⁻¹ [Q; Q] (L = diag(L+, L−), r columns) and
        y_F = L⁻¹ U Π F, G± = Qᵀ Y±, g_F± = Qᵀ y_F±:

            H_h = ½ (γ−ᵀ G+ γ+ + γ+ᵀ G− γ−),   U_h = γ−ᵀ g_F+ + γ+ᵀ g_F−,

        and, L± being complex symmetric (W = L⁻ᵀ Vᵀ Π B = [Y+ γ−; Y− γ+]), ∂H_h/∂Ω and the
        load's part of ∂U_h/∂Ω are the same maps, negated, of G'± = Y±ᵀ L±' [Y±, y_F±]. For the
        SFD (k = 2: v, w of one node) r = 1: two right-hand sides instead of five."""
        lin = self.lin
        hit = self._ops
        if hit is not None and hit.B is B and hit.H == n_harmonics:
            return hit
        split, H = lin.split, n_harmonics
        m, k, nc, b = split.p1.size, B.shape[1], 2 * n_harmonics + 1, lin.half_band
        N = k * nc
        rows, gp, gm = self._touched(B)
        r = rows.size
        rhs = np.zeros((lin.n, r + 1), dtype=complex, order="F")  # [Q; Q], then U Π F
        rhs[rows, np.arange(r)] = rhs[m + rows, np.arange(r)] = 1.0
        # [H_h.ravel(), U_h] = Mc g with g = Y[rows, m + rows].ravel(), Y = L⁻¹ rhs (n × r + 1)
        R, width = k * k + k, r + 1
        Mc = np.zeros((R, 2 * r, width), dtype=complex)
        Mc[: k * k, :r, :r] = 0.5 * np.einsum("qa,cb->abqc", gm, gp).reshape(k * k, r, r)
        Mc[: k * k, r:, :r] = 0.5 * np.einsum("qa,cb->abqc", gp, gm).reshape(k * k, r, r)
        Mc[k * k :, :r, r], Mc[k * k :, r:, r] = gm.T, gp.T
        Mc = Mc.reshape(R, -1)
        # [g; g'] per harmonic (2H rows) times [Mc; −Mc]ᵀ: the negated copy puts signs by indexing
        McT = np.ascontiguousarray(np.vstack([Mc, -Mc]).T)
        # flat output: [H_op; ∂H_op/∂Ω] (2N × N), U_ext (N), ∂U_ext/∂Ω (N); the real parts are
        # read from (g McT).view(float), shape (H, 2 (g, g'), 2R, 2 (re, im))
        Hh0, Uh0 = lin.harmonic(0, 0.0, B, False)[:2]
        template = np.zeros(2 * N * N + 2 * N)
        template[: 2 * N * N].reshape(2 * N, N)[:k, :k] = Hh0.real
        template[2 * N * N : 2 * N * N + k] = Uh0.real
        dest, src = [], []

        def f(j, col, neg, rho, part):
            return (((j * 2 + col) * 2 * R + neg * R + rho) * 2) + part

        for j in range(H):
            s0 = k + 2 * k * j
            for a in range(k):
                for c in range(k):
                    rho = a * k + c
                    for off, col in ((0, 0), (N, 1)):  # H_op, then ∂H_op/∂Ω = −(Mc g')
                        for (ra, cb), neg, part in (
                            ((a, c), col, 0), ((a, k + c), col, 1),
                            ((k + a, c), 1 - col, 1), ((k + a, k + c), col, 0),
                        ):  # fmt: skip
                            dest.append((off + s0 + ra) * N + s0 + cb)
                            src.append(f(j, col, neg, rho, part))
            if j == 0:  # the loaded harmonic: U = (Re, −Im) U_h, ∂U = −(Re, −Im) of Mc g'
                for a in range(k):
                    rho = k * k + a
                    for base, col in ((2 * N * N, 0), (2 * N * N + N, 1)):
                        dest += [base + s0 + a, base + s0 + k + a]
                        src += [f(0, col, col, rho, 0), f(0, col, 1 - col, rho, 1)]
        # L_h' = diag(ih C1 + Ω (−2h² M1 ± 2h G12 S)) in zgbmv layout: two stored terms per h
        dS = [None]
        for h in range(1, H + 1):
            M1, C1, G1 = lin._dS_half
            base = np.tile(1j * h * C1, 2)
            slope = np.concatenate([-2 * h * h * M1 + 2 * h * G1, -2 * h * h * M1 - 2 * h * G1])
            dS.append((base, slope))
        mask = np.zeros((2 * r, lin.n))  # row j < r: plane-1 half, row r + j: plane-2 half
        mask[:r, :m], mask[r:, m:] = 1.0, 1.0
        hit = self._ops = _PlaneOps(
            B, H, rhs, np.concatenate([rows, m + rows]), r, McT, template, np.array(dest),
            np.array(src), N, gp, gm, dS, 2 * b + 1, mask, np.tile(np.arange(r), 2),
        )  # fmt: skip
        return hit

    def _touched(self, P: np.ndarray):
        """(rows, γ+, γ−): the plane-1 positions that P (n × c) touches, and with b1 = P[p1],
        S b2 = S P[p2] there, γ± = b1 ± i S b2 (exact: b1, S b2 vanish elsewhere)."""
        split = self.lin.split
        Pf = np.asarray(P, dtype=float)
        b1, sb2 = Pf[split.p1], split.sign[:, None] * Pf[split.p2]
        rows = np.flatnonzero(np.any(b1 != 0, axis=1) | np.any(sb2 != 0, axis=1))
        return rows, b1[rows] + 1j * sb2[rows], b1[rows] - 1j * sb2[rows]

    def _output_rows(self) -> tuple:
        """(rows of Y to gather: the receptance's 2r, then the outputs', γo+, γo−) for the
        recorded outputs P, as :meth:`_touched`: Pᵀ D⁻¹ b = (Vᵀ Π P)ᵀ L⁻¹ U Π b =
        γo−ᵀ Y+[rows] + γo+ᵀ Y−[rows]."""
        lin = self.lin
        hit = self._outputs_kept
        if hit is None or hit[0] is not lin._outputs or hit[4] is not self._ops:
            rows, gp, gm = self._touched(lin._outputs)
            m = lin.split.p1.size
            keep = np.concatenate([self._ops.qrows, rows, m + rows])
            hit = self._outputs_kept = (lin._outputs, keep, gp, gm, self._ops)
        return hit

    def operators(self, n_harmonics: int, w: float, B: np.ndarray, derivative: bool):
        """(H_op, U_ext, ∂H_op/∂Ω, ∂U_ext/∂Ω, [H_op; ∂H_op/∂Ω]) of
        :class:`~rotordesign.hb.HarmonicBalance` in its real layout on the plane-split path,
        built directly (see :meth:`_setup`): r + 1 right-hand sides per harmonic, r band
        products, and the real 2k × 2k blocks of all harmonics placed by one gather and one
        scatter (issue 15: the complex H_h, U_h and their reassembly cost more than the LU;
        measured on the paper rotor ~300 → ~190 µs per new speed)."""
        lin = self.lin
        op = self._setup(n_harmonics, B)
        H, r, N, n, b = op.H, op.r, op.N, lin.n, lin.half_band
        g = np.zeros((H, 2, 2 * r, r + 1), dtype=complex)  # [h, 0] = g, [h, 1] = g'
        rows = op.qrows
        if lin._outputs is not None:
            if (0, 0.0) not in lin._transfers:
                lin.harmonic(0, w, B, False)  # records the static transfer once
            rows = self._output_rows()[1]  # [Q rows, output rows]
        for h in range(1, H + 1):
            lu = lin.solver_h(h, w).lu
            if h == 1:  # zgbtrs copies the kept right-hand sides (no overwrite)
                np.multiply(lin._f_planes, w**lin.power, out=op.rhs[:, r])
                Y = lu.solve(op.rhs)
            else:  # F_h = 0 for h ≥ 2
                Y = lu.solve(op.rhs[:, :r])
            cols = Y.shape[1]
            Yr = Y[rows]
            g[h - 1, 0, :, :cols] = Yr[: 2 * r]
            if lin._outputs is not None:
                self._recorded[h, w] = Yr[2 * r :]
            if derivative:
                base, slope = op.dS[h]
                dband = slope * w
                dband += base
                dband = dband.reshape(n, op.width).T
                V = np.empty((r, n), dtype=complex)
                for j in range(r):  # L'ᵀ [Y+; Y−] column by column (zgbmv)
                    V[j] = blas.zgbmv(n, n, b, b, 1.0, dband, Y[:, j], trans=1)
                # [V+ᵀ Y+; V−ᵀ Y−] as one product: V's halves masked onto 2r rows
                g[h - 1, 1, :, :cols] = (V[op.half_of] * op.mask).dot(Y)
        if derivative and w != 0 and lin.power:  # ∂F_1/∂Ω = (p/Ω) F_1: in g' (see the setup)
            g[0, 1, :, r] -= lin.power / w * g[0, 0, :, r]
        out = op.template.copy()
        out[op.dest] = g.reshape(2 * H, -1).dot(op.McT).view(float).ravel()[op.src]
        HdH = out[: 2 * N * N].reshape(2 * N, N)
        if not derivative:
            return HdH[:N], out[2 * N * N : 2 * N * N + N], None, None, None
        return HdH[:N], out[2 * N * N : 2 * N * N + N], HdH[N:], out[2 * N * N + N :], HdH

    def transfer(self, h: int, w: float):
        """:meth:`LinearStructure.transfer` (h, Ω) from the rows of Y = L⁻¹ [[Q; Q], U Π F]
        kept by :meth:`operators`: with L⁻¹ U Π B = ½ [Y+ γ+; Y− γ−] (:meth:`_setup`),
        Pᵀ D_h⁻¹ B = ½ (γo−ᵀ Y+ γ+ + γo+ᵀ Y− γ−), Pᵀ D_h⁻¹ F_h = γo−ᵀ y_F+ + γo+ᵀ y_F−."""
        Yk = self._recorded.get((h, w))
        if Yk is None:
            return None
        op, (_, _, gop, gom, _) = self._ops, self._output_rows()
        r, ro = op.r, gop.shape[0]
        top, bottom = Yk[:ro], Yk[ro:]
        T = 0.5 * (gom.T @ top[:, :r] @ op.gp + gop.T @ bottom[:, :r] @ op.gm)
        if Yk.shape[1] > r:
            return T, gom.T @ top[:, r] + gop.T @ bottom[:, r]
        return T, np.zeros(T.shape[0], dtype=complex)

    def recorded_responses(self, speeds, F: np.ndarray, n_harmonics: int, k: int):
        """As :meth:`RealOperators.recorded_responses`, from what :meth:`operators` recorded."""
        p = len(speeds)
        static = self.lin._transfers.get((0, 0.0))
        keys = [(h, w) for w in speeds for h in range(1, n_harmonics + 1)]
        if static is None or not self._recorded or not all(q in self._recorded for q in keys):
            return None
        op, (_, _, gop, gom, _) = self._ops, self._output_rows()
        r, ro, H = op.r, gop.shape[0], n_harmonics
        Yk = np.zeros((p, H, 2 * ro, r + 1), dtype=complex)
        for i, q in enumerate(keys):  # h ≥ 2 has no load column: left zero
            y = self._recorded[q]
            Yk[i // H, i % H, :, : y.shape[1]] = y
        c = F.reshape(p, 2 * H + 1, k)
        Fh = c[:, 1::2] - 1j * c[:, 2::2]  # (p, H, k) phasors of h ≥ 1
        # ½ Y± γ± F_h + y_F±, then γo∓ᵀ: Pᵀ D_h⁻¹ (B F_h + F_ext,h) (see transfer)
        top = 0.5 * np.matmul(Yk[:, :, :ro, :r], (Fh @ op.gp.T)[..., None])[..., 0]
        bottom = 0.5 * np.matmul(Yk[:, :, ro:, :r], (Fh @ op.gm.T)[..., None])[..., 0]
        out = np.empty((p, H + 1, gop.shape[1]), dtype=complex)
        out[:, 1:] = (top + Yk[:, :, :ro, r]) @ gom + (bottom + Yk[:, :, ro:, r]) @ gop
        out[:, 0] = c[:, 0] @ static[0].T + static[1]
        return out
