"""Peak amplitude and peak speed near each linear critical speed, nonlinear vs linear.

The paper reports its SFD / cubic-support results as changes of the resonance peaks: "amplitude
−8.2 %", "2nd critical +1 Hz". This module reads the same numbers off an HB branch: the speed
range is cut into one window per forward critical speed of the linear rotor (boundaries halfway
between successive critical speeds), and in each window the largest amplitude of the nonlinear
branch is compared with the largest amplitude of the linear rotor (no SFD, no cubic force), per
output location. A peak on a window edge is flagged: there the response has no local maximum in
that window (e.g. a mode the location hardly sees), so its "shift" means little.

The nonlinear peak is taken over the stable points (what a slow sweep — the paper's Newmark
runs — can reach); the maximum over the whole branch (which may be an unstable backbone tip in
a bistable band) is reported beside it. Where stability was not evaluated (``stable`` is None)
the peak is taken over all points, and ``stable_only`` says so.
"""

from __future__ import annotations

import csv
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from rotordesign.model.config import RotorModel
from rotordesign.units import RPM


@dataclass(frozen=True)
class PeakChange:
    location: str
    order: int  # critical speed number (1, 2, 3, ...)
    critical_rpm: float  # undamped forward critical speed of the linear rotor
    window_rpm: tuple[float, float]
    linear_rpm: float
    linear_amplitude_m: float
    rpm: float  # nonlinear peak on the stable branch points
    amplitude_m: float
    branch_max_m: float  # max over all branch points in the window (stable or not)
    at_edge: bool  # the linear or nonlinear maximum sits on a window edge (no local peak)
    stable_only: bool = True  # False: stability not evaluated, ``rpm``/``amplitude_m`` over all

    @property
    def d_hz(self) -> float:
        return (self.rpm - self.linear_rpm) / 60.0

    @property
    def d_amplitude_pct(self) -> float:
        return 100.0 * (self.amplitude_m / self.linear_amplitude_m - 1.0)

    def as_dict(self) -> dict:
        d = asdict(self)
        d["window_rpm"] = list(self.window_rpm)
        d["d_hz"], d["d_amplitude_pct"] = self.d_hz, self.d_amplitude_pct
        return d


def windows(critical_rpm: list[float], speed_range_rpm: tuple[float, float]) -> list[tuple]:
    """(order, critical, lo, hi) for every critical speed inside the range [rpm]."""
    lo, hi = speed_range_rpm
    crit = sorted(critical_rpm)
    out = []
    for k, c in enumerate(crit):
        if not lo <= c <= hi:
            continue
        a = lo if k == 0 else max(lo, 0.5 * (crit[k - 1] + c))
        b = hi if k == len(crit) - 1 else min(hi, 0.5 * (c + crit[k + 1]))
        out.append((k + 1, c, a, b))
    return out


def window_max(rpm: np.ndarray, amp: np.ndarray, lo: float, hi: float) -> tuple[float, float, bool]:
    """(rpm, amplitude, on_edge) of the largest amplitude with lo ≤ rpm ≤ hi; a parabola
    through the neighbours refines an interior maximum (the grid is ≤ 25 rpm)."""
    idx = np.flatnonzero((rpm >= lo) & (rpm <= hi) & np.isfinite(amp))
    if idx.size == 0:
        return float("nan"), float("nan"), True
    inner = [j for j in idx[1:-1] if amp[j] >= amp[j - 1] and amp[j] >= amp[j + 1]]
    # the highest local maximum; a window without one (a flank) falls back to its edge value
    i = int(max(inner, key=lambda j: amp[j])) if inner else int(idx[np.argmax(amp[idx])])
    if not inner:
        return float(rpm[i]), float(amp[i]), True
    return (*refined_max(rpm, amp, i), False)


def refined_max(rpm: np.ndarray, amp: np.ndarray, i: int) -> tuple[float, float]:
    """(rpm, amplitude) of the maximum at sample ``i``: the vertex of the parabola through it and
    its two neighbours where they are finite, on either side and on one branch (not at a fold),
    else the sample itself. The one refinement of every peak the hb analysis reports."""
    if not (0 < i < len(rpm) - 1 and np.all(np.isfinite(amp[i - 1 : i + 2]))):
        return float(rpm[i]), float(amp[i])
    x, y = rpm[i - 1 : i + 2], amp[i - 1 : i + 2]
    if len(set(x)) < 3 or not (x[0] < x[1] < x[2] or x[0] > x[1] > x[2]):
        return float(rpm[i]), float(amp[i])  # at a fold: keep the sample
    if y[1] < y[0] or y[1] < y[2]:
        return float(rpm[i]), float(amp[i])  # not a local maximum (a range end's flank)
    c2, c1, c0 = np.polyfit(x, y, 2)
    if c2 >= 0:
        return float(rpm[i]), float(amp[i])
    xs = -c1 / (2 * c2)
    return float(xs), float(max(np.polyval([c2, c1, c0], xs), amp[i]))


