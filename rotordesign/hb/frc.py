"""Frequency-response curves by HB + continuation: the driver, its result, and a CSV writer."""

from __future__ import annotations

import csv
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from rotordesign.continuation.arclength import Branch, Scaled, Settings, trace
from rotordesign.continuation.folds import locate_between
from rotordesign.hb.residual import HarmonicBalance, orbit_amplitude, orbit_amplitudes
from rotordesign.hb.truncation import HARMONIC_TOL, branch_truncation
from rotordesign.system import SecondOrderSystem
from rotordesign.units import RPM

SAMPLING_WARN = 1e-4  # relative AFT aliasing error above which frc warns (0.01 % of the scale)


@dataclass(frozen=True)
class FoldPoint:
    speed: float  # [rad/s]
    amplitude: float  # at the first requested location [m]
    # "jump-down" / "jump-up": what the response does when a sweep passes the fold ("jump": the
    # landing is outside the range); "unstable fold": no stable point next to it, so no sweep
    # reaches it; "branch point": a crossing branch's turn where it meets the branch it crosses
    kind: str
    sweep: str  # "up" if reached by increasing speed (speed maximum of the branch), else "down"
    index: int  # position in the branch arrays
    landing: float = float("nan")  # amplitude [m] the jump lands on (nan: outside the range)


@dataclass(frozen=True)
class FRC:
    speeds: np.ndarray  # [rad/s], along the branch (not monotonic across folds)
    states: np.ndarray  # HB coefficient vectors, (n_points, n_unknowns)
    locations: tuple[str, ...]
    amplitudes: np.ndarray  # max orbit radius [m], (n_points, n_locations)
    eps_names: tuple[str, ...]
    eps: np.ndarray  # max ε over the period per SFD, (n_points, n_sfd)
    stable: np.ndarray  # bool per point (all False when stability was not evaluated)
    folds: tuple[FoldPoint, ...]
    n_harmonics: int
    status: str
    message: str
    x_scale: float = 1.0  # the scaling continuation used for the HB unknowns [m]
    stability_evaluated: bool = True  # False: ``stability="none"``, ``stable`` means nothing
    sampling_error: float = 0.0  # AFT aliasing at the largest-ε (or -amplitude) point, / x_scale
    warnings: tuple[str, ...] = ()
    branch_points: tuple[tuple[float, float], ...] = ()  # speed brackets [rad/s], see frc
    crossing: tuple[FRC, ...] = ()  # branches through the branch points (frc(crossing=True))
    # --- a rotor with a static load (docs/sfd.md): orbits about a mean position -------------
    # mean (v, w) [m] per location, (n_points, n_locations, 2); empty when it rests on the axis
    means: np.ndarray = field(default_factory=lambda: np.zeros((0, 0, 2)))
    eps_mean: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))  # ε of the mean
    # harmonic truncation (hb/truncation.py): the neglected harmonics' share of the orbit where
    # it is largest, its speed [rad/s], and (H + 2, Δamplitude, Δmean) relative, if checked
    truncation: float = 0.0
    truncation_speed: float = float("nan")
    truncation_check: tuple[int, float, float] | None = None
    # every fold, branch point, period doubling and Neimark–Sacker point, located and
    # classified from the Floquet multipliers (rotordesign.bifurcations), in branch order
    bifurcations: tuple = ()
    period: int = 1  # revolutions per period: 1 synchronous, ν for a sub-harmonic branch
    # period-2k branches born at its (and its crossing branches') period doublings
    # (rotordesign.hb.subharmonic.trace_subharmonics)
    subharmonic: tuple[FRC, ...] = ()
    # quasi-periodic (torus) branches born at its Neimark–Sacker points
    # (rotordesign.hb.torus_branch.TorusBranch)
    quasiperiodic: tuple = ()
    # period-1 branches not connected to this one, found by rotordesign.hb.isolas
    isolas: tuple[FRC, ...] = ()
    # (point index, its rotordesign.stability.PointStability: multipliers, count outside) where
    # they were evaluated: every point with stability "all", the sampled ones with "segments"
    floquet: tuple = ()

    def amplitude(self, location: str) -> np.ndarray:
        return self.amplitudes[:, self.locations.index(location)]

    def branches(self) -> list[tuple[str, FRC]]:
        """This branch and every branch found beside it, labelled: ``main``, ``crossing<k>``,
        ``isola<k>``, ``period<ν>_<k>`` (sub-harmonic, numbered per period)."""
        out = [("main", self)]
        out += [(f"crossing{k}", c) for k, c in enumerate(self.crossing, 1)]
        out += [(f"isola{k}", c) for k, c in enumerate(self.isolas, 1)]
        counts: dict[int, int] = {}
        for c in self.subharmonic:
            counts[c.period] = counts.get(c.period, 0) + 1
            out.append((f"period{c.period}_{counts[c.period]}", c))
        return out

    def branch_point_indices(self) -> list[int]:
        """For each branch point, the index j of the point after it (it lies between j − 1, j)."""
        s = self.speeds
        return [int(j) + 1 for a, b in self.branch_points
                for j in np.flatnonzero((s[:-1] == a) & (s[1:] == b))]  # fmt: skip

    @property
    def jump_speeds(self) -> dict[str, list[float]]:
        """Speeds [rad/s] where a sweep up / down jumps (folds a sweep can reach)."""
        jumps = [f for f in self.folds if f.kind.startswith("jump")]
        return {
            "up": [f.speed for f in jumps if f.sweep == "up"],
            "down": [f.speed for f in jumps if f.sweep == "down"],
        }


