"""The two bending planes of an isotropic rotor: D_h = K − (hΩ)² M + i hΩ (C + Ω G) splits exactly.

Order the DOFs as (plane 1, plane 2), plane 1 = (v, tz), plane 2 = (w, ty) mapped node by node
onto plane 1 (w ↔ v, ty ↔ tz). If K, M, C do not couple the planes and are the same in both up to
a sign matrix S = diag(±1) on the mapped DOFs (K2 = S K1 S, ...), and G only couples the planes,
then D = [[A, B12], [B21, S A S]] with A = K1 − h²Ω² M1 + i hΩ C1, B12 = i hΩ² G12,
B21 = i hΩ² G21. If moreover S G21 = −G12 S (for a skew G: G12 S symmetric), write x2 = S z and
Γ1 = B12 S = i hΩ² G12 S; D x = b becomes A x1 + Γ1 z = b1, −Γ1 x1 + A z = S b2, and
y± = x1 ± i z decouple it: (A ∓ i Γ1) y± = b1 ± i S b2, x1 = (y+ + y−)/2, z = (y+ − y−)/(2i).
Dᵀ has the same form with A → Aᵀ, Γ1 → −Γ1ᵀ, so Dᵀ x = b is (A ± i Γ1)ᵀ y± = b1 ± i S b2: the
transposed solves of the same two half-size LUs, swapped. Each half has n/2 DOFs and, in
node-major order, a far smaller half-bandwidth (3 instead of 7 for the paper rotor), so the two
banded LUs together cost several times fewer flops than the full one (in practice, as LAPACK's
band routines cost per column at this size, ~2× less time). Nothing is approximated;
the conditions are checked to ``rtol`` of each matrix's largest entry.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.sparse as sp

PARTNER = {"v": "w", "tz": "ty"}  # plane-1 DOF name → its plane-2 partner at the same node


@dataclass(frozen=True)
class PlaneSplit:
    """``p1``: global indices of the plane-1 DOFs (v, tz) in label order; ``p2``: their partners
    (w, ty), ``p2[k]`` mapped onto ``p1[k]``; ``sign``: the diagonal of S in plane-1 order."""

    p1: np.ndarray
    p2: np.ndarray
    sign: np.ndarray

    # In matrices: with Π the permutation b ↦ [b1; b2] (b[perm]) and the stacked
    # [y+; y−], D⁻¹ = Πᵀ V diag(A − iΓ1, A + iΓ1)⁻¹ U Π, U = ½ [[I, iS], [I, −iS]],
    # V = [[I, I], [−iS, iS]] (the ½ of x1, z moved into U), and D⁻ᵀ = Πᵀ Uᵀ diag(·)⁻ᵀ Vᵀ Π.
    # ``into`` = U Π, ``into_t`` = Vᵀ Π, ``out`` = Πᵀ V, ``out_t`` = Πᵀ Uᵀ; each is a gather or a
    # scatter and three or four whole-array operations (measured ~2 µs each for 176 × 3).

    @cached_property
    def perm(self) -> np.ndarray:
        return np.concatenate([self.p1, self.p2])

    @cached_property
    def inverse(self) -> np.ndarray:
        return np.argsort(self.perm)

    @cached_property
    def _iS(self) -> np.ndarray:
        return (1j * self.sign)[:, None]

    def _mix(self, b: np.ndarray, a: float, c: np.ndarray) -> np.ndarray:
        """[a b1 + c b2; a b1 − c b2] (Fortran-ordered, complex) of b (n × r) in DOF order."""
        m = self.p1.size
        g = np.take(b, self.perm, axis=0)
        b1 = g[:m] if a == 1 else a * g[:m]
        t = c * g[m:]
        r = np.empty(g.shape, dtype=complex, order="F")
        np.add(b1, t, out=r[:m])
        np.subtract(b1, t, out=r[m:])
        return r

    def _unmix(self, y: np.ndarray, a: float, c: np.ndarray) -> np.ndarray:
        """x in DOF order with x1 = a (y+ + y−), x2 = c (y+ − y−), y = [y+; y−] (n × r)."""
        m = self.p1.size
        x = np.empty(y.shape, dtype=complex)
        np.add(y[:m], y[m:], out=x[:m])
        if a != 1:
            x[:m] *= a
        np.subtract(y[:m], y[m:], out=x[m:])
        x[m:] *= c
        return np.take(x, self.inverse, axis=0)

    def into(self, b: np.ndarray) -> np.ndarray:
        """U Π b: the stacked right-hand side [r+; r−] / 2 = [b1 ± i S b2] / 2."""
        return self._mix(b, 0.5, 0.5 * self._iS)

    def into_t(self, b: np.ndarray) -> np.ndarray:
        """Vᵀ Π b = [b1 − i S b2; b1 + i S b2]."""
        return self._mix(b, 1.0, -self._iS)

    def out(self, y: np.ndarray) -> np.ndarray:
        """Πᵀ V y: x1 = y+ + y−, x2 = S z = −i S (y+ − y−)."""
        return self._unmix(y, 1.0, -self._iS)

    def out_t(self, y: np.ndarray) -> np.ndarray:
        """Πᵀ Uᵀ y: x1 = (y+ + y−)/2, x2 = i S (y+ − y−)/2."""
        return self._unmix(y, 0.5, 0.5 * self._iS)


def _pairs(dof_labels: tuple[str, ...] | None, n: int):
    """(p1, p2, rotation) from labels ``"<node>.<name>"`` (``rotation[k]``: p1[k] is a "tz"), or
    None unless every DOF is in exactly one pair."""
    if not dof_labels or len(dof_labels) != n:
        return None
    key = (dof_labels, n)
    if key not in _PAIRS:  # the same labels for every HB and reduction of one model: kept
        if len(_PAIRS) >= 16:
            _PAIRS.clear()
        _PAIRS[key] = _find_pairs(dof_labels, n)
    return _PAIRS[key]


_PAIRS: dict = {}  # (labels, n) → _find_pairs: a Python loop over the labels (~3 ms at 2576)


def _find_pairs(dof_labels: tuple[str, ...], n: int):
    index = {label: i for i, label in enumerate(dof_labels)}
    if len(index) != n:
        return None
    p1, p2, rotation = [], [], []
    for i, label in enumerate(dof_labels):
        node, _, name = label.rpartition(".")
        if name in PARTNER:
            j = index.get(f"{node}.{PARTNER[name]}")
            if j is None:
                return None
            p1.append(i)
            p2.append(j)
            rotation.append(name == "tz")
    if 2 * len(p1) != n or len(set(p1) | set(p2)) != n:  # a DOF outside the planes: no split
        return None
    pairs = np.array(p1), np.array(p2), np.array(rotation, dtype=bool)
    for p in pairs:
        p.flags.writeable = False  # shared through _PAIRS
    return pairs


def plane_split(K, M, C, G, dof_labels: tuple[str, ...] | None, rtol: float = 1e-12):
    """The :class:`PlaneSplit` of K, M, C, G (sparse or dense, n × n), or None when the labels
    do not pair the DOFs into the two planes or any condition of the module docstring fails."""
    entries = []
    for X in (K, M, C, G):
        X = sp.coo_matrix(X, dtype=float)
        X.sum_duplicates()
        entries.append((X.row, X.col, X.data))
    return split_entries(entries, dof_labels, K.shape[0], rtol)


def split_entries(entries, dof_labels, n: int, rtol: float = 1e-12) -> PlaneSplit | None:
    """:func:`plane_split` from the (rows, cols, data) of K, M, C, G, each without duplicate
    entries (LinearStructure passes its common pattern: no sparse matrix is built).

    Of the four sign choices S = diag(±1 on translations, ±1 on rotations) only the product σ of
    the two signs enters the conditions (X2 = S X1 S and S G21 = −G12 S compare entries (i, j)
    times s_i s_j, which is σ between a translation and a rotation and 1 otherwise; S and −S are
    the same split), so σ = +1 and σ = −1 are tried."""
    pairs = _pairs(dof_labels, n)
    if pairs is None:
        return None
    p1, p2, rotation = pairs
    m = p1.size
    plane, pos = np.zeros(n, dtype=int), np.empty(n, dtype=int)
    plane[p2], pos[p1], pos[p2] = 1, np.arange(m), np.arange(m)

    layouts: dict[tuple[int, int], tuple] = {}  # per (rows, cols) arrays: matrices may share them

    def blocks(rows, cols, data):
        """Per (row plane, column plane): (key i·m + j in plane-1 indices, data, whether i, j are
        one translation and one rotation), and the largest |entry|."""
        layout = layouts.get((id(rows), id(cols)))
        if layout is None:
            i, j, a = pos[rows], pos[cols], 2 * plane[rows] + plane[cols]
            key, mixed = i * m + j, rotation[i] != rotation[j]
            where = [np.flatnonzero(a == q) for q in range(4)]
            layout = layouts[id(rows), id(cols)] = [(key[w], mixed[w], w) for w in where]
        out = [(key, data[w], mixed) for key, mixed, w in layout]
        return out, float(np.abs(data).max(initial=0.0))

    def small(data: np.ndarray, scale: float) -> bool:
        return data.size == 0 or float(np.abs(data).max()) <= rtol * scale

    def residual(first, second, sigma: float) -> np.ndarray:
        """Entry-wise second + σ^mixed · first, on the union of their keys."""
        scaled = np.where(first[2], sigma, 1.0) * first[1]
        if np.array_equal(first[0], second[0]):  # the same entries in the same order: common
            return second[1] + scaled
        keys = np.concatenate([second[0], first[0]])
        values = np.concatenate([second[1], scaled])
        _, where = np.unique(keys, return_inverse=True)
        return np.bincount(where.ravel(), weights=values)

    (*kmc, (g, g_scale)) = [blocks(*e) for e in entries]
    # blocks: 0 = (plane 1, plane 1), 1 = (1, 2), 2 = (2, 1), 3 = (2, 2)
    if not all(small(bl[1][1], sc) and small(bl[2][1], sc) for bl, sc in kmc):
        return None  # K, M, C couple the planes
    if not (small(g[0][1], g_scale) and small(g[3][1], g_scale)):
        return None  # G has in-plane entries
    for sigma in (1.0, -1.0):
        # X2 − S X1 S = 0 (X = K, M, C) and S G21 + G12 S = 0, i.e. G21 + S G12 S = 0
        same = all(
            small(residual((bl[0][0], -bl[0][1], bl[0][2]), bl[3], sigma), sc) for bl, sc in kmc
        )
        if same and small(residual(g[1], g[2], sigma), g_scale):
            return PlaneSplit(p1, p2, np.where(rotation, sigma, 1.0))
    return None
