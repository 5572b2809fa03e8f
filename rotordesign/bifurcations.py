"""Bifurcations of a branch of periodic solutions, classified from its Floquet multipliers.

Along a branch the number of Floquet multipliers outside the unit circle changes only where one
crosses the circle, and how it crosses says what the motion does there (Seydel, Practical
Bifurcation and Stability Analysis, ch. 7; Kuznetsov, Elements of Applied Bifurcation Theory,
ch. 4):

* a real multiplier through +1: a **fold** (the branch turns back in speed; a sweep jumps) or a
  **branch point** (another branch of periodic solutions crosses this one);
* a real multiplier through −1: a **period doubling**: an orbit of twice the period branches off
  (:mod:`rotordesign.hb.subharmonic` switches onto it and traces it);
* a complex pair e^{±iθ}: a **Neimark–Sacker** point: a torus (quasi-periodic motion) branches
  off, with a second frequency ω₂ = θ/T + mω, defined up to multiples m of the orbit's frequency
  ω = 2π/T; the m reported is that of the strongest line of the Floquet mode
  (:func:`~rotordesign.stability.floquet_mode`), i.e. what a spectrum of the motion shows.

Each is located on the branch, not put at a midpoint: folds and branch points where the
continuation finds them (t_λ = 0, det [J; tᵀ] = 0, both refined by regula falsi), period
doublings and Neimark–Sacker points by regula falsi along the branch on |μ_c| − 1
(:func:`~rotordesign.continuation.events.locate_between`), μ_c the crossing multiplier followed
from one end of the bracket to the other (the multiplier nearest the chord between its two end
values). Where the count of multipliers outside the circle goes from n₁ to n₂ > n₁ between two
points (or back), the m-th largest modulus, m = n₁ + 1 … n₂, crossed 1: each |μ|₍ₘ₎ is a
continuous function along the branch, so regula falsi on |μ|₍ₘ₎ − 1 needs no tracking of
multipliers that collide on the way (a complex pair meeting on the real axis and one real
multiplier leaving through −1 in one step is common at a period doubling); a complex pair
crossing takes two values of m, counted once.

A fold and a branch point at one point (a pitchfork: the bifurcating branch turns where it meets
the one it crosses, as a period-2 branch does at a period doubling of the period-1 one) are one
bifurcation, a branch point. A real multiplier through +1 beside a fold across which the count
does not change (nothing else between them) is that fold's: a truncated HB turns where its own
Jacobian is singular, and the Floquet multiplier of its orbits reaches +1 a little off the turn.

Knows the residual protocol and the Floquet functions only (works for any HB whose stability
model :mod:`rotordesign.stability` accepts, sub-harmonic ones included).
"""

from __future__ import annotations

import csv
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from rotordesign.continuation.arclength import Branch, Scaled, Settings
from rotordesign.continuation.branch_points import locate_point as locate_branch_point
from rotordesign.continuation.events import locate_between
from rotordesign.stability import PointStability, floquet_mode, multipliers_at, period
from rotordesign.units import RPM

FOLD, BRANCH_POINT, PERIOD_DOUBLING, NEIMARK_SACKER = (
    "fold",
    "branch point",
    "period doubling",
    "Neimark-Sacker",
)
KINDS = (FOLD, BRANCH_POINT, PERIOD_DOUBLING, NEIMARK_SACKER)
REAL = 1e-9  # |Im μ| / |μ| below which a multiplier counts as real (dgeev gives exact zeros)
REFINE_STEPS = 64  # least N (Richardson of 2N and 4N steps) where a bifurcation is located