def frc(
    system: SecondOrderSystem,
    speed_range: tuple[float, float],
    locations: dict[str, np.ndarray],
    n_harmonics: int = 5,
    n_time: int | None = None,
    settings: Settings | None = None,
    stability: str = "segments",
    eps_limit: float = 0.95,
    x_scale: float | None = None,
    hb: HarmonicBalance | None = None,
    crossing: bool = False,
    harmonic_tol: float = HARMONIC_TOL,
    start: tuple[np.ndarray, float, np.ndarray] | None = None,
) -> FRC:
    """Trace the FRC over ``speed_range`` [rad/s]; amplitudes at ``locations`` (name → (n, 1|2)).

    ``stability``: "all" (Floquet at every point), "segments" (between folds, bisecting on a
    change; see :func:`rotordesign.stability.label_branch`) or "none" (not evaluated:
    ``stability_evaluated`` is False and ``stable`` all False). The branch stops, with a clear
    message, where any SFD's ε reaches ``eps_limit`` (every point of it, folds and range ends
    included, is below the limit). ``crossing``: also trace the branches that cross this one at
    its branch points (``FRC.crossing``; see :mod:`rotordesign.continuation.branch_points`).
    ``harmonic_tol``: where the neglected harmonics are more than TRUNCATION_TOL of the orbit,
    the point is solved with H + 2, and a change of the amplitude or mean position above this
    tolerance is a warning that H is too small (``FRC.truncation*``, hb/truncation.py).
    ``start`` = (x, speed, direction in (x, speed)): trace from that solution that way instead of
    from ``hb.solve`` at the first speed (a branch found by branch switching or a search; ``hb``
    may then be any HB with the same interface, e.g. a
    :class:`~rotordesign.hb.subharmonic.SubharmonicBalance`).
    """
    from rotordesign import stability as st

    hb = hb or HarmonicBalance(system, n_harmonics, n_time)
    settings = settings or Settings()
    w0, w1 = speed_range
    if x_scale is None:
        # the dynamic part only (the 0th harmonic is a static deflection, zero without a load)
        guesses = [np.abs(hb.linear_guess(w)[hb.k :]).max(initial=0.0)
                   for w in np.linspace(w0, w1, 9)]  # fmt: skip
        x_scale = float(np.sqrt(np.mean(np.square(guesses)))) or 1.0

    seen: dict[bytes, dict[str, float]] = {}  # ε of every point the check saw, by state

    def check(x: np.ndarray, w: float) -> str | None:
        measures = seen[x.tobytes()] = hb.max_measures(x)
        for name, value in measures.items():
            if value >= eps_limit:
                return (
                    f"{name}: ε = {value:.4f} ≥ limit {eps_limit:g} at {w * RPM:.1f} rpm; "
                    "branch stopped (to go further: a larger C, or eps_limit nearer 1)"
                )
        return None

    names = tuple(locations)
    blocks = [np.asarray(locations[m], dtype=float).reshape(system.n_dof, -1) for m in names]
    P = np.hstack(blocks) if names else None
    # what Floquet multipliers are computed on (large models: low modes + attachment modes)
    hb_st = None if stability == "none" else st.floquet_model(hb, max(w0, w1))

    def describe(b: Branch) -> FRC:
        return _describe(hb, b, names, blocks, P, seen, hb_st, stability, x_scale, crossing,
                         settings, harmonic_tol)  # fmt: skip

    hb.record_outputs(P)  # the recovery below then reuses the trace's factorisations
    try:
        if start is None:
            branch = trace(hb, hb.solve(w0), (w0, w1), x_scale=x_scale, settings=settings,
                           check=check)  # fmt: skip
        else:
            branch = trace(hb, start[0], (w0, w1), x_scale=x_scale, settings=settings,
                           check=check, lam_start=start[1], direction=start[2])  # fmt: skip
        result = describe(branch)
        if crossing:
            others, failed = _crossing_branches(hb, branch, (w0, w1), x_scale, settings, check)
            result = _with_jumps_across(result, [describe(b) for b in others])
            result = replace(result, warnings=result.warnings + tuple(failed))
    finally:
        hb.record_outputs(None)
    return result


