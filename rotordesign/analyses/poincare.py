"""The time-domain bifurcation diagram of the ``sweep`` analysis, and the HB branches drawn on it.

A steady motion sampled once per revolution, at phase 0 of the excitation (a Poincaré section),
gives one point per speed for a period-1 orbit, k points for a period-k orbit and a closed curve
(a cloud of points in one coordinate) for a quasi-periodic one. The coordinate is the
displacement v at the section (``"v"``, the classical choice: the two points of a symmetric
period doubling, z(0) and z(T) = −z(0), differ in v but not in radius) or the orbit radius
√(v² + w²) there (``"radius"``: for the circular orbits of an isotropic rotor, the HB
amplitude). The HB branches are put into the same coordinate from their solutions: a period-ν
orbit (base frequency Ω/ν) at the ν instants 0, T, …, (ν − 1)T; a torus on its section θ₁ = 0
(all θ₂), drawn as the band between the least and largest value there.

Writes ``poincare.csv`` (direction, rpm, revolution, per location v, w, radius at the section
[m]); the figures are :mod:`rotordesign.plots.bifurcation_plots`'.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rotordesign.units import RPM

COORDINATES = ("v", "radius")


def coordinate(q: np.ndarray, kind: str) -> np.ndarray:
    """The section coordinate of (…, 2) displacements (v, w) of one location."""
    if kind == "v":
        return q[..., 0]
    if kind == "radius":
        return np.hypot(q[..., 0], q[..., 1])
    raise ValueError(f"coordinate must be one of {COORDINATES}, got {kind!r}")


@dataclass(frozen=True)
class SectionCurve:
    """An HB branch in the Poincaré coordinate: speeds [rad/s] and values (points × ν) [m], or
    for a torus the (min, max) value on its section (points × 2)."""

    label: str
    speeds: np.ndarray
    values: np.ndarray
    stable: np.ndarray  # per point (all False for a torus: not computed)
    kind: str  # "periodic" or "torus"
    period: int = 1


def periodic_section(hb, frc_result, placement, label: str, kind: str = "v") -> SectionCurve:
    """The coordinate at t = 0, T, …, (ν − 1)T of every point of an HB branch (ν its period)."""
    nu = frc_result.period
    tau = 2 * np.pi * np.arange(nu) / nu  # base angle of Ω/ν at t = iT
    out = np.zeros((len(frc_result.speeds), nu))
    for i, (x, w) in enumerate(zip(frc_result.states, frc_result.speeds, strict=True)):
        ph = hb.response(x, w, placement)  # (H+1, m) phasors of the base harmonics
        h = np.arange(ph.shape[0])[:, None]
        out[i] = coordinate(np.real(np.exp(1j * h * tau[None, :]).T @ ph), kind)  # (ν, m) in
    return SectionCurve(label, frc_result.speeds, out, frc_result.stable, "periodic", nu)


def torus_section(tb, torus, placement, label: str, kind: str = "v", n: int = 96) -> SectionCurve:
    """(min, max) of the coordinate on the section θ₁ = 0 of each point of a torus branch."""
    theta2 = 2 * np.pi * np.arange(n) / n
    E = tb.basis.matrix(np.zeros(n), theta2)
    out = np.zeros((len(torus.speeds), 2))
    for i, (x, w) in enumerate(zip(torus.states, torus.speeds, strict=True)):
        ph = tb.response(x, w, placement)
        coef = np.concatenate(
            [ph[:1].real, np.stack([ph[1:].real, -ph[1:].imag], 1).reshape(-1, ph.shape[1])]
        )
        r = coordinate(E @ coef, kind)
        out[i] = r.min(), r.max()
    return SectionCurve(label, torus.speeds, out, np.zeros(len(torus.speeds), bool), "torus")


def hb_sections(system, hb_options, speed_range, placements: dict, progress, kind: str = "v"):
    """Trace the HB branches (periodic, crossing, sub-harmonic, tori) over ``speed_range``
    [rad/s] with the hb analysis's options and put each into the Poincaré coordinate at each
    location: {location: [SectionCurve]}."""
    from rotordesign.analyses import hb_bifurcations
    from rotordesign.continuation import Settings
    from rotordesign.hb import HarmonicBalance, frc
    from rotordesign.hb.torus import TorusBalance

    o = hb_options
    span = (speed_range[1] - speed_range[0]) * RPM
    settings = Settings(step=o.step, step_max=o.step_max, max_dlam=o.max_step_rpm / span)
    hb = HarmonicBalance(system, o.n_harmonics, o.n_time or None)
    result = frc(system, speed_range, placements, o.n_harmonics, o.n_time or None, settings,
                 o.stability, o.eps_limit, crossing=o.crossing, hb=hb)  # fmt: skip
    search = hb_bifurcations.BranchSearch(o.subharmonic, o.quasiperiodic, o.torus_harmonics,
                                          o.isolas, o.isola_time_runs, o.harmonic_tol)  # fmt: skip
    result, report = hb_bifurcations.extend(hb, result, speed_range, placements, settings,
                                       o.stability, o.eps_limit, search)  # fmt: skip
    all_branches = hb_bifurcations.branches(result)
    progress(f"sweep (HB): H = {o.n_harmonics}, {len(all_branches)} periodic branches "
             f"({sum(len(c.speeds) for _, c in all_branches)} points), "
             f"{len(result.quasiperiodic)} quasi-periodic")  # fmt: skip
    for line in hb_bifurcations.progress_lines(result, report):
        progress(f"sweep (HB): {line}")
    hbs = {1: hb, **{c.period: _hb_of(system, c, hb) for c in result.subharmonic}}
    tb = TorusBalance(system, o.torus_harmonics) if result.quasiperiodic else None
    out = {}
    for name, P in placements.items():
        curves = [periodic_section(hbs[c.period], c, P, label, kind)
                  for label, c in hb_bifurcations.branches(result)]  # fmt: skip
        curves += [torus_section(tb, t, P, f"torus{k}", kind)
                   for k, t in enumerate(result.quasiperiodic, 1) if len(t.speeds)]  # fmt: skip
        out[name] = curves
    return out, result


def _hb_of(system, curve, hb1):
    """The sub-harmonic HB a period-ν branch was traced on: its states' basis, and ν × the
    samples of the period-1 HB ``hb1`` (each switch doubles both, see
    :func:`~rotordesign.hb.subharmonic.switch_at_period_doubling`)."""
    from rotordesign.hb.subharmonic import SubharmonicBalance

    n_harmonics = (curve.states.shape[1] // system.n_local - 1) // 2
    return SubharmonicBalance(system, curve.period, n_harmonics, curve.period * hb1.basis.n_time)


def write_csv(path: Path, sweeps: dict, labels) -> None:
    """One row per once-per-revolution sample: direction, rpm, revolution, per location v, w
    and the radius at the section [m]."""
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["direction", "rpm", "revolution"]
                   + [f"{n}_{c}_m" for n in labels for c in ("v", "w", "radius")])  # fmt: skip
        for d, s in sweeps.items():
            for i, samples in enumerate(s.poincare):
                for r, row in enumerate(samples):
                    vals = []
                    for j in range(len(labels)):
                        v, ww = row[2 * j], row[2 * j + 1]
                        vals += [f"{v:.8g}", f"{ww:.8g}", f"{np.hypot(v, ww):.8g}"]
                    w.writerow([d, f"{s.rpm[i]:.6g}", r] + vals)


def motion_kinds(s) -> list[str]:
    """Per speed of a sweep: "period-k" (a detected period), or "not periodic" (quasi-periodic
    or chaotic, or a transient still decaying: the samples do not repeat within the run)."""
    return [f"period-{p}" if c else "not periodic"
            for p, c in zip(s.periods, s.converged, strict=True)]  # fmt: skip


def secondary_lines(s, location: int, rel: float = 1e-2) -> list[float | None]:
    """Per speed, the strongest line [Hz] of the whirl spectrum that is not a multiple of the
    speed (within 1 % of it), or None: the quasi-periodic motion's second frequency (negative:
    a backward whirl)."""
    from rotordesign.integrate.spectrum import lines

    out = []
    for w, (freq, amp) in zip(s.speeds, s.spectra, strict=True):
        f0 = w / (2 * np.pi)
        found = None
        for f, _ in lines(freq, amp[:, location], rel):
            order = f / f0
            if abs(order - round(order)) > 0.01:
                found = f
                break
        out.append(found)
    return out