@dataclass(frozen=True)
class Bifurcation:
    """One bifurcation on a branch (see the module docstring for the kinds)."""

    kind: str
    speed: float  # [rad/s]
    multiplier: complex  # the crossing multiplier there (Im ≥ 0); nan if not computed
    index: int  # on the branch: between points index − 1 and index (a fold: its own point)
    unstable: tuple[int, int]  # multipliers outside the circle before / after it (−1: unknown)
    state: np.ndarray = field(repr=False, default_factory=lambda: np.zeros(0))
    secondary_frequency: float = float("nan")  # ω₂ [rad/s], Neimark–Sacker only
    amplitudes: tuple[float, ...] = ()  # max orbit radius at each output location [m]
    # why it is not located exactly (a branch point whose search failed: where and why, and
    # what is reported instead); empty when it is
    note: str = ""
    # a fold that owns a Floquet crossing of +1 beside it (see the module docstring): the index
    # of the point after that crossing (it lies between points crossing − 1 and crossing); the
    # points between it and the fold carry the stability of the crossing's far side; −1: none
    crossing: int = -1

    @property
    def rotation(self) -> float:
        """arg μ / 2π ∈ [0, ½]: the second frequency's fraction of the orbit frequency (mod 1)."""
        return float(abs(np.angle(self.multiplier)) / (2 * np.pi))

    def describe(self, locations: Sequence[str] = ()) -> str:
        """One line for the progress output: kind, speed, amplitude, multiplier."""
        rpm, hz = self.speed * RPM, self.speed / (2 * np.pi)
        where = ""
        if self.amplitudes and locations:
            where = f", {locations[0]} {self.amplitudes[0] * 1e6:.2f} µm"
        mu = self.multiplier
        text = f"{self.kind} at {rpm:.1f} rpm ({hz:.2f} Hz){where}"
        if np.isfinite(mu):
            text += f", μ = {mu.real:+.4f}{'±' if mu.imag else '+'}{abs(mu.imag):.4f}i"
            text += f" (|μ| = {abs(mu):.5f})"
        if self.kind == NEIMARK_SACKER:
            text += (
                f", arg μ/2π = {self.rotation:.4f}, secondary frequency "
                f"{self.secondary_frequency / (2 * np.pi):.2f} Hz"
            )
        return text + (f" ({self.note})" if self.note else "")

    def as_dict(self, locations: Sequence[str] = ()) -> dict:
        """Plain JSON types, for case summaries."""
        mu = self.multiplier
        finite = bool(np.isfinite(mu))
        return {
            "kind": self.kind,
            "rpm": self.speed * RPM,
            "hz": self.speed / (2 * np.pi),
            "amplitude_m": dict(zip(locations, self.amplitudes, strict=False)),
            "multiplier": [mu.real, mu.imag] if finite else None,
            "multiplier_abs": abs(mu) if finite else None,
            "rotation": self.rotation if finite else None,
            "secondary_hz": (
                self.secondary_frequency / (2 * np.pi) if self.kind == NEIMARK_SACKER else None
            ),
            "unstable_before": self.unstable[0],
            "unstable_after": self.unstable[1],
            **({"note": self.note} if self.note else {}),
        }


UNSEEN_BY_HB = (
    "Floquet's real multiplier crosses +1 here, but the HB branch has no branch point (det "
    "[J; tᵀ] keeps its sign) and no turn next to it, so no crossing branch is traced: either the "
    "truncation of the orbit that Floquet linearises about (more harmonics move it; then the "
    "stability labels on one side are not converged) or two branch points the sign test cannot "
    "tell apart; check with more harmonics"
)


def kind_of(mu: complex) -> str:
    """The bifurcation of a multiplier on the unit circle: real +1 a fold (or branch point),
    real −1 a period doubling, complex a Neimark–Sacker point."""
    if _is_real(mu):
        return FOLD if mu.real > 0 else PERIOD_DOUBLING
    return NEIMARK_SACKER


def ranked(mu: np.ndarray, m: int) -> complex:
    """The multiplier of m-th largest modulus (m = 1 the largest; of a pair the Im ≥ 0 one)."""
    order = np.lexsort((-np.asarray(mu).imag, -np.abs(mu)))
    return complex(mu[order[m - 1]])


def _is_real(mu: complex) -> bool:
    return abs(mu.imag) <= REAL * max(abs(mu), 1e-300)


