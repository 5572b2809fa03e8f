"""Steady state by detection: integrate revolution by revolution until the motion repeats.

Public API::

    ss = steady_state(system, speed, outputs, integrator=Newmark(), options=SteadyStateOptions(),
                      q0=None, v0=None, labels=None)          # -> SteadyState
    q0, v0 = linearised_start(system, speed)                  # phase-0 state of the linearisation
    orbit_amplitudes(y, n_revolutions, oversample=8)          # max orbit radius per location

``outputs`` is (n_dof, 2m): m locations, each a (v, w) column pair (e.g. ``rotor.placement(x)``).
The detection watches what the results are made of: the displacements sampled over each
revolution at the outputs, at the nonlinear elements' local coordinates and, given ``supports``,
at the supports whose casing forces are reported (a slow mode at an unwatched support left its
force 8e-4 off when the outputs had settled to 3e-5). After revolution r
these samples are compared with those m = 1 … ``max_period`` revolutions earlier; the largest
change d_m(r), each coordinate relative to the size of its own orbit (its largest value from the
axis, or from its mean position where amplitudes are measured about the mean; at least 1 % of the
largest coordinate's), is turned into an error
estimate d/(1 − ρ) with ρ the largest recent contraction ratio (a geometric tail bound, so a
slowly decaying transient is not mistaken for a steady state). The smallest period m whose
estimate falls below ``tol`` wins: m = 1 is synchronous, m ≥ 2 a subharmonic, accepted only if
it is the motion's own period (the changes over each divisor of m, 1 included, exceed
``subharmonic_threshold``) and the one-revolution change no longer converges. If none does within
``max_revolutions`` (quasi-periodic or chaotic motion, or just slow decay) the result says so
(``converged = False``) and still reports the last revolutions.

The full state (q, q̇/Ω) is not compared: without stiffness-proportional damping the shaft's
highest modes (measured on a new user's rotor with β = 0: 1e5 Hz modes, which Newmark's average
acceleration does not damp and shows just below the sampling Nyquist frequency, at 6.0 kHz)
ring on for thousands of revolutions, with displacements of 1e-9 of the orbit at the outputs
but velocities ω/Ω times larger: the state's change over two revolutions stayed at 3e-4 … 3e-3
through 1500 revolutions of a period-2 orbit whose outputs repeated to 5e-9.

The amplitude at a location is the maximum orbit radius √(v² + w²) over the period, evaluated
on the trigonometric interpolant of the samples (so it does not depend on where samples fall);
over a stretch that is not a whole period (each revolution of ``amplitude_history``, the last
revolutions of a motion that did not settle) that interpolant would wrap the stretch's end onto
its start and overshoot, so there a cubic spline through the samples, end point included, is
used instead (:func:`segment_amplitudes`). Amplitudes are measured from the axis for a rotor
that rests on it, else from the orbit's mean position (:func:`rotordesign.statics.rests_on_axis`,
as harmonic balance does); ``SteadyState.means`` holds that mean. A run without a given start
begins at the static equilibrium, at rest.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from rotordesign.integrate.newmark import Newmark
from rotordesign.system import SecondOrderSystem


@dataclass(frozen=True)
class SteadyStateOptions:
    steps_per_revolution: int = 128
    tol: float = 1e-5  # estimated error of the watched motion, relative to the orbit size
    min_revolutions: int = 3
    max_revolutions: int = 400
    max_period: int = 4  # longest subharmonic period looked for [revolutions]
    keep_revolutions: int = 0  # revolutions of the trace kept (0: the detected period)
    subharmonic_threshold: float = 1e-3  # min relative change between revolutions of a subharmonic

    def __post_init__(self) -> None:
        if self.steps_per_revolution < 8 or self.max_period < 1 or self.max_revolutions < 2:
            raise ValueError(f"invalid steady-state options {self}")


@dataclass(frozen=True)
class SteadyState:
    speed: float  # [rad/s]
    converged: bool
    period: int  # revolutions per period (1 synchronous, ≥ 2 subharmonic); 0 if not converged
    revolutions: int  # revolutions integrated until detection (or the limit)
    error: float  # estimated error of the watched motion, relative to the orbit size
    t: np.ndarray  # (N,) sample times of the kept revolutions, from their start [s]
    y: np.ndarray  # (N, 2m) outputs at those times [m]
    amplitudes: np.ndarray  # (m,) max orbit radius per location over the period [m]
    amplitude_history: np.ndarray  # (revolutions, m) max radius in each revolution [m]
    q: np.ndarray = field(repr=False)  # final state (phase 0), to start the next speed from
    v: np.ndarray = field(repr=False)
    labels: tuple[str, ...] = ()
    # casing forces, when ``supports`` were given (rotordesign.forces.transmitted): per support
    force_names: tuple[str, ...] = ()
    forces: np.ndarray = field(default_factory=lambda: np.zeros(0))  # max |F| over the period [N]
    force_history: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))  # per revolution
    force_trace: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))  # (N, 2 s) like y
    element_forces: dict[str, float] = field(default_factory=dict)  # max |f| per element [N]
    measures: dict[str, float] = field(default_factory=dict)  # max ε (validity measure) [-]
    means: np.ndarray | None = None  # (m, 2) mean (v, w) over the period [m]; with a static load

    @property
    def rpm(self) -> float:
        return self.speed * 30 / np.pi


def orbit_amplitudes(y: np.ndarray, oversample: int = 8, about_mean: bool = False) -> np.ndarray:
    """Max radius per (v, w) pair of ``y`` (N, 2m), N uniform samples of whole periods, from the
    axis, or with ``about_mean`` from the mean position over those periods.

    The samples must not repeat the end point. Zero-padding the FFT gives the trigonometric
    interpolant on an ``oversample``-times finer grid. For even N the Nyquist bin is its own
    conjugate; padded it would count twice, so it is halved (the symmetric interpolant, which
    passes through the samples).
    """
    n = y.shape[0]
    spec = np.fft.rfft(y, axis=0)
    if about_mean:
        spec[0] = 0.0
    if n % 2 == 0 and oversample > 1:
        spec[-1] *= 0.5
    fine = np.fft.irfft(spec, n=oversample * n, axis=0) * oversample
    r = np.hypot(fine[:, 0::2], fine[:, 1::2])
    return r.max(axis=0)


def segment_amplitudes(y: np.ndarray, oversample: int = 8, about_mean: bool = False) -> np.ndarray:
    """Max radius per (v, w) pair of ``y`` (N + 1, 2m): uniform samples of a stretch of motion
    that need not be periodic, its end point included (e.g. one revolution of a quasi-periodic
    motion), from the axis or with ``about_mean`` from the mean of the first N samples.

    :func:`orbit_amplitudes` would treat the stretch as one period of a periodic signal: where
    the end does not meet the start, its trigonometric interpolant overshoots (Gibbs) by a
    fraction of that mismatch — 9 % of the radius on the paper rotor's quasi-periodic motion
    at 4600 rpm. The not-a-knot cubic spline through the samples follows a smooth motion to
    O(Δt⁴) and needs no periodicity; it is evaluated on an ``oversample``-times finer grid.
    """
    from scipy.interpolate import CubicSpline

    n = y.shape[0] - 1
    if n < 3:
        raise ValueError(f"a stretch needs at least 4 samples, got {n + 1}")
    if about_mean:
        y = y - y[:-1].mean(axis=0)
    fine = CubicSpline(np.arange(n + 1), y, axis=0)(np.linspace(0, n, oversample * n + 1))
    r = np.hypot(fine[:, 0::2], fine[:, 1::2])
    return r.max(axis=0)


def linearised_start(system: SecondOrderSystem, speed: float) -> tuple[np.ndarray, np.ndarray]:
    """Phase-0 state (q, q̇) of the harmonic response linearised about the static equilibrium
    (q₀, 0) (:func:`rotordesign.statics.static_equilibrium`; q₀ = 0 without a static load).

    The nonlinear forces enter through their Jacobians there (the centred SFD is a linear
    damper −π k_s/(2C) q̇; a cubic spring adds nothing at q₀ = 0). A good start that shortens the
    transient; falls back to rest at q₀ if it leaves the model (ε ≥ 1).
    """
    from rotordesign.statics import static_equilibrium

    n, k = system.n_dof, system.n_local
    system = system.at_speed(speed)  # bearings tabulated over speed: frozen at this one
    M, K = sp.csc_matrix(system.M), sp.csc_matrix(system.K)
    Cv = sp.csc_matrix(system.damping(speed))
    rest = static_equilibrium(system, speed)
    if k:
        u0 = np.asarray(system.placement).T @ rest
        _, ju, jv = system.local_force(u0, np.zeros(k))
        B = sp.csc_matrix(system.placement)
        K = K - B @ sp.csc_matrix(np.asarray(ju)) @ B.T
        Cv = Cv - B @ sp.csc_matrix(np.asarray(jv)) @ B.T
    fc, fs = system.excitation.amplitude(speed)
    Q = spla.spsolve((K - speed**2 * M + 1j * speed * Cv).tocsc(), fc - 1j * fs)
    q0, v0 = rest + Q.real, -speed * Q.imag  # q(t) = q₀ + Re(Q e^{iΩt})
    measures = system.measures(q0)
    if any(np.max(m) >= 0.9 for m in measures.values()):
        return rest, np.zeros(n)
    return q0, v0


def steady_state(
    system: SecondOrderSystem,
    speed: float,
    outputs: np.ndarray,
    integrator=None,
    options: SteadyStateOptions | None = None,
    q0: np.ndarray | None = None,
    v0: np.ndarray | None = None,
    labels: tuple[str, ...] | None = None,
    supports: tuple = (),
) -> SteadyState:
    """March revolution by revolution from (q0, v0) at phase 0 until the motion is periodic
    (default start: at rest in the static equilibrium).

    ``supports`` (:class:`rotordesign.forces.transmitted.Support`): also the force each puts on
    the casing, sampled at every step (its history, per-revolution maximum and period maximum);
    the amplitudes and the detection are the same with or without."""
    from rotordesign.statics import rests_on_axis, static_equilibrium

    opt = options or SteadyStateOptions()
    integrator = integrator or Newmark()
    n = system.n_dof
    q0 = static_equilibrium(system, speed) if q0 is None else q0
    v0 = np.zeros(n) if v0 is None else v0
    about_mean = not rests_on_axis(system)
    nsteps, period_T = opt.steps_per_revolution, 2 * np.pi / speed
    dt = period_T / nsteps
    depth = max(opt.max_period, opt.keep_revolutions)
    m_out = outputs.shape[1]
    watched = np.hstack([outputs, system.placement, *(s.placement for s in supports)])
    if not watched.shape[1]:  # nothing to watch: every displacement DOF
        watched = np.eye(n)
    recent: deque = deque(maxlen=opt.max_period + 1)  # (samples, size) of the watched motion
    orbits: deque = deque(maxlen=depth)
    changes = {m: [] for m in range(1, opt.max_period + 1)}
    history, best = [], (np.inf, 0)
    loads = _SupportLoads(supports, watched.shape[1], speed, depth)
    state = integrator.init(system, speed, q0, v0, 0.0)
    for rev in range(1, opt.max_revolutions + 1):
        if supports:
            state, y = integrator.march(state, dt, nsteps, loads.outputs(watched), velocities=True)
            y = loads.record(y)
        else:
            state, y = integrator.march(state, dt, nsteps, watched)
        recent.append((y[:-1], _size(y[:-1], about_mean)))
        y = y[:, :m_out]
        orbits.append(y[:-1])
        end = y[-1:]  # the revolution's end point: the next one's start
        history.append(segment_amplitudes(y, about_mean=about_mean))  # one rev: not periodic
        for m in changes:
            if len(recent) > m:
                changes[m].append(_change(recent, m))
        best = _detect(changes, rev, opt)
        if best[0] < opt.tol and rev >= opt.min_revolutions:
            break
    error, period = best
    converged = bool(error < opt.tol)
    keep = max(opt.keep_revolutions, period if converged else opt.max_period)
    keep = min(keep, len(orbits))
    y_kept = np.concatenate(list(orbits)[-keep:], axis=0)
    amp_rev = period if converged else keep
    last = np.concatenate(list(orbits)[-amp_rev:], axis=0)
    if converged:  # whole periods: the trigonometric interpolant is exact
        amplitudes = orbit_amplitudes(last, about_mean=about_mean)
    else:  # the last revolutions of an unsettled motion do not close
        amplitudes = segment_amplitudes(np.concatenate([last, end]), about_mean=about_mean)
    means = last.mean(axis=0).reshape(-1, 2) if about_mean else None
    return SteadyState(
        speed=float(speed),
        converged=converged,
        period=period if converged else 0,
        revolutions=rev,
        error=float(error),
        t=np.arange(keep * nsteps) * dt,
        y=y_kept,
        amplitudes=amplitudes,
        amplitude_history=np.array(history),
        q=state.q.copy(),
        v=state.v.copy(),
        labels=tuple(labels or ()),
        **loads.result(amp_rev, keep, converged),
        means=means,
    )


class _SupportLoads:
    """Casing forces at the supports along a steady-state run, revolution by revolution."""

    def __init__(self, supports, n_outputs: int, speed: float, depth: int):
        self.supports, self.m, self.speed = tuple(supports), n_outputs, speed
        self.B = np.hstack([s.placement for s in self.supports]) if self.supports else None
        self.revs: deque = deque(maxlen=depth)  # (N, 2s) force samples of the last revolutions
        self.elements: deque = deque(maxlen=depth)  # {element: (N, 2) force} of the same
        self.end: tuple = ()  # (forces, {element: force}) at the last revolution's end point
        self.measures: deque = deque(maxlen=depth)  # {element: max ε} of the same
        self.history: list[np.ndarray] = []

    def outputs(self, outputs: np.ndarray) -> np.ndarray:
        return np.hstack([outputs, self.B])

    def record(self, y: np.ndarray) -> np.ndarray:
        """Forces from one revolution's samples (y = [q outputs, support q, their q̇]); returns
        the requested outputs' part of y."""
        m, s2 = self.m, self.B.shape[1]
        u_all, v_all = y[:, m : m + s2], y[:, 2 * m + s2 :]  # the end point included
        F, elem, meas = [], {}, {}
        for j, sup in enumerate(self.supports):
            u, v = u_all[:, 2 * j : 2 * j + 2].T, v_all[:, 2 * j : 2 * j + 2].T
            F.append(sup.casing_force(u, v, self.speed).T)
            elem.update({n: f.T for n, f in sup.element_forces(u, v).items()})
            meas.update(sup.measures(u[:, :-1]))
        F = np.hstack(F)
        self.revs.append(F[:-1])
        self.elements.append({n: f[:-1] for n, f in elem.items()})
        self.end = (F[-1:], {n: f[-1:] for n, f in elem.items()})
        self.measures.append(meas)
        self.history.append(segment_amplitudes(F))  # one revolution: not periodic
        return y[:, :m]

    def result(self, amp_rev: int, keep: int, periodic: bool) -> dict:
        """The period's maxima (``periodic``: ``amp_rev`` revolutions are whole periods),
        else the maxima over the last ``amp_rev`` revolutions (see :func:`segment_amplitudes`)."""
        if not self.supports:
            return {}

        def largest(samples: list[np.ndarray], end: np.ndarray) -> np.ndarray:
            stretch = np.concatenate(samples, axis=0)
            if periodic:
                return orbit_amplitudes(stretch)
            return segment_amplitudes(np.concatenate([stretch, end]))

        period = list(self.revs)[-amp_rev:]
        names, elems = list(self.elements[-1]), list(self.elements)[-amp_rev:]
        return {
            "force_names": tuple(s.name for s in self.supports),
            "forces": largest(period, self.end[0]),
            "force_history": np.array(self.history),
            "force_trace": np.concatenate(list(self.revs)[-keep:], axis=0),
            "element_forces": {
                n: float(largest([e[n] for e in elems], self.end[1][n])[0]) for n in names
            },
            "measures": {
                n: max(m[n] for m in list(self.measures)[-amp_rev:]) for n in self.measures[-1]
            },
        }


