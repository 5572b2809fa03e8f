"""Modal analysis of the linear rotor: damped natural frequencies, log decrements, whirl, Campbell,
critical speeds.

The rotor at spin speed Ω is ``M q'' + (C(Ω) + Ω G) q' + K(Ω) q = 0`` — K(Ω), C(Ω) include the
bearings and seals tabulated over speed (:meth:`SecondOrderSystem.stiffness`, ``.damping``) and,
on request, each nonlinear element (SFD, cubic support) linearised about a static state
(:mod:`rotordesign.linearise`). With q = Re(φ e^{λt}) this is the quadratic eigenproblem
``(λ² M + λ D + K) φ = 0``, D = C + ΩG, solved in first-order form ``A x = λ B x`` with
x = [φ; λφ], A = [[0, I], [−K, −D]], B = [[I, 0], [0, M]] (:mod:`.eigen`). For each eigenvalue
λ = −ζω_n + iω_d with ω_d > 0:

* the damped natural frequency ω_d / 2π = Im λ / 2π [Hz],
* the damping ratio ζ = −Re λ / |λ|,
* the logarithmic decrement δ = −2π Re λ / Im λ = 2πζ / √(1 − ζ²), the log of the ratio of
  successive peaks of the free decay; δ < 0 is an unstable mode.

Whirl (forward / backward / mixed) by the rule of :mod:`.whirl`, for circular, elliptical and
mixed modes alike.

Cost (benchmarks/bench_modal.py, bench_scaling.py): the first Campbell speed is one ARPACK
solve (Ω = 0 included: the whole problem, about as fast as at any speed), every later one a
Newton refinement of each branch from the last speed (:mod:`.tracking`, one banded LU a step,
one bending plane of an isotropic rotor); critical speeds seeded by an ARPACK solve of the
undamped synchronous problem above 64 DOFs. Both grow about linearly with the DOFs.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.linalg as la
import scipy.sparse as sp

from rotordesign.analyses import eigen
from rotordesign.analyses.tracking import Tracker
from rotordesign.analyses.whirl import (
    MIXED_FRACTION,
    node_whirl,
    normalise,
    split_whirl,
    unbalance_excited,
    whirl_of,
)
from rotordesign.model.assembly import Rotor, assemble, rotor_system
from rotordesign.model.config import RotorModel
from rotordesign.system import SecondOrderSystem

__all__ = ["MIXED_FRACTION", "node_whirl", "normalise", "split_whirl", "whirl_of"]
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

    @property
    def log_dec(self) -> float:
        """Logarithmic decrement δ = −2π Re λ / Im λ (< 0: unstable)."""
        return log_dec(self.eigenvalue)

    @property
    def undamped_hz(self) -> float:
        """|λ| / 2π [Hz], the undamped natural frequency ω_n of this mode."""
        return float(abs(self.eigenvalue) / TWO_PI)


UNDAMPED = 1e-9  # |log dec| below this is no damping at all (round-off of an undamped rotor's)


def unstable_modes(rotor, system, speeds_rpm) -> tuple[list[dict], list[dict]]:
    """(unstable, undamped) modes of the linear rotor ``system`` at ``speeds_rpm``: those with
    a log decrement below −:data:`UNDAMPED` (self-excited: no steady unbalance response), and
    those within ±UNDAMPED of 0 (no damping at all: bearings without damping and no structural
    damping; round-off gives them δ ≈ ±1e-13, which read as "unstable"). Each a dict of rpm,
    hz, log_dec, whirl."""
    unstable, undamped = [], []
    for rpm in sorted(set(map(float, speeds_rpm))):
        for m in natural_frequencies(rotor, rpm * TWO_PI / 60, n_modes=8, system=system):
            row = {"rpm": rpm, "hz": m.hz, "log_dec": m.log_dec, "whirl": m.whirl}
            if m.log_dec < -UNDAMPED:
                unstable.append(row)
            elif abs(m.log_dec) <= UNDAMPED:
                undamped.append(row)
    return unstable, undamped


def undamped_text(undamped: list[dict]) -> str:
    """One line on the undamped modes of :func:`unstable_modes`."""
    hz = [m["hz"] for m in undamped]
    most = max({m["rpm"] for m in undamped}, key=lambda r: sum(m["rpm"] == r for m in undamped))
    n = sum(m["rpm"] == most for m in undamped)
    return (f"the linear rotor has undamped modes ({n} of the 8 lowest at {most:g} rpm, "
            f"{min(hz):.4g}–{max(hz):.4g} Hz at the speeds checked; log dec 0 to round-off: "
            "marginally stable, not unstable): at their critical speeds its unbalance response "
            "has no bound")  # fmt: skip


def log_dec(lam: complex) -> float:
    """Logarithmic decrement of eigenvalue λ (Im λ > 0)."""
    return float(-TWO_PI * lam.real / lam.imag)


def as_rotor(rotor_or_model: Rotor | RotorModel) -> Rotor:
    return assemble(rotor_or_model) if isinstance(rotor_or_model, RotorModel) else rotor_or_model


def modal_system(
    rotor_or_model: Rotor | RotorModel,
    linearise: bool = False,
    static_state: np.ndarray | None = None,
) -> SecondOrderSystem:
    """The linear system modal analysis solves: the rotor's linear part (shaft, masses, bearings
    and seals, structural damping); with ``linearise`` also each nonlinear element (SFD, cubic
    support) linearised about ``static_state`` (default: the static equilibrium of the rotor at
    rest under its constant loads, :func:`rotordesign.statics.static_equilibrium` — the centred
    state q = 0 of a weightless rotor)."""
    rotor = as_rotor(rotor_or_model)
    if not linearise:
        return rotor_system(rotor.model, rotor, nonlinear=False)
    from rotordesign.linearise import linearised
    from rotordesign.statics import static_equilibrium

    system = rotor_system(rotor.model, rotor)
    if static_state is None:
        static_state = static_equilibrium(system)
    return linearised(system, static_state)


def nonlinear_note(rotor, linearise: bool) -> dict[str, str]:
    """Each nonlinear element (SFD, cubic support) → "left out" | "linearised": what a linear
    analysis did with it (empty for a linear rotor)."""
    from rotordesign.model.assembly import nonlinear_elements

    how = "linearised" if linearise else "left out"
    return {e.name: how for e in nonlinear_elements(rotor)}


def nonlinear_text(note: dict[str, str], long: bool = False) -> str:
    """``{"s1.sfd": "left out"}`` → "s1.sfd left out" (``long``: also how to change it)."""
    by_how: dict[str, list[str]] = {}
    for name, how in note.items():
        by_how.setdefault(how, []).append(name)
    text = "; ".join(f"{', '.join(names)} {how}" for how, names in by_how.items())
    if long and "left out" in by_how:
        text += " (linear rotor without them; `linearise: true` includes them)"
    elif long:
        text += " about the static equilibrium"
    return text


def _system(rotor: Rotor, system: SecondOrderSystem | None) -> SecondOrderSystem:
    return modal_system(rotor) if system is None else system


def typical_length(rotor: Rotor) -> float:
    return float(np.mean(np.diff(rotor.nodes)))


def modes_from_eigen(
    lam: np.ndarray,
    phi: np.ndarray,
    speed: float,
    n_modes: int,
    ell: float,
    rigid: np.ndarray | None = None,
) -> list[Mode]:
    """Positive-frequency eigenpairs -> Modes, lowest first, degenerate pairs split by whirl.
    ``rigid``: mask of the rigid-body pairs, left out (default |λ| ≤ ``eigen.RIGID``)."""
    if rigid is None:
        rigid = abs(lam) <= eigen.RIGID
    keep = (lam.imag > 1e-9 * max(np.abs(lam).max(initial=0.0), 1.0)) & ~rigid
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
    return [_mode(lam[k], phi[:, k], speed, ell) for k in range(min(n_modes, len(lam)))]


def _mode(lam: complex, phi: np.ndarray, speed: float, ell: float) -> Mode:
    shape = normalise(phi)
    hz = float(lam.imag / TWO_PI)
    zeta = float(-lam.real / abs(lam))
    return Mode(hz, 60 * hz, whirl_of(shape, ell), zeta, shape, complex(lam), speed)


# --- public API ---------------------------------------------------------------------------------


def natural_frequencies(
    rotor_or_model: Rotor | RotorModel,
    speed: float,
    n_modes: int = 12,
    method: str = "auto",
    constrained: Sequence[int] = (),
    system: SecondOrderSystem | None = None,
) -> list[Mode]:
    """The lowest ``n_modes`` modes at spin speed ``speed`` [rad/s], lowest frequency first.

    ``method``: "dense" (LAPACK on the 2n first-order form), "sparse" (ARPACK shift-invert about
    λ = 0; about a small positive shift, the flexible modes then refined, where K is singular:
    :func:`eigen.sparse_modes`) or "auto" (sparse for large rotors). ``constrained``: global
    DOF indices held at zero (e.g. pinned ends in tests); the returned shapes are zero there.
    Rigid-body (zero-frequency) modes are left out: those of a K singular only to rounding too
    (a rotor held at one bearing; :func:`eigen.rigid_modes`, counted by
    :func:`rigid_body_count`).
    ``system``: the linear system to solve (default :func:`modal_system` of the rotor; pass
    ``modal_system(rotor, linearise=True)`` to include the SFDs linearised).
    """
    rotor = as_rotor(rotor_or_model)
    system = _system(rotor, system)
    M, D, K = system.M, system.damping(speed), system.stiffness(speed)
    free = np.setdiff1d(np.arange(rotor.n_dof), np.asarray(constrained, dtype=int))
    groups = [free]
    dense_halves = method != "sparse" and len(free) // 2 <= eigen.DENSE_LIMIT
    if speed == 0.0 and (dense_halves or _singular(K, free)) and planes_decoupled(M, D, K):
        # the v- and w-planes apart at rest where the dense solver runs on them (a free rotor's
        # rigid-body modes, a defective λ = 0, are then split per plane, not smeared as one
        # eightfold root). Not for ARPACK on a supported rotor: its n_modes/2 + 3 pairs per
        # plane ended inside the cluster of overdamped real eigenvalues that stiffness-
        # proportional damping puts at λ ≈ −1/β (11 543 operator applications on the paper
        # rotor, 69 s at 340 DOFs), while the doubled eigenvalues of the whole problem at rest
        # converge as at any speed (100 applications); the degenerate pairs are split into
        # forward/backward whirl afterwards
        groups = [free[free % 4 % 2 == 0], free[free % 4 % 2 == 1]]
    lams, phis, rigid = [], [], []
    for idx in groups:
        M_, D_, K_ = (sp.csc_matrix(A)[idx][:, idx] for A in (M, D, K))
        if method == "sparse" or (method == "auto" and len(idx) > eigen.DENSE_LIMIT):
            pairs = n_modes + 2 if len(groups) == 1 else n_modes // 2 + 3
            info: dict = {}
            lam, phi = eigen.sparse_modes(M_, D_, K_, n_pairs=pairs, info=info)
            singular = info["singular"]
        else:
            lam, phi = eigen.dense_modes(M_, D_, K_)
            singular = _singular(K_)
            if singular:  # rigid-body modes: the flexible ones refined, as ARPACK's are
                lam, phi = eigen.refine_modes(M_, D_, K_, lam, phi,
                                              eigen.rigid_modes(lam, phi, M_, K_))  # fmt: skip
        full = np.zeros((rotor.n_dof, phi.shape[1]), dtype=complex)
        full[idx] = phi
        lams.append(lam)
        phis.append(full)
        # a held rotor (K regular) has no rigid-body mode: the |λ| ≤ RIGID test as before
        rigid.append(eigen.rigid_modes(lam, phi, M_, K_) if singular
                     else np.abs(lam) <= eigen.RIGID)  # fmt: skip
    ell = typical_length(rotor)
    lam, phi = np.concatenate(lams), np.hstack(phis)
    return modes_from_eigen(lam, phi, speed, n_modes, ell, np.concatenate(rigid))


def _singular(K, free: np.ndarray | None = None) -> bool:
    """Whether K (on the free DOFs) is singular, exactly or to working precision
    (:func:`eigen.numerically_singular`): a free rotor, or one held at one bearing only."""
    import scipy.sparse.linalg as spla

    K = sp.csc_matrix(K)
    if free is not None:
        K = K[free][:, free]
    try:
        return eigen.numerically_singular(spla.splu(K.tocsc()))
    except RuntimeError:
        return True


def rigid_body_count(rotor_or_system: Rotor | SecondOrderSystem, speed: float = 0.0) -> int:
    """How many rigid-body motions the linear supports leave free (K's nullity to working
    precision): 0 for a held rotor, 1 per bending plane for a rotor held at one bearing only,
    2 per plane for a free-free one. They are the λ ≈ 0 modes that :func:`natural_frequencies`
    leaves out. Counted as K's LU pivots at most n ε times the largest
    (:func:`eigen.numerically_singular`), or, for an exactly singular K (no LU), as its
    symmetric part's eigenvalues of at most n ε ‖K‖."""
    import scipy.sparse.linalg as spla

    system = (
        modal_system(rotor_or_system) if isinstance(rotor_or_system, Rotor) else rotor_or_system
    )
    K = sp.csc_matrix(system.stiffness(speed))
    n, eps = K.shape[0], np.finfo(float).eps
    try:
        return eigen.small_pivots(spla.splu(K))
    except RuntimeError:  # exactly singular
        w = la.eigvalsh(0.5 * (K + K.T).toarray())
        return int(np.count_nonzero(np.abs(w) <= n * eps * np.abs(w).max()))


