"""Linear unbalance-response curves: amplitude (max orbit radius) in µm against speed in rpm.

Functions of arrays only. The linear response is unique and stable wherever the linear rotor is,
so curves are solid; peaks are circled and labelled.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from matplotlib.figure import Figure  # object API: no pyplot state, no backend change

from rotordesign.plots import case_colours


def plot_frc(
    rpm: np.ndarray,
    amplitudes: Mapping[str, np.ndarray],
    peaks: Mapping[str, Sequence] | None = None,
    title: str = "",
    log: bool = False,
    forces: Mapping[str, np.ndarray] | None = None,
    force_peaks: Mapping[str, Sequence[tuple[float, float]]] | None = None,
    phases: Mapping[str, np.ndarray] | None = None,
) -> Figure:
    """One curve per location; ``peaks[name]`` are objects with ``rpm`` and ``amplitude`` [m];
    ``forces[support]`` [N]: a panel below with the force on the casing at each support, drawn
    through ``force_peaks[support]`` = [(rpm, force [N])] (the forces at the refined peaks);
    ``phases[name]`` [deg] (a linear response): a phase panel under the amplitudes, the Bode
    plot's lower half (unwrapped: the phase falls by 180° through each resonance)."""
    rows = 1 + bool(forces) + bool(phases)
    fig = Figure(figsize=(8, 4.8 + 2.8 * (rows - 1)), layout="constrained")
    axes = list(np.atleast_1d(fig.subplots(rows, 1, sharex=True)))
    ax = axes[0]
    if phases:
        ax_p = axes[1]
        for k, (name, ph) in enumerate(phases.items()):
            ax_p.plot(rpm, np.degrees(np.unwrap(np.radians(ph))), "-", color=f"C{k}", lw=1.2,
                      label=name)  # fmt: skip
        ax_p.set_ylabel("phase of v [deg]")
        ax_p.set_xlabel("" if forces else "spin speed [rpm]")
        ax_p.grid(True, alpha=0.3)
    if forces:
        ax_f = axes[-1]
        for k, (name, f) in enumerate(forces.items()):
            x, y = with_peaks(rpm, f, (force_peaks or {}).get(name, ()))
            ax_f.plot(x, y, "-", color=f"C{k}", lw=1.5, label=name)
        if log:
            ax_f.set_yscale("log")
            ax_f.set_ylim(bottom=_log_floor(ax_f, forces, 1.0))
        ax_f.set_xlabel("spin speed [rpm]")
        ax_f.set_ylabel("force on the casing, max |F| [N]")
        ax_f.grid(True, alpha=0.3)
        ax_f.legend(fontsize=8)
    labels = []
    for k, (name, amp) in enumerate(amplitudes.items()):
        found = [(p.rpm, p.amplitude) for p in (peaks or {}).get(name, ())]
        x, y = with_peaks(rpm, amp, found)  # the curve through its refined peaks
        ax.plot(x, y * 1e6, "-", color=f"C{k}", lw=1.5, label=name)
        for p in (peaks or {}).get(name, ()):
            ax.plot(p.rpm, p.amplitude * 1e6, "o", ms=6, mfc="none", color=f"C{k}")
            labels.append((p.rpm, p.amplitude * 1e6, f"{p.amplitude * 1e6:.3g} µm\n"
                           f"{p.rpm:.0f} rpm", f"C{k}"))  # fmt: skip
    if log:
        ax.set_yscale("log")
        ax.set_ylim(bottom=_log_floor(ax, amplitudes, 1e6))
    ax.set_xlim(float(rpm[0]), float(rpm[-1]))
    ax.set_xlabel("" if rows > 1 else "spin speed [rpm]")
    ax.set_ylabel("amplitude (max orbit radius) [µm]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    if title:
        ax.set_title(title)
    _annotate_apart(ax, labels)  # last: placed in the axes as finally laid out
    return ax.figure


LABEL_BOX = (58.0, 19.0)  # a two-line peak label at fontsize 7 [points]: width, height


def _annotate_apart(ax, labels) -> None:
    """Peak labels (x, y, text, colour) beside their markers, apart from each other and inside
    the axes: each takes the first free place of right of its marker, then one label height
    lower, higher, two lower, … and then the same left of it (five curves peaking at one speed
    stacked their labels below the axes)."""
    if not labels:
        return
    if ax.get_yscale() == "linear":  # room above the highest peak for its label
        lo, hi = ax.get_ylim()
        ax.set_ylim(lo, hi + 0.12 * (hi - lo))
    ax.figure.draw_without_rendering()  # the layout engine's final axes box and limits
    to_points = 72.0 / ax.figure.dpi
    (x0, y0), (x1, y1) = (np.asarray(c) * to_points for c in ax.get_window_extent().get_points())
    placed: list[tuple[float, float]] = []  # lower-left corners [points, display]
    w, h = LABEL_BOX
    rows = [4.0 + sign * k * h for k in range(8) for sign in ((1,) if k == 0 else (-1, 1))]
    for x, y, text, colour in sorted(labels, key=lambda item: -item[1]):
        px, py = (v * to_points for v in ax.transData.transform((x, y)))
        spots = [(dx, dy) for dx in (5.0, -5.0 - w) for dy in rows]
        inside = [
            (dx, dy)
            for dx, dy in spots
            if x0 <= px + dx and px + dx + w <= x1 and y0 <= py + dy and py + dy + h <= y1
        ]
        free = [
            (dx, dy)
            for dx, dy in inside
            if not any(abs(px + dx - a) < w and abs(py + dy - b) < h for a, b in placed)
        ]
        dx, dy = (free or inside or spots)[0]
        placed.append((px + dx, py + dy))
        note = ax.annotate(text, (x, y), xytext=(dx, dy), textcoords="offset points",
                           fontsize=7, color=colour, va="bottom")  # fmt: skip
        note.set_in_layout(False)  # placed inside the axes: must not make the layout move them


def _log_floor(ax, curves: Mapping[str, np.ndarray], scale: float) -> float:
    """Lower limit of a log axis: four decades below the largest value (a response from rest
    starts at zero, which would pull the axis down to round-off)."""
    top = max((float(np.nanmax(c)) for c in curves.values() if len(c)), default=1.0) * scale
    low = ax.get_ylim()[0]
    return max(low, 1e-4 * top) if top > 0 else low


def with_peaks(rpm, amp, peaks: Sequence[tuple[float, float]]) -> tuple[np.ndarray, np.ndarray]:
    """The sampled curve (rpm, amplitude) with the refined peaks (rpm, amplitude) inserted in
    speed order: a sharp resonance between two grid speeds is drawn to its true height instead
    of cut off at the grid (the peak marker then sits on the curve, not above it)."""
    x, y = np.asarray(rpm, dtype=float), np.asarray(amp, dtype=float)
    inside = [(r, a) for r, a in peaks if x[0] < r < x[-1] and np.isfinite(a)]
    if not inside:
        return x, y
    px, py = (np.array(v, dtype=float) for v in zip(*inside, strict=True))
    xs, ys = np.concatenate([x, px]), np.concatenate([y, py])
    order = np.argsort(xs, kind="stable")
    return xs[order], ys[order]


def plot_overlay(curves: Sequence[tuple], location: str, title: str = "") -> Figure:
    """Several cases' curves (label, rpm, amplitude [m][, peaks [(rpm, amplitude [m])]]) at one
    location; each curve is drawn through its refined peaks (:func:`with_peaks`)."""
    ax = Figure(figsize=(8, 4.8), layout="constrained").subplots()
    colours = case_colours(len(curves))
    for k, (label, rpm, amp, *rest) in enumerate(curves):
        x, y = with_peaks(rpm, amp, rest[0] if rest else ())
        ax.plot(x, y * 1e6, "-", color=colours[k], lw=1.4, label=label)
    if title:
        ax.set_title(title)
    ax.set_xlabel("spin speed [rpm]")
    ax.set_ylabel(f"amplitude at {location} (max orbit radius) [µm]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return ax.figure