def _crossing_branches(hb, branch, speed_range, x_scale, settings, check):
    """Branches through each branch point of ``branch``, both ways from it, and a message per
    branch point where that failed; a start already on a traced crossing branch (it ran on
    through another branch point) is skipped."""
    from rotordesign.continuation.branch_points import crossing_starts

    ls = abs(speed_range[1] - speed_range[0])
    S = Scaled(hb, x_scale, ls, x_scale)
    traced: list[Branch] = []
    failed: list[str] = []
    for j in branch.branch_points:
        where = f"{branch.lam[j - 1] * RPM:.1f}–{branch.lam[j] * RPM:.1f} rpm"
        try:
            starts = crossing_starts(hb, branch, j, x_scale, ls, settings=settings)
        except (RuntimeError, np.linalg.LinAlgError) as err:
            failed.append(f"branch point {where}: no crossing branch traced ({err})")
            continue
        if not starts:
            failed.append(f"branch point {where}: the corrector found no crossing branch")
        for start in starts:
            y = S.join(start.x, start.lam)
            step = np.linalg.norm(y - S.join(*start.branch_point))
            if any(_distance(S, y, b) < 0.5 * step for b in traced):
                continue
            traced.append(
                trace(hb, start.x, speed_range, x_scale=x_scale, settings=settings, check=check,
                      lam_start=start.lam, direction=start.direction)
            )  # fmt: skip
    return traced, failed


def _with_jumps_across(result: FRC, crossing: list[FRC]) -> FRC:
    """``result`` with its crossing branches, every fold's jump judged over all of them (a
    sweep may land on another branch). A crossing branch's fold next to one of its own branch
    points is where it turns on meeting the branch it crosses (a pitchfork), not a jump: kind
    "branch point"."""
    curves = [result, *crossing]
    everyone = [(c.speeds, c.amplitudes[:, 0], c.stable) for c in curves if c.locations]
    if not everyone:
        return replace(result, crossing=tuple(crossing))

    def refold(c: FRC, own: int) -> FRC:
        at_bp = {  # the bracket (j − 1, j) of each branch point and a point either side
            i for j in (c.branch_point_indices() if own > 0 else ()) for i in range(j - 2, j + 2)
        }
        folds = []
        for f in c.folds:
            if f.index in at_bp:
                folds.append(replace(f, kind="branch point", landing=float("nan")))
                continue
            others = everyone[:own] + everyone[own + 1 :]
            kind, landing = _jump(*everyone[own], f.index, others, c.stability_evaluated)
            folds.append(replace(f, kind=kind, landing=landing))
        return replace(c, folds=tuple(folds))

    crossing = [refold(c, k + 1) for k, c in enumerate(crossing)]
    return replace(refold(result, 0), crossing=tuple(crossing))