def planes_decoupled(M, C, K) -> bool:
    """True if M, C and K have no v-plane/w-plane coupling (isotropic supports, no G at Ω = 0)."""
    n = M.shape[0]
    vp = np.flatnonzero(np.arange(n) % 2 == 0)  # v, θz are even DOFs
    wp = np.flatnonzero(np.arange(n) % 2 == 1)
    for A in (M, C, K):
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

    @property
    def log_dec(self) -> float:
        """Logarithmic decrement of the mode at its critical speed, 2πζ / √(1 − ζ²)."""
        return float(TWO_PI * self.damping_ratio / np.sqrt(1 - self.damping_ratio**2))


def _synchronous(M, G, K, max_speed: float) -> tuple[np.ndarray, np.ndarray]:
    """Roots of K φ = Ω² (M − iG) φ up to ``max_speed``, sorted, with their shapes: ARPACK
    above ``eigen.DENSE_LIMIT`` DOFs (cost ∝ n; falls back to the dense solve if it fails or K
    is singular), LAPACK's dense Hermitian solver below."""
    if M.shape[0] > eigen.DENSE_LIMIT:
        got = _synchronous_sparse(M, G, K, max_speed)
        if got is not None:
            return got
    singular = _singular(K)  # Cholesky of a K singular to rounding may pass: its μ are noise
    B, Md = (M - 1j * G).toarray(), M.toarray()
    K = K.toarray()
    try:
        if singular:
            raise la.LinAlgError("K singular")
        mu, phi = la.eigh(B, K, subset_by_value=(1.0 / max_speed**2, np.inf), driver="gvx")
        speeds = 1.0 / np.sqrt(mu)
    except la.LinAlgError:  # K singular (free rotor): general solver, keep the finite roots
        w2, phi = la.eig(K, B)
        ok = np.isfinite(w2) & (np.abs(w2.imag) <= 1e-8 * np.abs(w2)) & (w2.real > 0)
        # a rigid-body root (Ω ≈ 0, φ a rigid motion) is no critical speed
        ok[ok] = ~eigen.rigid_modes(np.sqrt(w2[ok].real), phi[:, ok], Md, K)
        speeds, phi = np.sqrt(w2[ok].real), phi[:, ok]
        ok = speeds <= max_speed
        speeds, phi = speeds[ok], phi[:, ok]
    order = np.argsort(speeds)
    return speeds[order], phi[:, order]


