"""Time-domain figures: time traces and orbits at chosen locations, stepped-sweep FRCs.

Functions of arrays only (object API, no pyplot state). Stepped-sweep points are all stable
(they are where a time integration settled), so both directions are solid lines; the direction
is told by the marker (▲ up, ▼ down).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from matplotlib.figure import Figure

from rotordesign.plots import case_colours

UM = 1e6  # m -> µm
FORCE_LABEL = ("force on the casing, max |F|", "N", 1.0)  # (label, unit, scale) of plot_sweep


def plot_time_response(
    t: np.ndarray,
    traces: Mapping[str, np.ndarray],
    clearances: Mapping[str, float] | None = None,
    title: str = "",
    centres: Mapping[str, tuple[float, float]] | None = None,
    forces: Mapping[str, np.ndarray] | None = None,
) -> Figure:
    """Per location one row: v(t), w(t) on the left, the orbit w against v on the right; with
    ``forces[support]`` ((N, 2) F_v, F_w [N]) a last row: |F(t)| on the casing per support.

    ``traces[name]`` is (N, 2) [m]; ``clearances[name]`` draws the SFD clearance circle, about
    ``centres[name]`` [m] (its housing centre; default the axis).
    """
    n = max(len(traces), 1) + (1 if forces else 0)
    fig = Figure(figsize=(10, 2.6 * n + 0.6), layout="constrained")
    axes = fig.subplots(n, 2, squeeze=False, width_ratios=[2.2, 1])
    if forces:
        ax_f, ax_fo = axes[-1]
        for k, (name, F) in enumerate(forces.items()):
            ax_f.plot(t * 1e3, np.hypot(F[:, 0], F[:, 1]), "-", lw=1.0, color=f"C{k}", label=name)
            ax_fo.plot(F[:, 0], F[:, 1], "-", lw=1.0, color=f"C{k}")
        ax_f.set_xlabel("time [ms]")
        ax_f.set_ylabel("force on the casing |F| [N]")
        ax_f.grid(True, alpha=0.3)
        ax_f.legend(fontsize=7, loc="upper right")
        ax_fo.set_aspect("equal", adjustable="datalim")
        ax_fo.set_xlabel("F_v [N]")
        ax_fo.set_ylabel("F_w [N]")
        ax_fo.grid(True, alpha=0.3)
    for row, (name, y) in enumerate(traces.items()):
        ax_t, ax_o = axes[row]
        ax_t.plot(t * 1e3, y[:, 0] * UM, "-", lw=1.0, label="v")
        ax_t.plot(t * 1e3, y[:, 1] * UM, "-", lw=1.0, label="w")
        ax_t.set_xlabel("time [ms]")
        ax_t.set_ylabel(f"{name} [µm]")
        ax_t.grid(True, alpha=0.3)
        ax_t.legend(fontsize=7, loc="upper right")
        ax_o.plot(y[:, 0] * UM, y[:, 1] * UM, "-", lw=1.0, color="C2")
        c = (clearances or {}).get(name)
        if c:
            th = np.linspace(0, 2 * np.pi, 181)
            cv, cw = (centres or {}).get(name) or (0.0, 0.0)
            ax_o.plot((cv + c * np.cos(th)) * UM, (cw + c * np.sin(th)) * UM, "-", lw=0.8,
                      color="0.5", label="clearance C")  # fmt: skip
            ax_o.legend(fontsize=7, loc="upper right")
        ax_o.set_aspect("equal", adjustable="datalim")
        ax_o.set_xlabel("v [µm]")
        ax_o.set_ylabel("w [µm]")
        ax_o.grid(True, alpha=0.3)
    if title:
        fig.suptitle(title)
    return fig


def plot_sweep(
    curves: Sequence[tuple[str, np.ndarray, np.ndarray]],
    location: str,
    title: str = "",
    quantity: tuple[str, str, float] = ("amplitude (max orbit radius)", "µm", UM),
) -> Figure:
    """Stepped-sweep FRCs at one location: (label, rpm, value [SI]) per curve; a label ending in
    "up"/"down" gets the matching marker. ``quantity``: (label, unit, scale) of the y axis
    (the amplitude in µm, or :data:`FORCE_LABEL`)."""
    name, unit, scale = quantity
    ax = Figure(figsize=(8, 4.8), layout="constrained").subplots()
    colours = case_colours(len(curves))
    for k, (label, rpm, amp) in enumerate(curves):
        marker = "^" if label.endswith("up") else "v" if label.endswith("down") else "o"
        ax.plot(rpm, np.asarray(amp) * scale, "-", marker=marker, ms=3.5, lw=1.2,
                color=colours[k], label=label)  # fmt: skip
    ax.set_xlabel("spin speed [rpm]")
    ax.set_ylabel(f"{name} at {location} [{unit}]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    if title:
        ax.set_title(title)
    return ax.figure