def branch_max(rpm: np.ndarray, values: np.ndarray, ok: np.ndarray) -> tuple[float, float]:
    """(value, rpm) of the largest of ``values`` over the points where ``ok``, refined like every
    peak (:func:`refined_max`); (nan, nan) if no point is ok."""
    if not np.any(ok):
        return float("nan"), float("nan")
    v = np.where(ok, values, -np.inf)
    x, y = refined_max(np.asarray(rpm, dtype=float), v, int(np.argmax(v)))
    return y, x


@dataclass(frozen=True)
class LinearReference:
    critical_rpm: tuple[float, ...]
    rpm: np.ndarray
    amplitudes: dict[str, np.ndarray]  # location -> max orbit radius [m]


def linear_reference(
    model: RotorModel, locations: tuple[str, ...], speed_range_rpm: tuple[float, float],
    n_speeds: int = 601, n_critical: int = 1000,
) -> LinearReference:  # fmt: skip
    """Linear rotor (SFD and cubic forces left out) on a fine grid, and its critical speeds:
    every one in the range (the first three only put a rotor's 4th … 8th critical into the 3rd
    window, and paired the linear peak at 8725 rpm with the nonlinear one at 5709 rpm)."""
    from rotordesign.analyses.frequency_response import unbalance_response
    from rotordesign.analyses.modal import critical_speeds
    from rotordesign.model.assembly import assemble

    rotor = assemble(model)
    lo, hi = speed_range_rpm
    crit = critical_speeds(rotor, (0.8 * lo, 1.2 * hi), n=n_critical, damped=False)
    rpm = np.linspace(lo, hi, n_speeds)
    resp = unbalance_response(rotor, rpm / RPM)
    amps = {name: resp.amplitude(name) for name in locations}
    return LinearReference(tuple(c.rpm for c in crit), rpm, amps)


def compare(
    rpm: np.ndarray,
    amplitudes: dict[str, np.ndarray],
    stable: np.ndarray | None,
    ref: LinearReference,
) -> list[PeakChange]:
    """Peak changes per location and critical speed (``rpm``/``amplitudes``: the HB branch).

    ``stable``: per point, or None where stability was not evaluated (peaks over all points).
    """
    lo, hi = float(ref.rpm[0]), float(ref.rpm[-1])
    evaluated = stable is not None
    stable = np.asarray(stable, dtype=bool) if evaluated else np.ones(len(rpm), dtype=bool)
    out = []
    for name, amp in amplitudes.items():
        lin = ref.amplitudes[name]
        for order, crit, a, b in windows(list(ref.critical_rpm), (lo, hi)):
            lr, la, le = window_max(ref.rpm, lin, a, b)
            nr, na, ne = window_max(rpm, np.where(stable, amp, -np.inf), a, b)
            _, bmax, _ = window_max(rpm, amp, a, b)
            out.append(
                PeakChange(name, order, crit, (a, b), lr, la, nr, na, bmax, le or ne, evaluated)
            )
    return out


def write_csv(changes: list[PeakChange], path: Path) -> None:
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["location", "order", "critical_rpm", "window_lo_rpm", "window_hi_rpm",
                    "linear_rpm", "linear_amplitude_m", "peak_rpm", "peak_amplitude_m",
                    "branch_max_m", "d_hz", "d_amplitude_pct", "at_edge",
                    "stable_only"])  # fmt: skip
        for c in changes:
            w.writerow([c.location, c.order, f"{c.critical_rpm:.2f}", f"{c.window_rpm[0]:.1f}",
                        f"{c.window_rpm[1]:.1f}", f"{c.linear_rpm:.2f}",
                        f"{c.linear_amplitude_m:.6e}", f"{c.rpm:.2f}", f"{c.amplitude_m:.6e}",
                        f"{c.branch_max_m:.6e}", f"{c.d_hz:+.3f}", f"{c.d_amplitude_pct:+.3f}",
                        int(c.at_edge), int(c.stable_only)])  # fmt: skip


def format_table(changes: list[PeakChange]) -> list[str]:
    """One line per peak, for progress output."""
    return [
        f"{c.location} P{c.order}: linear {c.linear_amplitude_m * 1e6:.3f} µm @ "
        f"{c.linear_rpm:.0f} rpm -> {c.amplitude_m * 1e6:.3f} µm @ {c.rpm:.0f} rpm "
        f"({c.d_amplitude_pct:+.2f} %, {c.d_hz:+.2f} Hz){' [edge]' if c.at_edge else ''}"
        f"{'' if c.stable_only else ' [all points: stability not evaluated]'}"
        for c in changes
    ]