def with_isolas(result: FRC, isolas) -> FRC:
    """``result`` with branches found apart from it (``FRC.isolas``), every fold's jump judged
    again over all its branches: a sweep may land on an isolated branch."""
    n = len(result.crossing)
    judged = _with_jumps_across(result, [*result.crossing, *isolas])
    return replace(judged, crossing=judged.crossing[:n], isolas=judged.crossing[n:])


def _distance(S, y: np.ndarray, branch: Branch) -> float:
    """Distance (scaled) from y to the polyline of ``branch``'s points."""
    from rotordesign.continuation.arclength import segment_distance

    Y = np.column_stack([branch.x / S.xs, branch.lam / S.ls])
    if len(Y) == 1:
        return float(np.linalg.norm(y - Y[0]))
    return min(segment_distance(y, a, b) for a, b in zip(Y[:-1], Y[1:], strict=True))


def _describe(hb, branch: Branch, names, blocks, P, seen, hb_st, stability, x_scale, crossing,
              settings=None, harmonic_tol=HARMONIC_TOL):  # fmt: skip
    """The FRC of a traced branch: amplitudes at the output placements P (the columns of
    ``blocks``; the very array given to ``hb.record_outputs``, so the trace's factorisations are
    reused), ε, stability labels (Floquet on ``hb_st``), folds, bifurcations and warnings
    (``crossing``: whether the branches at its branch points are traced)."""
    from rotordesign import stability as st
    from rotordesign.bifurcations import find_bifurcations

    n = branch.lam.size
    amps = np.zeros((n, len(names)))
    means = np.zeros((n, len(names) if hb.about_mean else 0, 2))
    if names:  # one recovery per point for all locations, then all amplitudes at once
        ph = hb.responses(branch.x, branch.lam, P)
        cols = np.cumsum([0] + [b.shape[1] for b in blocks])
        for j, (a, b) in enumerate(zip(cols[:-1], cols[1:], strict=True)):
            amps[:, j] = orbit_amplitudes(ph[:, :, a:b], about_mean=hb.about_mean)
            if hb.about_mean:
                means[:, j] = ph[:, 0, a:b].real
    measures = [seen.get(x.tobytes()) or hb.max_measures(x) for x in branch.x]
    eps_names = tuple(measures[0]) if measures else ()
    eps = np.array([[m[e] for e in eps_names] for m in measures]).reshape(n, len(eps_names))
    eps_mean = np.zeros((n, 0))
    if hb.about_mean:
        eps_mean = np.array([[m[e] for e in eps_names] for m in map(hb.mean_measures, branch.x)])
        eps_mean = eps_mean.reshape(n, len(eps_names))
    fold_idx = [f.index for f in branch.folds]
    floquet: dict[int, st.PointStability] = {}  # the multipliers of every evaluated point

    def unstable_count(i: int) -> int:
        floquet[i] = st.point_stability(hb_st, branch.x[i], branch.lam[i])
        return floquet[i].n_unstable

    if hb_st is None:
        stable = np.zeros(n, dtype=bool)
    else:  # bisect on the count, so a change on an unstable stretch is found too
        spectrum = lambda i: floquet[i].multipliers  # noqa: E731 (set by unstable_count(i))
        stable = st.count_branch(unstable_count, n, fold_idx, stability, spectrum=spectrum) == 0

    def amplitudes_at(x, w):
        if not names:
            return ()
        ph = hb.response(x, w, P)
        cols = np.cumsum([0] + [b.shape[1] for b in blocks])
        return tuple(orbit_amplitude(ph[:, a:b]) for a, b in zip(cols[:-1], cols[1:], strict=True))

    bifurcations = find_bifurcations(hb, hb_st, branch, floquet, x_scale, settings, amplitudes_at)
    stable = _moved_to_folds(stable, bifurcations)
    primary = amps[:, 0] if names else np.zeros(n)
    folds = tuple(
        FoldPoint(
            speed=float(f.lam),
            amplitude=float(primary[f.index]),
            kind=kind,
            sweep="up" if f.kind == "max" else "down",
            index=f.index,
            landing=landing,
        )
        for f in branch.folds
        for kind, landing in [_jump(branch.lam, primary, stable, f.index, (), hb_st is not None)]
    )
    # the AFT's aliasing error where it is largest: at the largest ε (else the largest orbit)
    i = int(np.argmax(eps.max(axis=1) if eps.size else primary)) if n else 0
    sampling = hb.sampling_error(branch.x[i], branch.lam[i]) / x_scale if n else 0.0
    warnings = []
    truncation = (0.0, float("nan"), None)  # not estimated on a sub-harmonic branch
    if getattr(hb, "divisor", 1) == 1:
        truncation = branch_truncation(hb, branch, primary, eps, blocks, warnings, harmonic_tol)
    if sampling > SAMPLING_WARN:
        warnings.append(
            f"AFT sampling: doubling n_time = {hb.basis.n_time} changes the residual by "
            f"{sampling:.2g} × the amplitude scale at {branch.lam[i] * RPM:.1f} rpm; raise n_time"
        )
    brackets = tuple((float(branch.lam[j - 1]), float(branch.lam[j])) for j in branch.branch_points)
    for a, b in brackets:
        warnings.append(
            f"branch point between {a * RPM:.1f} and {b * RPM:.1f} rpm: another branch of periodic "
            "solutions crosses this one there (e.g. a symmetry-breaking one), and a sweep may "
            "follow it" + ("" if crossing else "; not traced (frc(crossing=True) traces it)")
        )
    return FRC(
        branch.lam, branch.x, names, amps, eps_names, eps, stable, folds,
        hb.n_harmonics, branch.status.name, branch.message, x_scale, stability != "none",
        sampling, tuple(warnings), brackets, (), means, eps_mean, *truncation,
        bifurcations=bifurcations, period=getattr(hb, "divisor", 1),
        floquet=tuple((i, floquet[i]) for i in sorted(floquet)),
    )  # fmt: skip