def synchronous_speeds(
    rotor_or_system: Rotor | SecondOrderSystem, max_speed: float
) -> tuple[np.ndarray, np.ndarray]:
    """Undamped 1× crossings up to ``max_speed`` [rad/s]: K φ = Ω² (M − iG) φ, all at once.

    With λ = iΩ and C = 0 the quadratic problem becomes K φ = Ω²(M − iG)φ, a Hermitian pencil
    (G is skew) whose positive eigenvalues are exactly the speeds where a branch meets the 1×
    line. Solved as (M − iG) φ = μ K φ, μ = 1/Ω², when K is positive definite. Cross-coupled
    bearing stiffness (k_vw ≠ k_wv) is circulatory, not conservative: this undamped problem
    takes the symmetric part of K (the damped crossings of :func:`critical_speeds` the whole).
    With stiffness tabulated over speed each root is a fixed point Ω = root(K(Ω)), iterated
    from the roots at K(0) and followed by mode-shape correlation.
    """
    system = (
        modal_system(rotor_or_system) if isinstance(rotor_or_system, Rotor) else rotor_or_system
    )
    M, G = sp.csc_matrix(system.M), sp.csc_matrix(system.G)

    def stiffness(speed: float):
        K = sp.csc_matrix(system.stiffness(speed))
        return K if abs(K - K.T).max() == 0 else 0.5 * (K + K.T)

    speeds, phis = _synchronous(M, G, stiffness(0.0), max_speed)
    if not system.speed_dependent:
        return speeds, phis
    out_s, out_phi = [], []
    for s, phi in zip(speeds, phis.T, strict=True):
        for _ in range(50):
            cand_s, cand_phi = _synchronous(M, G, stiffness(s), 2.0 * max_speed)
            if cand_s.size == 0:
                break
            j = int(np.argmax([eigen.mac(p, phi) for p in cand_phi.T]))
            step, s, phi = cand_s[j] - s, cand_s[j], cand_phi[:, j]
            if abs(step) <= 1e-10 * s:
                break
        if s <= max_speed and not any(abs(s - t) <= 1e-8 * s for t in out_s):
            out_s.append(s)
            out_phi.append(phi)
    if not out_s:
        return np.zeros(0), np.zeros((M.shape[0], 0), dtype=complex)
    order = np.argsort(out_s)
    return np.array(out_s)[order], np.array(out_phi).T[:, order]


