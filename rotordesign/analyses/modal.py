"""Modal analysis of the linear rotor: natural frequencies, whirl, Campbell, critical speeds.

The rotor at spin speed Ω is ``M q'' + (C + Ω G) q' + K q = 0``; with q = Re(φ e^{λt}) this is the
quadratic eigenproblem ``(λ² M + λ D + K) φ = 0``, D = C + ΩG, solved in first-order form
``A x = λ B x`` with x = [φ; λφ], A = [[0, I], [−K, −D]], B = [[I, 0], [0, M]]. Frequencies are
the damped ones, Im λ / 2π, of the eigenvalues with Im λ > 0; ζ = −Re λ / |λ|.

Whirl (SPEC §1: the spin turns from v towards w). For λ = iω, ω > 0, a node moving as
v = Re(V e^{iωt}), w = Re(W e^{iωt}) splits into a forward circle F = (V + iW)/2 and a backward
circle B = (V − iW)/2, and |F|² − |B|² = −Im(conj(V) W). Forward: v = cos ωt, w = sin ωt, i.e.
W = −iV, gives −Im(conj V · W) = |V|² > 0. The sum of this over the nodes decides the whirl;
"mixed" when nodes carrying more than :data:`MIXED_FRACTION` of it disagree with the total.

Cost (paper rotor, 176 DOFs, one BLAS thread; benchmarks/bench_modal.py): a Campbell point
≈ 25 ms (ARPACK), three damped critical speeds ≈ 25–30 ms, undamped ≈ 9 ms — cheap enough
for a calibration loop.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.linalg as la
import scipy.sparse as sp

from rotordesign.analyses import eigen
from rotordesign.model.assembly import Rotor, assemble
from rotordesign.model.config import RotorModel

MIXED_FRACTION = 0.2
TWO_PI = 2 * np.pi


@dataclass(frozen=True)
class Mode:
    hz: float  # damped natural frequency [Hz]
    rpm: float  # the same frequency in rpm (60 hz)
    whirl: str  # "forward" | "backward" | "mixed"
    damping_ratio: float
    shape: np.ndarray  # complex (n_dof,), q = Re(shape e^{λt}); largest node orbit = 1
    eigenvalue: complex = 0j  # λ [1/s]
    speed: float = 0.0  # spin speed Ω [rad/s] it was computed at


def as_rotor(rotor_or_model: Rotor | RotorModel) -> Rotor:
    return assemble(rotor_or_model) if isinstance(rotor_or_model, RotorModel) else rotor_or_model


# --- whirl and shapes ---------------------------------------------------------------------------


def node_whirl(shape: np.ndarray, ell: float) -> np.ndarray:
    """|F|² − |B|² = −Im(conj V · W) of each (v, w) and, weighted by ℓ², each (θz, θy) pair.

    Positive = forward. Slopes follow the same convention (θy = −iθz for a forward cone), and
    count so that a pure tilt mode (no translation) still has a whirl sense; ℓ (a typical
    element length) turns a slope into a displacement across one element.
    """
    V, W = shape[0::2], shape[1::2]  # (v, θz, v, θz, ...) and (w, θy, ...)
    weight = np.tile([1.0, ell**2], len(V) // 2)
    return -np.imag(np.conj(V) * W) * weight


def whirl_of(shape: np.ndarray, ell: float = 0.0) -> str:
    h = node_whirl(shape, ell)
    total, scale = h.sum(), np.abs(h).sum()
    V, W = shape[0::2], shape[1::2]
    size = float(np.sum((np.abs(V) ** 2 + np.abs(W) ** 2) * np.tile([1.0, ell**2], len(V) // 2)))
    if scale <= 1e-9 * size:
        return "mixed"  # planar motion: no whirl sense
    disagree = np.abs(h[np.sign(h) != np.sign(total)]).sum()
    if disagree > MIXED_FRACTION * scale:
        return "mixed"
    return "forward" if total > 0 else "backward"


def typical_length(rotor: Rotor) -> float:
    return float(np.mean(np.diff(rotor.nodes)))


def normalise(shape: np.ndarray) -> np.ndarray:
    """Scale so the largest node orbit (|V|² + |W|²)^½ is 1, the largest component real > 0."""
    r = np.abs(shape[0::4]) ** 2 + np.abs(shape[1::4]) ** 2
    j = int(np.argmax(r))
    if r[j] == 0:  # rotation-only shape (cannot happen for a rotor with mass on every node)
        return shape / shape[np.argmax(np.abs(shape))]
    k = 4 * j + int(np.abs(shape[4 * j + 1]) > np.abs(shape[4 * j]))
    return shape * (np.exp(-1j * np.angle(shape[k])) / np.sqrt(r[j]))


def split_whirl(shapes: np.ndarray, ell: float) -> np.ndarray:
    """Turn a degenerate pair (columns spanning one eigenspace) into its pure-whirl combinations.

    At Ω = 0 an isotropic rotor has every eigenvalue twice and the solver returns any basis of the
    pair (often planar v and w modes); the extremes of the whirl form (:func:`node_whirl`) over
    the pair are its forward and backward circular modes.
    """
    V, W = shapes[0::2], shapes[1::2]
    weight = np.tile([1.0, ell**2], V.shape[0] // 2)[:, None]
    H = 0.5j * (V.conj().T @ (weight * W) - W.conj().T @ (weight * V))  # Hermitian
    gram = shapes.conj().T @ shapes
    _, c = la.eigh(H, gram)
    return shapes @ c


def modes_from_eigen(
    lam: np.ndarray, phi: np.ndarray, speed: float, n_modes: int, ell: float
) -> list[Mode]:
    """Positive-frequency eigenpairs -> Modes, lowest first, degenerate pairs split by whirl."""
    keep = (lam.imag > 1e-9 * max(np.abs(lam).max(initial=0.0), 1.0)) & (abs(lam) > eigen.RIGID)
    lam, phi = lam[keep], phi[:, keep]
    # the lowest by |λ| (as the sparse solver finds them): this drops the overdamped high
    # modes of Rayleigh damping, whose tiny gyroscopic Im λ would otherwise sort first
    near = np.argsort(np.abs(lam))[: n_modes + 1]
    order = near[np.argsort(lam[near].imag)]
    lam, phi = lam[order], phi[:, order]
    i = 0
    while i < len(lam) - 1:  # repeated eigenvalues: choose the whirl-pure basis
        if abs(lam[i + 1] - lam[i]) <= 1e-8 * abs(lam[i]):
            phi[:, i : i + 2] = split_whirl(phi[:, i : i + 2], ell)
            i += 2
        else:
            i += 1
    out = []
    for k in range(min(n_modes, len(lam))):
        shape = normalise(phi[:, k])
        hz = float(lam[k].imag / TWO_PI)
        zeta = float(-lam[k].real / abs(lam[k]))
        out.append(Mode(hz, 60 * hz, whirl_of(shape, ell), zeta, shape, complex(lam[k]), speed))
    return out


# --- public API ---------------------------------------------------------------------------------


def natural_frequencies(
    rotor_or_model: Rotor | RotorModel,
    speed: float,
    n_modes: int = 12,
    method: str = "auto",
    constrained: Sequence[int] = (),
) -> list[Mode]:
    """The lowest ``n_modes`` modes at spin speed ``speed`` [rad/s], lowest frequency first.

    ``method``: "dense" (LAPACK on the 2n first-order form), "sparse" (ARPACK shift-invert about
    λ = 0; needs a non-singular K, i.e. a supported rotor) or "auto" (sparse for large rotors
    with supports). ``constrained``: global DOF indices held at zero (e.g. pinned ends in tests);
    the returned shapes are zero there. Rigid-body (zero-frequency) modes are left out.
    """
    rotor = as_rotor(rotor_or_model)
    D = rotor.C + speed * rotor.G
    free = np.setdiff1d(np.arange(rotor.n_dof), np.asarray(constrained, dtype=int))
    groups = [free]
    if speed == 0.0 and planes_decoupled(rotor):
        # every frequency of an isotropic rotor is double at rest, which stalls ARPACK: solve
        # the v- and w-planes apart (the pair is then split into forward/backward whirl)
        groups = [free[free % 4 % 2 == 0], free[free % 4 % 2 == 1]]
    lams, phis = [], []
    for idx in groups:
        M_, D_, K_ = (sp.csc_matrix(A)[idx][:, idx] for A in (rotor.M, D, rotor.K))
        use_sparse = method == "sparse" or (method == "auto" and len(idx) > eigen.DENSE_LIMIT)
        if use_sparse:
            pairs = n_modes + 2 if len(groups) == 1 else n_modes // 2 + 3
            lam, phi = eigen.sparse_modes(M_, D_, K_, n_pairs=pairs)
        else:
            lam, phi = eigen.dense_modes(M_, D_, K_)
        full = np.zeros((rotor.n_dof, phi.shape[1]), dtype=complex)
        full[idx] = phi
        lams.append(lam)
        phis.append(full)
    ell = typical_length(rotor)
    return modes_from_eigen(np.concatenate(lams), np.hstack(phis), speed, n_modes, ell)


def planes_decoupled(rotor: Rotor) -> bool:
    """True if M, C and K have no v-plane/w-plane coupling (isotropic supports, no G at Ω = 0)."""
    vp = np.flatnonzero(np.arange(rotor.n_dof) % 2 == 0)  # v, θz are even DOFs
    wp = np.flatnonzero(np.arange(rotor.n_dof) % 2 == 1)
    for A in (rotor.M, rotor.C, rotor.K):
        A = sp.csc_matrix(A)
        scale = abs(A).max()
        if scale > 0 and abs(A[vp][:, wp]).max() > 1e-12 * scale:
            return False
    return True


@dataclass(frozen=True)
class CriticalSpeed:
    order: int  # 1 = lowest in the searched range
    rpm: float
    hz: float
    whirl: str
    damping_ratio: float = 0.0  # of the mode at its critical speed
    undamped_rpm: float = 0.0  # root of the undamped synchronous problem (the bracket seed)
    shape: np.ndarray | None = None  # mode shape at the critical speed (complex, n_dof)


def synchronous_speeds(rotor: Rotor, max_speed: float) -> tuple[np.ndarray, np.ndarray]:
    """Undamped 1× crossings up to ``max_speed`` [rad/s]: K φ = Ω² (M − iG) φ, all at once.

    With λ = iΩ and C = 0 the quadratic problem becomes K φ = Ω²(M − iG)φ, a Hermitian pencil
    (G is skew) whose positive eigenvalues are exactly the speeds where a branch meets the 1×
    line. Solved as (M − iG) φ = μ K φ, μ = 1/Ω², when K is positive definite.
    """
    B = (rotor.M - 1j * rotor.G).toarray()
    K = rotor.K.toarray()
    try:
        mu, phi = la.eigh(B, K, subset_by_value=(1.0 / max_speed**2, np.inf), driver="gvx")
        speeds = 1.0 / np.sqrt(mu)
    except la.LinAlgError:  # K singular (free rotor): general solver, keep the finite roots
        w2, phi = la.eig(K, B)
        ok = np.isfinite(w2) & (np.abs(w2.imag) <= 1e-8 * np.abs(w2)) & (w2.real > 0)
        speeds, phi = np.sqrt(w2[ok].real), phi[:, ok]
        ok = speeds <= max_speed
        speeds, phi = speeds[ok], phi[:, ok]
    order = np.argsort(speeds)
    return speeds[order], phi[:, order]


def critical_speeds(
    rotor_or_model: Rotor | RotorModel,
    speed_range_rpm: tuple[float, float] = (0.0, 10000.0),
    n: int = 3,
    damped: bool = True,
) -> list[CriticalSpeed]:
    """The first ``n`` forward critical speeds in ``speed_range_rpm`` (fewer if fewer exist).

    Each is a root of ω_k(Ω) − Ω found by ``brentq``, ω_k the damped frequency of the forward
    branch k tracked by mode-shape correlation. The undamped synchronous problem
    (:func:`synchronous_speeds`) seeds and brackets each root; ``damped=False`` returns its
    roots directly. Backward crossings of the 1× line are left out ("mixed" ones are kept,
    labelled so).
    """
    rotor = as_rotor(rotor_or_model)
    lo, hi = (s * TWO_PI / 60 for s in speed_range_rpm)
    seeds, phis = synchronous_speeds(rotor, hi * 1.05)
    pencil = eigen.Pencil(rotor.M, rotor.C, rotor.G, rotor.K) if damped else None
    out: list[CriticalSpeed] = []
    ell = typical_length(rotor)
    for s, phi in zip(seeds, phis.T, strict=True):
        whirl = whirl_of(phi, ell)
        if whirl == "backward" or s < lo * 0.95:
            continue
        if damped:
            speed, lam, shape = eigen.damped_crossing(pencil, s, phi)
        else:
            speed, lam, shape = s, 1j * s, phi
        if not lo <= speed <= hi:
            continue
        shape = normalise(shape)
        hz = float(speed) / TWO_PI
        zeta = float(-lam.real / abs(lam))
        label = whirl_of(shape, ell)
        out.append(
            CriticalSpeed(len(out) + 1, 60 * hz, hz, label, zeta, float(60 * s / TWO_PI), shape)
        )
        if len(out) == n:
            break
    return out


# --- Campbell diagram ---------------------------------------------------------------------------


@dataclass(frozen=True)
class CampbellResult:
    speeds: np.ndarray  # spin speeds [rad/s]
    hz: np.ndarray  # (n_speeds, n_branches) damped natural frequencies [Hz]
    damping_ratio: np.ndarray  # (n_speeds, n_branches)
    whirl: np.ndarray  # (n_speeds, n_branches) whirl of each point
    branch_whirl: tuple[str, ...]  # one label per branch (its points at Ω > 0 decide)
    shapes: np.ndarray  # (n_speeds, n_branches, n_dof) complex mode shapes

    @property
    def rpm(self) -> np.ndarray:
        return self.speeds * 60 / TWO_PI


def campbell(
    rotor_or_model: Rotor | RotorModel,
    speeds: Sequence[float],
    n_modes: int = 8,
    method: str = "auto",
) -> CampbellResult:
    """Natural frequencies over ``speeds`` [rad/s], tracked as branches by mode shape.

    Branch b at each speed is the mode that best correlates (MAC) with branch b at the previous
    speed, chosen jointly for all branches (an assignment problem), so branches may cross —
    forward and backward whirl shapes are orthogonal — instead of being re-sorted by frequency.
    A few spare modes are computed so a branch that is overtaken is still found.
    """
    from scipy.optimize import linear_sum_assignment

    rotor = as_rotor(rotor_or_model)
    speeds = np.asarray(speeds, dtype=float)
    rows: list[list[Mode]] = []
    for speed in speeds:
        modes = natural_frequencies(rotor, float(speed), n_modes + 4, method)
        if not rows:
            rows.append(modes[:n_modes])
            continue
        prev = rows[-1]
        cost = np.array(
            [[1 - eigen.mac(p.shape, m.shape) + 0.1 * min(1.0, abs(m.hz - p.hz) / max(p.hz, 1e-9))
              for m in modes] for p in prev]
        )  # fmt: skip
        _, cols = linear_sum_assignment(cost)
        rows.append([modes[j] for j in cols])
    hz = np.array([[m.hz for m in r] for r in rows])
    zeta = np.array([[m.damping_ratio for m in r] for r in rows])
    whirl = np.array([[m.whirl for m in r] for r in rows], dtype=object)
    shapes = np.array([[m.shape for m in r] for r in rows])
    return CampbellResult(speeds, hz, zeta, whirl, branch_labels(whirl, speeds), shapes)


def branch_labels(whirl: np.ndarray, speeds: np.ndarray) -> tuple[str, ...]:
    spinning = whirl[speeds > 0] if np.any(speeds > 0) else whirl
    out = []
    for column in spinning.T:
        labels, counts = np.unique(column, return_counts=True)
        out.append(str(labels[np.argmax(counts)]))
    return tuple(out)
