"""Stepped speed sweeps: each speed starts from the previous speed's steady state.

Public API::

    up = stepped_sweep(system, speeds, outputs, direction="up", integrator=Newmark(),
                       options=SteadyStateOptions(), labels=("support1",), start="linear",
                       show_progress=False)                  # -> SweepResult
    down = stepped_sweep(..., direction="down")

This is the paper's way of exposing hysteresis: sweeping up keeps the rotor on the branch it is
on until that branch ends (a fold), then it jumps; sweeping down does the same from the other
side, so in a bistable band the two sweeps differ. The state handed on is the phase-0 state
(q, q̇) of the last revolution, which is also phase 0 of the new speed's excitation. ``start``
picks the first speed's initial state: ``"linear"`` (harmonic response linearised about the
static equilibrium, :func:`~rotordesign.integrate.steady_state.linearised_start`) or ``"rest"``
(at the static equilibrium, :func:`rotordesign.statics.static_equilibrium`).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from rotordesign.integrate.spectrum import whirl_spectrum
from rotordesign.integrate.steady_state import (
    SteadyStateOptions,
    linearised_start,
    steady_state,
)
from rotordesign.progress import progress
from rotordesign.statics import static_equilibrium
from rotordesign.system import SecondOrderSystem


@dataclass(frozen=True)
class SweepResult:
    direction: str  # "up" | "down"
    speeds: np.ndarray  # (n,) [rad/s], in sweep order
    amplitudes: np.ndarray  # (n, m) max orbit radius per location [m]
    revolutions: np.ndarray  # (n,) revolutions each speed took
    converged: np.ndarray  # (n,) bool: a periodic state was detected
    periods: np.ndarray  # (n,) detected period [revolutions]; 0 where not converged
    labels: tuple[str, ...] = ()
    # with ``supports``: the force on the casing per support, each element's own force [N]
    # (max over the period) and each SFD's max ε, per speed (columns named by the tuples)
    force_names: tuple[str, ...] = ()
    forces: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))  # (n, s)
    element_names: tuple[str, ...] = ()
    element_forces: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))  # (n, e)
    measure_names: tuple[str, ...] = ()
    measures: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))  # (n, m)
    # with ``poincare`` revolutions kept: per speed, the once-per-revolution samples (phase 0
    # of the excitation) of the last revolutions, (revolutions × 2m) [m], and the whirl
    # spectrum of those revolutions (frequencies [Hz], amplitudes (n_f × m) [m])
    poincare: tuple[np.ndarray, ...] = ()
    spectra: tuple[tuple[np.ndarray, np.ndarray], ...] = ()

    @property
    def rpm(self) -> np.ndarray:
        """The speeds [rpm], to a micro-rpm: a grid given in rpm reads back as given (3420,
        not 3419.9999999999995 from the round trip through rad/s)."""
        return np.round(self.speeds * 30 / np.pi, 6)

    @property
    def hz(self) -> np.ndarray:
        return self.speeds / (2 * np.pi)

    def sorted(self) -> SweepResult:
        """The same points in ascending speed (for plotting up and down on one axis)."""
        i = np.argsort(self.speeds)
        rows = {f: getattr(self, f)[i] for f in ("speeds", "amplitudes", "revolutions",
                                                 "converged", "periods")}  # fmt: skip
        for f in ("forces", "element_forces", "measures"):
            v = getattr(self, f)
            rows[f] = v[i] if len(v) else v
        for f in ("poincare", "spectra"):  # per speed, tuples
            v = getattr(self, f)
            rows[f] = tuple(v[j] for j in i) if v else v
        return replace(self, **rows)


def stepped_sweep(
    system: SecondOrderSystem,
    speeds: np.ndarray,
    outputs: np.ndarray,
    direction: str = "up",
    integrator=None,
    options: SteadyStateOptions | None = None,
    labels: tuple[str, ...] | None = None,
    start: str = "linear",
    show_progress: bool = False,
    supports: tuple = (),
    poincare: int = 0,
) -> SweepResult:
    """Steady amplitude at each speed [rad/s], visiting them in ``direction`` order (and the
    forces on the casing at ``supports``, :mod:`rotordesign.forces.transmitted`).

    ``poincare`` > 0: per speed, once-per-revolution samples and a whirl spectrum (up to 4× the
    speed) in ``SweepResult.poincare`` / ``.spectra``: the time-domain bifurcation diagram and
    the waterfall. Of a motion that did not settle, the last ``poincare`` revolutions; of a
    periodic state, its detected period only (k samples for period k, the spectrum of that
    period repeated to about ``poincare`` revolutions): the revolutions kept before it are
    the transient, not the motion."""
    if direction not in ("up", "down"):
        raise ValueError(f"direction must be 'up' or 'down', got {direction!r}")
    if start not in ("linear", "rest"):
        raise ValueError(f"start must be 'linear' or 'rest', got {start!r}")
    order = np.sort(np.asarray(speeds, dtype=float))
    if direction == "down":
        order = order[::-1]
    if start == "linear":
        q, v = linearised_start(system, order[0])
    else:  # at rest: the static equilibrium
        q, v = static_equilibrium(system, order[0]), np.zeros(system.n_dof)
    options = options or SteadyStateOptions()
    if poincare:
        options = replace(options, keep_revolutions=max(options.keep_revolutions, poincare))
    rows, loads, strobes, spectra = [], [], [], []
    items = progress(order, len(order), f"sweep {direction}") if show_progress else order
    for speed in items:
        ss = steady_state(system, speed, outputs, integrator, options, q, v, labels, supports)
        # hand the phase-0 state on: phase 0 of the next speed's excitation too
        q, v = ss.q, ss.v
        rows.append((ss.amplitudes, ss.revolutions, ss.converged, ss.period))
        loads.append(ss)
        if poincare:
            n = options.steps_per_revolution
            y = ss.y
            if ss.converged:  # the steady motion is its last period: no transient samples
                y = np.tile(ss.y[-ss.period * n :], (max(1, poincare // ss.period), 1))
                strobes.append(ss.y[-ss.period * n :: n].copy())
            else:
                strobes.append(ss.y[::n].copy())
            dt = 2 * np.pi / speed / n
            spectra.append(whirl_spectrum(y, dt, 4 * speed / (2 * np.pi)))
    amps, revs, conv, per = zip(*rows, strict=True)
    last = loads[-1]
    return SweepResult(
        direction,
        order,
        np.array(amps),
        np.array(revs, dtype=int),
        np.array(conv, dtype=bool),
        np.array(per, dtype=int),
        tuple(labels or ()),
        last.force_names,
        np.array([ss.forces for ss in loads]).reshape(len(loads), -1),
        tuple(last.element_forces),
        np.array([list(ss.element_forces.values()) for ss in loads]).reshape(len(loads), -1),
        tuple(last.measures),
        np.array([list(ss.measures.values()) for ss in loads]).reshape(len(loads), -1),
        tuple(strobes),
        tuple(spectra),
    )