def _moved_to_folds(stable: np.ndarray, bifurcations) -> np.ndarray:
    """The stable labels with each fold's owned Floquet crossing (``Bifurcation.crossing``)
    moved to the fold: the points between the crossing and the fold take the stability of the
    crossing's far side. Floquet about a truncated orbit can put the crossing off the turn (the
    ``Bifurcation`` note says why it belongs there): 133 rpm before it on a Jeffcott-like rotor
    at H = 3, which left the upper branch unstable over the last 133 rpm below its fold, no jump
    up and no bistable band, where Newmark and H = 9 keep it stable up to the fold."""
    from rotordesign.bifurcations import FOLD

    out = stable.copy()
    for b in bifurcations:
        if b.kind != FOLD or b.crossing < 0:
            continue
        if b.crossing <= b.index:  # crossing, then the fold: the points between as before it
            out[b.crossing : b.index] = b.unstable[0] == 0
        else:  # the fold, then the crossing: the points between as after it
            out[b.index + 1 : b.crossing] = b.unstable[1] == 0
    return out


def refine_peak(
    hb: HarmonicBalance,
    result: FRC,
    placement: np.ndarray,
    index: int | None = None,
    settings: Settings | None = None,
) -> tuple[float, float]:
    """(speed [rad/s], amplitude [m]) of the amplitude maximum at ``placement`` on the branch.

    ``index`` picks the branch point nearest the wanted local maximum (default: the largest
    sampled amplitude); the maximum is refined on the branch as the zero of dA/ds.
    """
    settings = settings or Settings()
    lo, hi = result.speeds.min(), result.speeds.max()
    S = Scaled(hb, result.x_scale, hi - lo, result.x_scale)
    amp = lambda y: orbit_amplitude(hb.response(*S.split(y), placement), about_mean=hb.about_mean)  # noqa: E731
    a = np.array([amp(S.join(x, w)) for x, w in zip(result.states, result.speeds, strict=True)])
    i = int(np.argmax(a)) if index is None else index
    ys = [S.join(result.states[j], result.speeds[j]) for j in (i - 1, i, i + 1)]
    d = 1e-6
    slope = lambda y, t: (amp(y + d * t) - amp(y - d * t)) / (2 * d)  # noqa: E731
    y, _ = locate_between(S, ys[0], ys[2], settings, slope, tol=1e-14)
    return S.split(y)[1], amp(y)