def _positive_definite(K) -> bool:
    """Whether the symmetric K is positive definite: the pivots of its LU without row swaps (the
    D of K = L D Lᵀ) all positive (Sylvester's law of inertia). K of a bearing table extrapolated
    below its first speed can be indefinite; ARPACK's generalised mode then never ends."""
    import scipy.sparse.linalg as spla

    try:
        lu = spla.splu(sp.csc_matrix(K), permc_spec="NATURAL", diag_pivot_thresh=0.0,
                       options={"SymmetricMode": True})  # fmt: skip
    except RuntimeError:  # a zero pivot
        return False
    return bool(np.all(lu.perm_r == np.arange(K.shape[0])) and np.all(lu.U.diagonal() > 0))


def _synchronous_sparse(M, G, K, max_speed: float):
    """:func:`_synchronous` by ARPACK: (M − iG) φ = μ K φ (Hermitian, K positive definite) for
    the largest μ = 1/Ω², the number asked for doubled until the smallest found is below
    1/max_speed²; None if K is singular or ARPACK fails."""
    import scipy.sparse.linalg as spla

    n = M.shape[0]
    try:
        lu = spla.splu(sp.csc_matrix(K), permc_spec="NATURAL")
    except RuntimeError:  # singular K (a free rotor)
        return None
    if eigen.numerically_singular(lu):  # singular to rounding (held at one bearing)
        return None
    if not _positive_definite(K):  # ARPACK's K-inner product needs it (else: no end, seen)
        return None

    def solve(x):  # the real LU of K on a complex vector
        x = np.asarray(x).ravel()
        return lu.solve(np.ascontiguousarray(x.real)) + 1j * lu.solve(np.ascontiguousarray(x.imag))

    Kinv = spla.LinearOperator((n, n), matvec=solve, dtype=complex)
    B = sp.csc_matrix(M - 1j * G)
    v0 = eigen.start_vector(n).astype(complex)
    k = 8
    while k < n - 1:
        try:
            mu, phi = spla.eigsh(B, min(k, n - 2), M=sp.csc_matrix(K), Minv=Kinv, which="LA",
                                 v0=v0)  # fmt: skip
        except spla.ArpackError:
            return None
        if mu.min() < 1.0 / max_speed**2 or k >= n // 2:
            ok = mu >= 1.0 / max_speed**2
            speeds, phi = 1.0 / np.sqrt(mu[ok]), phi[:, ok]
            order = np.argsort(speeds)
            return speeds[order], phi[:, order]
        k *= 2
    return None