LOCAL_FLOOR = 1e-2  # a watched coordinate is judged against at least this × the largest


def _size(y: np.ndarray, about_mean: bool) -> np.ndarray:
    """Size of one revolution's watched motion y (N, c), per coordinate: its largest value,
    from the axis or (``about_mean``) from the revolution's mean position, as the amplitudes are
    measured — each coordinate relative to its own orbit, so a small one (a stiff support's
    displacement, its casing force) settles as well as the largest (judged against the largest,
    a support with a quarter of the force was left 6e-4 off at tol = 1e-4).

    Floored at ``LOCAL_FLOOR`` times the largest coordinate's size (a coordinate near a node of
    the motion is judged against the motion, not against its own round-off) and at √ε times the
    largest displacement from the axis: a rotor held still off the axis (no excitation) has no
    orbit to be relative to, only round-off about its position."""
    far = np.abs(y).max(axis=0, initial=0.0)
    own = np.abs(y - y.mean(axis=0)).max(axis=0, initial=0.0) if about_mean else far
    floor = max(LOCAL_FLOOR * float(own.max(initial=0.0)),
                np.sqrt(np.finfo(float).eps) * float(far.max(initial=0.0)) if about_mean else 0.0,
                1e-300)  # fmt: skip
    return np.maximum(own, floor)