def _jump(speeds, amps, stable, i: int, others=(), evaluated: bool = True) -> tuple[str, float]:
    """Where a sweep lands past fold i: the nearest (in arclength) stable point at that speed on
    this branch, else the stable point at that speed on another branch (``others``: (speeds,
    amplitudes, stable) of each) nearest in amplitude. A fold with no stable point next to it is
    reached by no sweep: ("unstable fold", nan) — unless stability was not ``evaluated``."""
    n = len(speeds)
    if evaluated and not (stable[max(i - 1, 0)] or stable[min(i + 1, n - 1)]):
        return "unstable fold", float("nan")
    wf, af = speeds[i], amps[i]
    best = None
    for rank0, (sp, am, st) in enumerate([(speeds, amps, stable), *others]):
        for j in range(len(sp) - 1):
            if (rank0 == 0 and j in (i - 1, i)) or (sp[j] - wf) * (sp[j + 1] - wf) > 0:
                continue
            s = (wf - sp[j]) / (sp[j + 1] - sp[j]) if sp[j + 1] != sp[j] else 0.0
            a = am[j] + s * (am[j + 1] - am[j])
            near = abs(j - i) if rank0 == 0 else abs(a - af)
            rank = (not (st[j] and st[j + 1]), rank0 > 0, near)
            if best is None or rank < best[0]:
                best = (rank, a)
    if best is None:
        return "jump", float("nan")  # the landing branch is outside the traced range
    return ("jump-up" if best[1] > amps[i] else "jump-down"), float(best[1])


def write_csv(result: FRC, path: Path) -> Path:
    """One row per branch point: speed [rpm, Hz], amplitude per location [m], ε, stable, fold,
    and where the Floquet multipliers were evaluated their largest modulus and how many lie
    outside the unit circle (``floquet_max_abs``, ``floquet_unstable``; empty elsewhere).

    ``stable`` is 1 or 0, or empty where stability was not evaluated (``stability="none"``):
    between evaluated points the sampling's label; next to a fold that owns a Floquet crossing
    the fold's side, which may differ from the count there (docs/bifurcations.md).
    With a static load (``result.means``) the mean position (v, w) [m] per location and the ε of
    each SFD's mean journal position follow the ε columns."""
    fold_at = {f.index: f for f in result.folds}
    floquet = dict(result.floquet)
    loaded = result.means.size > 0
    path = Path(path)
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(
            ["speed_rpm", "speed_hz"]
            + [f"amplitude_{m}_m" for m in result.locations]
            + [f"eps_{e}" for e in result.eps_names]
            + (_mean_header(result) if loaded else [])
            + ["stable", "fold", "floquet_max_abs", "floquet_unstable"]
        )
        for i, speed in enumerate(result.speeds):
            fold = fold_at.get(i)
            w.writerow(
                [f"{speed * RPM:.6f}", f"{speed / (2 * np.pi):.6f}"]
                + [f"{a:.9e}" for a in result.amplitudes[i]]
                + [f"{e:.6f}" for e in result.eps[i]]
                + (
                    [f"{x:.9e}" for x in result.means[i].ravel()]
                    + [f"{e:.6f}" for e in result.eps_mean[i]]
                    if loaded
                    else []
                )  # fmt: skip
                + [int(result.stable[i]) if result.stability_evaluated else ""]
                + [f"{fold.kind} (sweep {fold.sweep})" if fold else ""]
                + _floquet_cells(floquet.get(i))
            )
    return path