@dataclass(frozen=True)
class NotFound:
    """A forward critical speed of the undamped problem whose damped crossing was not found."""

    undamped_rpm: float  # the undamped synchronous crossing (the search's seed)
    reason: str


def _modes_at_seed(rotor, system, seed: float) -> list:
    """The damped modes at a lost seed's speed [rad/s] (none if they cannot be computed): what
    :func:`_not_found` explains the loss with and :func:`_from_damped_modes` follows instead."""
    try:
        return natural_frequencies(rotor, seed, n_modes=12, system=system)
    except (RuntimeError, np.linalg.LinAlgError):
        return []


def _not_found(modes, seed: float, phi: np.ndarray, err: str) -> NotFound:
    """Why the damped crossing seeded at ``seed`` [rad/s] was lost, in the user's terms: the
    damped mode (of ``modes``, at the seed speed) closest in shape to the undamped one there
    (its frequency and ζ)."""
    why = err.split(": ", 1)[-1]  # "critical speed near X rpm: <why>"
    best = max(modes, key=lambda m: eigen.mac(m.shape, phi), default=None) if modes else None
    if best is not None and best.damping_ratio >= 0.5:
        why += (f"; the damped mode most like it is at {best.rpm:.0f} rpm with ζ = "
                f"{best.damping_ratio:.2f} (heavily damped, mode-shape correlation "
                f"{eigen.mac(best.shape, phi):.2f})")  # fmt: skip
    elif best is not None:
        why += (f"; the damping changes the mode: the closest damped mode is {best.whirl} at "
                f"{best.rpm:.0f} rpm, ζ = {best.damping_ratio:.3f} (mode-shape correlation "
                f"{eigen.mac(best.shape, phi):.2f})")  # fmt: skip
    return NotFound(60 * seed / TWO_PI, why)


