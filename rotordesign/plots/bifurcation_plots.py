"""The figures of the bifurcation picture: the time-domain bifurcation diagram (Poincaré samples
over the HB branches) and the waterfall of the time runs' spectra.

Functions of results only (no solver imports); speeds in rpm, amplitudes in µm, frequencies in Hz.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from matplotlib.figure import Figure  # object API: no pyplot state, no backend change

from rotordesign.plots.branches import _runs
from rotordesign.units import RPM

# what the section coordinate is (rotordesign.analyses.poincare.coordinate)
COORDINATE_LABEL = {"v": "displacement v", "radius": "orbit radius"}
SWEEP_STYLE = {"up": {"marker": ".", "color": "C0"}, "down": {"marker": "x", "color": "C3"}}


def plot_bifurcation_diagram(
    samples: Mapping[str, tuple[np.ndarray, Sequence[np.ndarray]]],
    curves: Sequence = (),
    location: str = "",
    title: str = "",
    coordinate: str = "v",
) -> Figure:
    """Once-per-revolution samples of the section ``coordinate`` ("v" or "radius") against
    speed, per sweep direction (``samples[d] = (rpm, [samples [m] per speed])``), over the HB
    branches in the same coordinate (``curves``:
    :class:`~rotordesign.analyses.poincare.SectionCurve`; periodic ones stable solid /
    unstable dashed, one line per instant of a period-ν orbit; tori as the band of values on
    their section)."""
    ax = Figure(figsize=(8.5, 5.0), layout="constrained").subplots()
    for c in curves:
        rpm = c.speeds * RPM
        if c.kind == "torus":
            ax.fill(np.r_[rpm, rpm[::-1]], np.r_[c.values[:, 1], c.values[::-1, 0]] * 1e6,
                    color="0.4", alpha=0.2, lw=0)  # fmt: skip
            continue
        lw = 0.8 if c.period > 1 else 1.3
        for a, b, st in _runs(np.asarray(c.stable, dtype=bool)):
            for i in range(c.values.shape[1]):
                ax.plot(rpm[a:b], c.values[a:b, i] * 1e6, "-" if st else "--", color="0.25",
                        lw=lw)  # fmt: skip
    for d, (rpm, radii) in samples.items():
        style = SWEEP_STYLE.get(d, {"marker": ".", "color": "C2"})
        x = np.concatenate([np.full(len(r), s) for s, r in zip(rpm, radii, strict=True)])
        y = np.concatenate([np.asarray(r) for r in radii]) * 1e6
        ax.plot(x, y, ls="none", ms=3, alpha=0.8, label=f"Newmark sweep {d}: once per rev",
                **style)  # fmt: skip
    if curves:
        ax.plot([], [], "-", color="0.25", label="HB periodic, stable")
        ax.plot([], [], "--", color="0.25", label="HB periodic, unstable")
        if any(c.kind == "periodic" and c.period > 1 for c in curves):
            ax.plot([], [], "-", color="0.25", lw=0.8, label="HB period-k (one line per rev)")
        if any(c.kind == "torus" for c in curves):
            ax.fill([], [], color="0.4", alpha=0.2, lw=0, label="HB torus: on its section")
    ax.set_xlabel("spin speed [rpm]")
    ax.set_ylabel(f"{COORDINATE_LABEL.get(coordinate, coordinate)} at phase 0 of each revolution"
                  f"{f' at {location}' if location else ''} [µm]")  # fmt: skip
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title or "bifurcation diagram (Poincaré section, once per revolution)")
    return ax.figure


def plot_waterfall(
    rpm: np.ndarray,
    spectra: Sequence[tuple[np.ndarray, np.ndarray]],
    location: int = 0,
    name: str = "",
    title: str = "",
    orders: Sequence[float] = (0.5, 1.0, 2.0),
) -> Figure:
    """Cascade of the whirl spectra (forward f > 0, backward f < 0) of one location: one curve
    per speed, offset by its speed, heights scaled to the largest line; dotted lines at
    ``orders`` × the speed (½× marks a period doubling)."""
    ax = Figure(figsize=(8.5, 6.0), layout="constrained").subplots()
    top = max((float(np.max(a[:, location])) for _, a in spectra if a.size), default=1.0) or 1.0
    step = np.min(np.diff(rpm)) if len(rpm) > 1 else 1.0
    for s, (freq, amp) in zip(rpm, spectra, strict=True):
        ax.plot(freq, s + 2.5 * step * amp[:, location] / top, color="C0", lw=0.7)
    fmax = max((float(np.max(np.abs(f))) for f, _ in spectra if f.size), default=1.0)
    ax.set_xlim(-fmax, fmax)
    ends = sorted(sign * order * rpm[-1] / 60 for order in orders
                  for sign in ((1, -1) if order == 1.0 else (1,)))  # fmt: skip
    ax.figure.draw_without_rendering()  # the axes' final width: a label's width in Hz
    width = 24.0 / (ax.get_window_extent().width * 72.0 / ax.figure.dpi) * 2 * fmax
    tier, last = 0, -np.inf
    for x in ends:  # labels above the lines' top ends, a tier higher where two would touch
        ax.plot(x * np.asarray(rpm) / rpm[-1], rpm, ":", color="0.5", lw=0.8)
        tier = tier + 1 if x - last < width else 0
        last = x
        ax.annotate(f"{x * 60 / rpm[-1]:g}×", (x, rpm[-1]), xytext=(0, 3 + 9 * tier),
                    textcoords="offset points", ha="center", va="bottom", fontsize=7,
                    color="0.4")  # fmt: skip
    ax.annotate(f"curve height: {2.5 * step:g} rpm = {top * 1e6:.3g} µm (the largest line)",
                (0.01, 0.01), xycoords="axes fraction", fontsize=7, color="0.3")  # fmt: skip
    ax.set_xlabel("frequency [Hz] (forward whirl > 0, backward < 0)")
    ax.set_ylabel("spin speed [rpm] (each spectrum drawn at its speed)")
    ax.grid(True, alpha=0.3)
    ax.set_title(title or f"waterfall of the whirl spectrum{f' at {name}' if name else ''}")
    return ax.figure