def find_bifurcations(
    hb,
    model,
    branch: Branch,
    floquet: dict[int, PointStability],
    x_scale,
    settings: Settings | None = None,
    amplitudes: Callable[[np.ndarray, float], tuple[float, ...]] | None = None,
    tol: float = 1e-6,
) -> tuple[Bifurcation, ...]:
    """Every bifurcation of ``branch`` (arclength order), from the Floquet results ``floquet``
    (point index → :class:`~rotordesign.stability.PointStability`) on the stability ``model``.

    ``hb`` is the residual problem the branch was traced on (points are corrected on it while a
    crossing is located), ``x_scale`` its scaling. Folds and branch points are reported even
    without Floquet results (their multiplier is then nan); period doublings and
    Neimark–Sacker points need them at the points on both sides. ``amplitudes(x, speed)`` gives
    the amplitudes at the output locations of a located point.
    """
    settings = settings or Settings()
    span = float(np.ptp(branch.lam)) or max(abs(float(branch.lam[0])), 1.0)
    S = Scaled(hb, x_scale, span, x_scale)
    y = lambda i: S.join(branch.x[i], branch.lam[i])  # noqa: E731
    idx = sorted(floquet)
    count = {i: floquet[i].n_unstable for i in idx}

    def sides(a: int, b: int) -> tuple[int, int]:
        before = [i for i in idx if i < a + 1]
        after = [i for i in idx if i > b - 1]
        return (count[before[-1]] if before else -1, count[after[0]] if after else -1)

    def steps_near(a: int, b: int) -> int:
        """4× the step count that made the labels certain next to the point (at least 64, the
        Richardson pair 128/256): the located point and its multiplier to ~1e-7, not only
        its side of the circle (16 steps left a fold's μ at 0.9996 on a Jeffcott SFD)."""
        near = [floquet[i].n_steps for i in (a, b) if i in floquet]
        n = max(near) if near else max((floquet[i].n_steps for i in idx), default=8)
        return max(4 * n, REFINE_STEPS)

    def critical(x, lam, n, target: complex) -> complex:
        if model is None or not idx:
            return complex(np.nan, np.nan)
        mu = multipliers_at(model, x, lam, n)
        return complex(mu[int(np.argmin(np.abs(mu - target)))])

    found: list[Bifurcation] = []

    def add(kind, yy, mu, index, unstable, note=""):
        x, lam = S.split(yy)
        omega2 = float("nan")
        if kind == NEIMARK_SACKER:
            omega2 = secondary_frequency(model, x, lam, mu, steps_near(index - 1, index))
        amps = amplitudes(x, lam) if amplitudes is not None else ()
        found.append(Bifurcation(kind, lam, mu, index, unstable, x, omega2, tuple(amps), note))

    bps = list(branch.branch_points)
    located_bps = {j: _branch_point(S, y(j - 1), y(j), settings) for j in bps}  # det [J; tᵀ]
    for f in branch.folds:
        if any(_same_point(S, branch, f, j, located_bps[j][0]) for j in bps):
            continue  # a pitchfork's turn: the branch point below (one +1 multiplier, one event)
        n = steps_near(f.index - 1, f.index + 1)
        mu = critical(f.x, f.lam, n, 1.0)
        add(FOLD, S.join(f.x, f.lam), mu, f.index, sides(f.index - 1, f.index + 1))
    for j in bps:
        yb, note = located_bps[j]
        mu = critical(*S.split(yb), steps_near(j - 1, j), 1.0)
        add(BRANCH_POINT, yb, mu, j, sides(j - 1, j), note)
    folds = [f.index for f in branch.folds]
    unpaired: list[tuple] = []  # real +1 crossings with no turn in their bracket
    for a, b in zip(idx[:-1], idx[1:], strict=True):
        turns = sum(a < i < b for i in folds) + sum(a < j <= b for j in bps)
        if turns == 1 and abs(count[a] - count[b]) == 1:
            # a fold or branch point has a real multiplier exactly at +1 (reported above): it
            # is the one crossing of the count's change, and locating it again on |μ| − 1
            # (regula falsi, a monodromy per iterate) would only find it once more
            continue
        m = min(count[a], count[b]) + 1
        while m <= max(count[a], count[b]):
            n = steps_near(a, b)
            lo, hi = _bracket(branch, model, a, b, m, n, tol)
            yy = _locate_crossing(S, model, y(lo), y(hi), m, n, settings, tol)
            mu = ranked(multipliers_at(model, *S.split(yy), n), m)
            kind = kind_of(mu)
            m += 1 if kind != NEIMARK_SACKER else 2  # a pair: both members crossed
            if kind == FOLD:  # +1: the fold or branch point continuation found in between
                if any(a < i < b for i in folds) or any(a < j <= b for j in bps):
                    continue
                kind = BRANCH_POINT  # a real multiplier through +1 with no turn: a crossing
                unpaired.append((yy, mu, hi, (count[a], count[b]), a, b))
                continue
            add(kind, yy, mu, hi, (count[a], count[b]))
    # each fold takes the nearest (in speed) crossing it may own, each crossing one fold at most
    pairs = sorted(
        (abs(S.split(c[0])[1] - found[k].speed), n, k)
        for n, c in enumerate(unpaired)
        for k in _folds_of(found, idx, count, folds, bps, c[4], c[5])
    )  # fmt: skip
    owner: dict[int, int] = {}
    for _, n, k in pairs:
        if n not in owner and k not in owner.values():
            owner[n] = k
    for n, (yy, mu, hi, unstable, _, _) in enumerate(unpaired):
        if n not in owner:  # Floquet's alone: the HB branch has neither turn nor branch point
            add(BRANCH_POINT, yy, mu, hi, unstable, UNSEEN_BY_HB)
            continue
        f, at = found[owner[n]], S.split(yy)[1]
        found[owner[n]] = replace(
            f,
            unstable=unstable,
            note=(
                f"Floquet's multiplier crosses +1 at {at * RPM:.3f} rpm, "
                f"{abs(at - f.speed) * RPM:.3g} rpm from this HB turn (|μ| = "
                f"{abs(f.multiplier):.5f} here), with no turn or crossing between: one fold, "
                "where the stability changes (a real multiplier reaches +1 only where the "
                "periodic orbit's Jacobian is singular, here at the turn); the offset is the "
                "truncation of the orbit that Floquet linearises about (more harmonics close it), "
                "and the points between are labelled as on the crossing's far side"
            ),
            crossing=hi,
        )
    return tuple(sorted(found, key=lambda f: (f.index, f.kind != FOLD)))