def _from_damped_modes(modes, pencil, seed: float, found, bounds, ell):
    """A damped crossing for a lost undamped seed [rad/s]: the damped mode an unbalance drives at
    the seed speed (of ``modes``) nearest in frequency, followed (from its own damped shape) to
    where its frequency meets the spin speed; None if none crosses in ``bounds`` apart from
    ``found``."""
    near = sorted(
        (m for m in modes if unbalance_excited(m.shape, ell)),
        key=lambda m: abs(m.hz * TWO_PI - seed),
    )
    for m in near:
        try:
            speed, lam, shape = eigen.damped_crossing(pencil, m.hz * TWO_PI, m.shape)
        except RuntimeError:
            continue
        known = any(abs(60 * speed / TWO_PI - c.rpm) <= 5e-3 * c.rpm for c in found)
        if bounds[0] <= speed <= bounds[1] and not known and unbalance_excited(shape, ell):
            return speed, lam, shape
    return None


def critical_speeds(
    rotor_or_model: Rotor | RotorModel,
    speed_range_rpm: tuple[float, float] = (0.0, 10000.0),
    n: int = 3,
    damped: bool = True,
    system: SecondOrderSystem | None = None,
    not_found: list[NotFound] | None = None,
) -> list[CriticalSpeed]:
    """The first ``n`` critical speeds in ``speed_range_rpm`` (fewer if fewer exist): the 1×
    crossings an unbalance drives.

    Each is a root of ω_k(Ω) − Ω found by ``brentq``, ω_k the damped frequency of branch k
    tracked by mode-shape correlation. The undamped synchronous problem
    (:func:`synchronous_speeds`) seeds and brackets each root; ``damped=False`` returns its
    roots directly. Crossings of circular backward modes are left out; forward and mixed ones
    are kept, and so are backward ones with elliptical orbits (:func:`whirl.unbalance_excited`:
    the split criticals of anisotropic bearings), each labelled by its whirl. ``system`` as for
    :func:`natural_frequencies`.

    A damped crossing that cannot be followed from its undamped seed (the damping changes the
    mode's shape on the way, as a strongly damped, anisotropic linearised SFD may) raises
    RuntimeError; with a ``not_found`` list it is recorded there (:class:`NotFound`, with the
    reason and the state of the mode at the seed speed), the damped mode an unbalance drives
    nearest in frequency at the seed speed is followed from its own shape to its crossing
    instead (listed if it crosses in range, its ``undamped_rpm`` the lost seed), and the
    search goes on.
    """
    rotor = as_rotor(rotor_or_model)
    system = _system(rotor, system)
    lo, hi = (s * TWO_PI / 60 for s in speed_range_rpm)
    seeds, phis = synchronous_speeds(system, hi * 1.05)
    pencil = None
    if damped:
        pencil = eigen.Pencil(system.M, system.C, system.G, system.K, system.speed_dependent)
    out: list[CriticalSpeed] = []
    ell = typical_length(rotor)
    for s, phi in zip(seeds, phis.T, strict=True):
        if not unbalance_excited(phi, ell) or s < lo * 0.95:
            continue
        if damped:
            try:
                speed, lam, shape = eigen.damped_crossing(pencil, s, phi)
            except RuntimeError as err:
                if not_found is None:
                    raise
                modes = _modes_at_seed(rotor, system, float(s))
                lost = _not_found(modes, float(s), phi, str(err))
                got = _from_damped_modes(modes, pencil, float(s), out, (lo, hi), ell)
                if got is None:
                    not_found.append(lost)
                    continue
                speed, lam, shape = got
                crossing = f"{60 * speed / TWO_PI:.0f} rpm"
                why = (
                    f"{lost.reason}; the damped mode an unbalance drives nearest in "
                    f"frequency crosses the 1× line at {crossing} (listed)"
                )
                not_found.append(NotFound(lost.undamped_rpm, why))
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
    if damped and len(out) < n:
        out += _damped_only(rotor, system, pencil, out, (lo, hi), ell, 2 * len(seeds) + 8)
    out.sort(key=lambda c: c.rpm)  # a crossing found from a damped mode may come out of order
    return [dataclasses.replace(c, order=i) for i, c in enumerate(out[:n], 1)]