def _change(recent: deque, m: int) -> float:
    """Largest change of the watched displacements sample by sample between the last revolution
    and the one m earlier, each coordinate relative to the larger of its two revolutions' sizes
    (:func:`_size`; symmetric, so a period-2 motion's d₁ does not alternate)."""
    (y1, s1), (y0, s0) = recent[-1], recent[-1 - m]
    return float((np.abs(y1 - y0).max(axis=0, initial=0.0) / np.maximum(s1, s0)).max(initial=0.0))


def _detect(changes: dict[int, list[float]], rev: int, opt: SteadyStateOptions):
    """(error estimate, period) of the smallest period whose tail bound is below tol (a
    subharmonic one only if :func:`_subharmonic`)."""
    best = (np.inf, 0)
    for m, d in changes.items():
        if len(d) < 2 * m + 1:
            continue
        # contraction per m revolutions, the worst of the last three: robust to beating
        ratios = [d[-1 - j] / max(d[-1 - j - m], 1e-300) for j in range(min(3, len(d) - m))]
        rho = min(max(ratios), 0.99)
        err = d[-1] / (1 - rho)
        if m > 1 and not _subharmonic(changes, m, opt.subharmonic_threshold):
            continue
        if err < opt.tol:
            return err, m
        if err < best[0]:
            best = (err, m)
    return best


def _subharmonic(changes: dict[int, list[float]], m: int, threshold: float) -> bool:
    """The motion's own period is m revolutions, not a divisor of it, and it no longer converges.

    Of a period-m motion each k-revolution change d_k is itself m-periodic, not constant
    (period 3: d₁ = |A − B|, |B − C|, |C − A|). A shorter period k dividing m (a period-2 motion
    is 4-periodic too) shows as every d_k of the last m revolutions below ``threshold``; each of
    the last three d₁ is compared with the one m revolutions earlier, which a decaying transient
    that happens to be nearly m-periodic does not match.
    """
    d1 = changes[1]
    if len(d1) < m + 3:
        return False
    if any(max(changes[k][-m:]) < threshold for k in range(1, m) if m % k == 0):
        return False
    ratios = np.array(d1[-3:]) / np.array(d1[-3 - m : -m])
    return bool(np.all(np.abs(ratios - 1.0) < 0.05))