def _same_point(S: Scaled, branch: Branch, fold, j: int, yb: np.ndarray) -> bool:
    """Whether the fold ``fold`` of ``branch`` and its branch point j (located at yb, scaled)
    are one point: a pitchfork, where the bifurcating branch turns as it meets the one it
    crosses. Both searches then stop at it (t_λ = 0 and det [J; tᵀ] = 0), but one real
    multiplier is at +1 (the period-2 branch of the pd_window rotor through its period
    doubling at 6244.5 rpm: 1.0002, the next 0.66): one bifurcation, a branch point. The fold
    is an end of the branch point's bracket, or next to it, and nearer the located point than
    the bracket is long."""
    if not j - 2 <= fold.index <= j + 1:
        return False
    y = lambda i: S.join(branch.x[i], branch.lam[i])  # noqa: E731
    step = max(np.linalg.norm(y(j) - y(j - 1)), 1e-300)
    return bool(np.linalg.norm(S.join(fold.x, fold.lam) - yb) < step)


def _folds_of(found, idx, count, folds, bps, a: int, b: int) -> list[int]:
    """Positions in ``found`` of the folds that a real multiplier crossing +1 between the
    Floquet points a < b, with no turn of its own, may belong to: folds across which the count
    of multipliers outside the circle does not change, with no other fold or branch point
    between them and (a, b) and the same count at every Floquet point from the fold to the
    nearer end of (a, b). A truncated HB turns where its Jacobian is singular, while the
    Floquet multiplier of its orbits reaches +1 beside it (the pd_window rotor's period-2
    branch, H = 5: the turn at 6152.115 rpm with μ = 0.9963; the real multiplier 1.0186,
    0.99993, 0.9963, 0.982 at the points either side, one crossing)."""
    out = []
    for k, f in enumerate(found):
        if f.kind != FOLD or f.unstable[0] != f.unstable[1] or f.note:
            continue
        lo, hi = (f.index, a) if f.index <= a else (b, f.index)
        if any(lo < i < hi for i in folds) or any(lo < j <= hi for j in bps):
            continue
        pts = [i for i in idx if f.index - 1 <= i <= a] if f.index <= a else [
            i for i in idx if b <= i <= f.index + 1]  # fmt: skip
        if len({count[i] for i in pts}) == 1:
            out.append(k)
    return out


def _branch_point(S: Scaled, ya, yb, settings: Settings) -> tuple[np.ndarray, str]:
    """(the branch point between the branch's points ya, yb (scaled), a note if it could not be
    located exactly). A search that fails is not the branch's failure: the point is then the
    search's best one (:func:`~rotordesign.continuation.branch_points.locate_point`), or, if
    the search itself raised, the one of ya, yb where J is nearest to losing rank; the note
    says where and why it failed and the speeds the branch point lies between."""
    bracket = f"{S.split(ya)[1] * RPM:.1f}–{S.split(yb)[1] * RPM:.1f} rpm"
    try:
        found = locate_branch_point(S, ya, yb, settings)
    except (RuntimeError, np.linalg.LinAlgError) as err:
        p = min((ya, yb), key=lambda e: _sigma_min(S, e))
        return p, (f"not located: {err}; it lies between {bracket}, reported at the traced "
                   f"point at {S.split(p)[1] * RPM:.1f} rpm")  # fmt: skip
    if found.exact:
        return found.y, ""
    lo, hi = (lam * RPM for lam in found.lam_range)
    return found.y, (f"located approximately: the {found.reason} at {found.failed_at * RPM:.3f} "
                     f"rpm; it lies between {lo:.3f} and {hi:.3f} rpm (traced bracket "
                     f"{bracket}), reported at the search's best point")  # fmt: skip