def _damped_only(rotor, system, pencil, found, bounds, ell, n_modes: int) -> list[CriticalSpeed]:
    """Crossings of damped modes that have no undamped seed: modes that exist only through
    damping (ROSS's compressor: a seal-damped forward mode, 323.6 Hz and δ 0.96 at its
    critical speed 19413.9 rpm, which the undamped synchronous problem has no root for). The
    modes an unbalance drives at the range's middle and top speeds whose frequency lies in the
    range are followed from their own shapes to where they meet the 1× line; a crossing already
    found (within 0.5 %) is skipped. Their ``undamped_rpm`` is nan (no seed)."""
    lo, hi = bounds
    out: list[CriticalSpeed] = []
    for speed in sorted({0.5 * (lo + hi), hi}):
        if speed <= 0:
            continue
        for m in natural_frequencies(rotor, speed, n_modes=n_modes, system=system):
            w = m.hz * TWO_PI
            if not lo <= w <= hi or not unbalance_excited(m.shape, ell):
                continue
            if any(eigen.mac(m.shape, c.shape) > 0.9 for c in [*found, *out]):
                continue  # a known crossing's branch (the same shape): not followed again
            try:
                crossing, lam, shape = eigen.damped_crossing(pencil, w, m.shape)
            except RuntimeError:
                continue
            rpm = 60 * crossing / TWO_PI
            if not lo <= crossing <= hi or not unbalance_excited(shape, ell):
                continue
            if any(abs(rpm - c.rpm) <= 5e-3 * c.rpm for c in [*found, *out]):
                continue
            shape = normalise(shape)
            zeta = float(-lam.real / abs(lam))
            out.append(CriticalSpeed(0, rpm, rpm / 60, whirl_of(shape, ell), zeta, float("nan"),
                                     shape))  # fmt: skip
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

    @property
    def log_dec(self) -> np.ndarray:
        """(n_speeds, n_branches) logarithmic decrements 2πζ / √(1 − ζ²)."""
        zeta = self.damping_ratio
        return TWO_PI * zeta / np.sqrt(1 - zeta**2)


