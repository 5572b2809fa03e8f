"""Campbell diagram and mode shapes. Functions of results only; x in rpm, frequencies in Hz.

Branch colour = whirl (forward blue, backward red, mixed grey); a branch is solid where the mode
is stable (ζ ≥ 0) and dashed where it is unstable. The 1× line is dotted; forward critical
speeds are circled on it. Below the frequencies, the log decrement of each branch over speed,
with the stability limit δ = 0 and API 617's δ = 0.1 marked.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib.figure import Figure  # object API: no pyplot state, no backend change

LOG_DEC_AXIS_MAX = 5.0  # ζ ≈ 0.62: heavier damping is beyond any stability question
WHIRL_COLOURS = {"forward": "C0", "backward": "C3", "mixed": "0.5"}


HEAVY_ZETA = 0.5  # a branch this damped (near its overdamped pair) is drawn faded: no resonance


def _runs(flags: np.ndarray):
    """(start, stop, value) of the runs of equal values, each run reaching the next's first
    point (a continuous line)."""
    start = 0
    for i in range(1, len(flags) + 1):
        if i == len(flags) or flags[i] != flags[start]:
            yield start, min(i + 1, len(flags)), flags[start]
            start = i


def plot_campbell(
    result, critical: Sequence = (), title: str = "", operating_rpm: tuple | None = None
) -> Figure:
    """``result``: :class:`rotordesign.analyses.modal.CampbellResult`; ``critical``: its
    :class:`CriticalSpeed` list; ``operating_rpm``: the operating range, shaded."""
    fig = Figure(figsize=(8, 7.4), layout="constrained")
    ax, low = fig.subplots(2, 1, sharex=True, height_ratios=(2.2, 1))
    if operating_rpm is not None:
        for a in (ax, low):
            a.axvspan(*operating_rpm, color="0.85", alpha=0.6, lw=0, zorder=0)
        ax.fill_between([], [], color="0.85", alpha=0.6, lw=0, label="operating range")
    rpm = result.rpm
    log_dec = result.log_dec
    # per point: 0 stable, 1 unstable (dashed), 2 heavily damped (faded: it makes no peak)
    kinds = np.where(
        result.damping_ratio < 0, 1, np.where(result.damping_ratio >= HEAVY_ZETA, 2, 0)
    )
    styles = {0: ("-", 1.4, 1.0), 1: ("--", 1.4, 1.0), 2: ("-", 0.9, 0.35)}
    for b, whirl in enumerate(result.branch_whirl):
        colour = WHIRL_COLOURS.get(whirl, "0.5")
        for i, j, kind in _runs(kinds[:, b]):
            style, lw, alpha = styles[int(kind)]
            ax.plot(rpm[i:j], result.hz[i:j, b], style, color=colour, lw=lw, alpha=alpha)
            low.plot(rpm[i:j], log_dec[i:j, b], style, color=colour, lw=lw - 0.2, alpha=alpha)
    ax.plot(rpm, rpm / 60, ":", color="k", lw=1.2, label="1× (synchronous)")
    for c in critical:
        ax.plot(c.rpm, c.hz, "o", ms=7, mfc="none", mec="k")
        ax.annotate(f"{c.rpm:.0f} rpm", (c.rpm, c.hz), xytext=(6, -12),
                    textcoords="offset points", fontsize=8)  # fmt: skip
    for whirl, colour in WHIRL_COLOURS.items():
        if whirl in result.branch_whirl:
            ax.plot([], [], "-", color=colour, label=f"{whirl} whirl")
    if np.any(result.damping_ratio < 0):
        ax.plot([], [], "k--", label="unstable (ζ < 0)")
    if np.any(result.damping_ratio >= HEAVY_ZETA):
        ax.plot([], [], "k-", lw=0.9, alpha=0.35, label=f"heavily damped (ζ ≥ {HEAVY_ZETA:g})")
    if critical:
        ax.plot([], [], "o", mfc="none", mec="k", label="forward critical speed")
    ax.set_xlim(rpm[0], rpm[-1])
    ax.set_ylim(0, 1.05 * float(np.nanmax(result.hz)))
    ax.set_ylabel("natural frequency (damped) [Hz]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    low.axhline(0.0, color="k", lw=0.9)
    low.axhline(0.1, color="k", lw=0.8, ls=":")
    low.annotate("δ = 0.1 (API 617)", (rpm[-1], 0.1), xytext=(-4, 3), textcoords="offset points",
                 ha="right", fontsize=7)  # fmt: skip
    finite = log_dec[np.isfinite(log_dec)]
    top = max(0.2, 1.1 * float(finite.max(initial=0.0)))
    if top > LOG_DEC_AXIS_MAX:  # a mode just out of its overdamped pair has δ → ∞
        top = LOG_DEC_AXIS_MAX
        low.annotate(f"δ > {LOG_DEC_AXIS_MAX:g} not shown", (rpm[0], top), xytext=(4, -10),
                     textcoords="offset points", fontsize=7)  # fmt: skip
    low.set_ylim(min(-0.05, 1.1 * float(finite.min(initial=0.0))), top)
    low.set_xlabel("spin speed [rpm]")
    low.set_ylabel("log decrement δ [-]")
    low.grid(True, alpha=0.3)
    if title:
        ax.set_title(title)
    return fig


def plot_mode_shapes(
    x: np.ndarray,
    shapes: Sequence[tuple[str, np.ndarray]],
    supports: Sequence[tuple[str, float]] = (),
    masses: Sequence[tuple[str, float]] = (),
    title: str = "",
) -> Figure:
    """Deflection lines (normalised, signed) along the shaft; supports ▲ and masses │ marked and
    named."""
    ax = Figure(figsize=(8, 4.5), layout="constrained").subplots()
    for k, (label, y) in enumerate(shapes):
        ax.plot(x, y, "-", color=f"C{k}", lw=1.6, label=label)
    ax.axhline(0.0, color="k", lw=0.8)
    for name, pos in supports:
        ax.plot(pos, 0.0, "^", color="k", ms=9)
        ax.annotate(name, (pos, 0.0), xytext=(0, -16), textcoords="offset points",
                    ha="center", fontsize=7)  # fmt: skip
    for _, pos in masses:
        ax.axvline(pos, color="0.7", lw=0.8, zorder=0)
    if masses:  # named along the top edge, where no curve or legend covers them
        top = ax.secondary_xaxis("top")
        top.set_xticks([pos for _, pos in masses], [name for name, _ in masses], fontsize=7,
                       rotation=90)  # fmt: skip
        top.tick_params(length=3, pad=1)
    ax.set_xlabel("axial position x [m]")
    ax.set_ylabel("normalised deflection [-]")
    ax.set_ylim(-1.15, 1.15)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    if title:
        ax.set_title(title)
    return ax.figure