def _sigma_min(S: Scaled, y: np.ndarray) -> float:
    """σ_min of the scaled J at y (inf where it cannot be evaluated)."""
    try:
        return float(np.linalg.svd(S.eval(y)[1], compute_uv=False)[-1])
    except (RuntimeError, ValueError, np.linalg.LinAlgError):
        return float("inf")


def _bracket(branch: Branch, model, a: int, b: int, m: int, n_steps: int, tol: float):
    """Two consecutive points of ``branch`` between its points a < b where |μ|₍ₘ₎ − 1 changes
    sign (bisection on the index, with the shift of :func:`_locate_crossing`).

    Floquet results need not be at consecutive points: the stability sampling skips a fold's
    own point, and where it bisected to one change of the count it may leave a second change
    between two of its samples far apart. Regula falsi along the hyperplanes normal to the
    tangent at a (:func:`~rotordesign.continuation.events.locate_between`) only follows the
    branch over one continuation step; across a fold or a long curved stretch its corrector
    fails. So the crossing is bracketed by the branch's own points first.
    """

    def g(i: int, shift: float) -> float:
        mu = multipliers_at(model, branch.x[i], branch.lam[i], n_steps)
        return abs(ranked(mu, m)) - 1 - shift

    if b - a <= 1:
        return a, b
    ga, gb = g(a, 0.0), g(b, 0.0)
    shift = 0.0 if ga * gb < 0 else tol
    if shift:
        ga, gb = g(a, shift), g(b, shift)
    while b - a > 1:
        c = (a + b) // 2
        gc = g(c, shift)
        if np.sign(gc) == np.sign(ga):
            a, ga = c, gc
        else:
            b, gb = c, gc
    return a, b


def _locate_crossing(S, model, ya, yb, m: int, n_steps: int, settings, tol: float):
    """Regula falsi on |μ|₍ₘ₎ − 1 between two branch points (scaled) whose counts of
    multipliers outside 1 + tol differ (|μ|₍ₘ₎ − 1 − tol if an end lies between 1 and 1 + tol)."""

    def g(yy, shift):
        return abs(ranked(multipliers_at(model, *S.split(yy), n_steps), m)) - 1 - shift

    shift = 0.0 if g(ya, 0.0) * g(yb, 0.0) < 0 else tol

    def test(yy, _t):
        return g(yy, shift)

    yy, _ = locate_between(S, ya, yb, settings, test, tol=1e-10)
    return yy


def secondary_frequency(model, x, speed: float, mu: complex, n_steps: int = 16) -> float:
    """ω₂ [rad/s] of a Neimark–Sacker point: Im β + m ω for the strongest line m of the
    Floquet mode of μ (β = ln μ / T, ω = 2π/T; see the module docstring), as a positive
    frequency."""
    n = max(64, 4 * n_steps)
    beta, coef = floquet_mode(model, x, speed, mu, n)
    m = coef.shape[0] // 2
    strongest = int(np.argmax(np.linalg.norm(coef, axis=1))) - m
    omega = 2 * np.pi / period(model, speed)
    return float(abs(beta.imag + strongest * omega))


def write_csv(rows: Sequence[tuple[str, Bifurcation]], locations: Sequence[str], path: Path):
    """One row per bifurcation: branch, kind, speed [rpm, Hz], amplitude per location [m], the
    crossing multiplier (re, im, |μ|, arg μ/2π), the secondary frequency [Hz] (Neimark–Sacker),
    multipliers outside the circle before / after it, its position on the branch."""
    path = Path(path)
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(
            ["branch", "kind", "speed_rpm", "speed_hz"]
            + [f"amplitude_{m}_m" for m in locations]
            + ["multiplier_re", "multiplier_im", "multiplier_abs", "rotation", "secondary_hz"]
            + ["unstable_before", "unstable_after", "index"]
        )
        for label, b in rows:
            mu = b.multiplier
            finite = bool(np.isfinite(mu))
            w.writerow(
                [label, b.kind, f"{b.speed * RPM:.6f}", f"{b.speed / (2 * np.pi):.6f}"]
                + [f"{a:.9e}" for a in b.amplitudes]
                + ([f"{mu.real:.9f}", f"{mu.imag:.9f}", f"{abs(mu):.9f}", f"{b.rotation:.6f}"]
                   if finite else ["", "", "", ""])
                + [f"{b.secondary_frequency / (2 * np.pi):.6f}" if b.kind == NEIMARK_SACKER
                   else ""]
                + [b.unstable[0], b.unstable[1], b.index]
            )  # fmt: skip
    return path