def _floquet_cells(point) -> list[str]:
    """[max |μ|, count outside the unit circle] of one point's PointStability, or two empty
    cells where Floquet was not evaluated."""
    if point is None or not np.size(point.multipliers):
        return ["", ""]
    return [f"{np.abs(point.multipliers).max():.9f}", str(point.n_unstable)]


def _mean_header(result: FRC) -> list[str]:
    return [f"mean_{c}_{m}_m" for m in result.locations for c in ("v", "w")] + [
        f"eps_mean_{e}" for e in result.eps_names
    ]


def harmonic_convergence(
    system: SecondOrderSystem,
    speed: float,
    placement: np.ndarray,
    harmonics: tuple[int, ...] = (1, 3, 5, 7),
    x0: np.ndarray | None = None,
    n_time: int | None = None,
) -> list[tuple[int, float, np.ndarray]]:
    """Amplitude at ``placement`` at one speed [rad/s] for each harmonic count H.

    Each H starts from the previous solution (padded with zero harmonics), so all stay on the
    branch that ``x0`` (a solution or guess for the first H) selects. Returns (H, amplitude, x).
    """
    out, prev = [], x0
    for H in harmonics:
        hb = HarmonicBalance(system, H, n_time)
        guess = None
        if prev is not None:
            guess = np.zeros(hb.n_unknowns)
            m = min(prev.size, guess.size)
            guess[:m] = prev[:m]
        x = hb.solve(speed, guess)
        out.append(
            (H, orbit_amplitude(hb.response(x, speed, placement), about_mean=hb.about_mean), x)
        )
        prev = x
    return out


def read_csv(path: Path) -> FRC:
    """An FRC back from :func:`write_csv` (no HB states: ``states`` is empty)."""
    with Path(path).open() as fh:
        rows = list(csv.reader(fh))
    head, body = rows[0], rows[1:]
    locs = tuple(h[len("amplitude_") : -2] for h in head if h.startswith("amplitude_"))
    epss = tuple(h[4:] for h in head if h.startswith("eps_") and not h.startswith("eps_mean_"))
    speeds = np.array([float(r[0]) / RPM for r in body])
    amps = np.array([[float(v) for v in r[2 : 2 + len(locs)]] for r in body]).reshape(-1, len(locs))
    e0 = 2 + len(locs)
    eps = np.array([[float(v) for v in r[e0 : e0 + len(epss)]] for r in body])
    m0 = e0 + len(epss)
    n_mean = sum(h.startswith("mean_") for h in head) + sum(h.startswith("eps_mean_") for h in head)
    rows = np.array([[float(v) for v in r[m0 : m0 + n_mean]] for r in body]).reshape(len(body), -1)
    means = rows[:, : 2 * len(locs)].reshape(len(body), len(locs), 2) if n_mean else None
    eps_mean = rows[:, 2 * len(locs) :] if n_mean else None
    flags = [r[m0 + n_mean] for r in body]
    stable = np.array([f == "1" for f in flags], dtype=bool)
    folds = []
    at = head.index("fold")  # then, in files written since, the Floquet columns
    for i, r in enumerate(body):
        if r[at]:
            kind, sweep = r[at].split(" (sweep ")
            folds.append(FoldPoint(speeds[i], amps[i, 0], kind, sweep.rstrip(")"), i))
    frc_ = FRC(speeds, np.zeros((len(body), 0)), locs, amps, epss, eps.reshape(len(body), -1),
               stable, tuple(folds), 0, "", "", 1.0, "" not in flags)  # fmt: skip
    return frc_ if means is None else replace(frc_, means=means, eps_mean=eps_mean)