def campbell(
    rotor_or_model: Rotor | RotorModel,
    speeds: Sequence[float],
    n_modes: int = 8,
    method: str = "auto",
    system: SecondOrderSystem | None = None,
) -> CampbellResult:
    """Natural frequencies over ``speeds`` [rad/s], tracked as branches by mode shape.

    Branch b at each speed is the mode that best correlates (MAC) with branch b at the previous
    speed, chosen jointly for all branches (an assignment problem), so branches may cross —
    forward and backward whirl shapes are orthogonal — instead of being re-sorted by frequency.
    A few spare modes are computed so a branch that is overtaken is still found. A mode that
    *emerges* (no counterpart among all modes computed at the previous speed: an overdamped pair
    that turns oscillatory, as heavily damped seal and bearing modes do) below the highest
    branch starts a new branch there (NaN before; at most ``n_modes`` of them); a branch whose
    mode is gone (best match: MAC < 0.5 and a frequency jump of more than half) ends (NaN
    after). ``system`` as for :func:`natural_frequencies`. Above ``eigen.DENSE_LIMIT`` DOFs the
    branches are followed by Newton from speed to speed (:mod:`.tracking`), with a fresh solve
    wherever that is in doubt; not for speed-tabulated systems, where modes emerge (above).
    """
    from scipy.optimize import linear_sum_assignment

    rotor = as_rotor(rotor_or_model)
    system = _system(rotor, system)
    speeds = np.asarray(speeds, dtype=float)
    rows: list[list[Mode | None]] = []
    seen: list[Mode] | None = []  # every mode computed at the previous speed (None: tracked)
    tracker = None  # branches followed by Newton from speed to speed (analyses/tracking.py)
    # Speed tables (bearings, seals) are where overdamped pairs turn oscillatory along the
    # range: only a fresh solve at every speed sees a mode emerge, so no tracking there.
    # Nor where K is singular (rigid-body modes): a spinning rotor's rigid motion has a
    # nutation branch that emerges from 0 Hz at rest, which only a fresh solve sees.
    if (method != "dense" and rotor.n_dof > eigen.DENSE_LIMIT and not system.speed_dependent
            and not _singular(system.K)):  # fmt: skip
        pencil = eigen.Pencil(system.M, system.C, system.G, system.K, system.speed_dependent)
        tracker = Tracker(pencil, system)
    ell = typical_length(rotor)
    for speed in speeds:
        if tracker is not None and rows and all(p is not None for p in rows[-1]):
            tracked = tracker.step(float(speed), rows, lambda lam, x, w: _mode(lam, x, w, ell))
            if tracked is not None:
                rows.append(tracked)
                seen = None  # the spare modes were not computed: no emergence test next
                continue
        modes = natural_frequencies(rotor, float(speed), n_modes + 4, method, system=system)
        if not rows:
            rows.append(modes[:n_modes])
            seen = modes
            continue
        prev = rows[-1]
        active = [b for b, p in enumerate(prev) if p is not None]
        cost = np.array(
            [[1 - eigen.mac(prev[b].shape, m.shape)
              + 0.1 * min(1.0, abs(m.hz - prev[b].hz) / max(prev[b].hz, 1e-9))
              for m in modes] for b in active]
        )  # fmt: skip
        picked, cols = linear_sum_assignment(cost)
        row: list[Mode | None] = [None] * len(prev)
        for i, j in zip(picked, cols, strict=True):
            p, m = prev[active[i]], modes[j]
            if eigen.mac(p.shape, m.shape) < 0.5 and abs(m.hz - p.hz) > 0.5 * p.hz:
                continue  # its mode is gone (overdamped again): the branch ends, no jump
            row[active[i]] = m
        top = max((m.hz for m in row if m is not None), default=np.inf)
        for j in sorted(set(range(len(modes))) - set(cols), key=lambda j: modes[j].hz):
            m = modes[j]
            emerged = seen is not None and all(eigen.mac(m.shape, o.shape) < 0.5 for o in seen)
            if emerged and m.hz < top and len(row) < 2 * n_modes:
                row.append(m)
        for r in rows:  # the earlier speeds: nothing on the new branches
            r.extend([None] * (len(row) - len(r)))
        rows.append(row)
        seen = modes
    n_dof = rotor.n_dof
    nan_shape = np.full(n_dof, np.nan + 0j)

    def table(get, empty):
        return [[get(m) if m is not None else empty for m in r] for r in rows]

    hz = np.array(table(lambda m: m.hz, np.nan))
    zeta = np.array(table(lambda m: m.damping_ratio, np.nan))
    whirl = np.array(table(lambda m: m.whirl, ""), dtype=object)
    shapes = np.array(table(lambda m: m.shape, nan_shape))
    return CampbellResult(speeds, hz, zeta, whirl, branch_labels(whirl, speeds), shapes)


def branch_labels(whirl: np.ndarray, speeds: np.ndarray) -> tuple[str, ...]:
    """The most frequent whirl of each branch at Ω > 0 (speeds where it exists)."""
    spinning = whirl[speeds > 0] if np.any(speeds > 0) else whirl
    out = []
    for column in spinning.T:
        column = np.array([w for w in column if w], dtype=object)
        if not column.size:
            column = np.array(["mixed"], dtype=object)
        labels, counts = np.unique(column, return_counts=True)
        out.append(str(labels[np.argmax(counts)]))
    return tuple(out)
