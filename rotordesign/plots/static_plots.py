"""Where the journals sit: mean position of a statically loaded rotor's orbits against speed.

Functions of results only; x in rpm.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from rotordesign.units import RPM


def plot_mean_position(
    result, eps_rest: dict[str, float], rest: dict[str, np.ndarray], title: str = ""
) -> Figure:
    """ε of each SFD's mean journal position along an HB branch (the film's lift) with its value
    at rest and the largest ε over the orbit; below, how far each location's mean position has
    moved from its rest position ``rest[name]`` = (v, w) [m], in µm. Stable stretches solid,
    unstable dashed, as in every branch figure; the ε over the orbit is the thinner, paler line
    (a new user read its dashes as instability)."""
    from rotordesign.plots.branches import _runs

    fig = Figure(figsize=(8, 6.4), layout="constrained")
    ax_eps, ax_pos = fig.subplots(2, 1, sharex=True)
    rpm = result.speeds * RPM
    stable = np.asarray(result.stable, dtype=bool)
    if not getattr(result, "stability_evaluated", True):
        stable = np.ones_like(stable)  # not judged: drawn solid, as the FRC figure does

    def draw(ax, y, colour, label, **style):
        for i, j, ok in _runs(stable):
            ax.plot(rpm[i:j], y[i:j], "-" if ok else "--", color=colour, **style,
                    label=label if i == 0 else None)  # fmt: skip

    for j, name in enumerate(result.eps_names):
        c = f"C{j}"
        draw(ax_eps, result.eps_mean[:, j], c, f"{name}: mean position", lw=1.5)
        draw(ax_eps, result.eps[:, j], c, f"{name}: max over the orbit", lw=0.9, alpha=0.5)
        if name in eps_rest:
            ax_eps.axhline(eps_rest[name], color=c, ls=":", lw=1.0, label=f"{name}: at rest")
    if not stable.all():
        ax_eps.plot([], [], "k--", lw=1.0, label="unstable")
    ax_eps.set_ylabel("eccentricity ratio ε [-]")
    ax_eps.set_ylim(0, 1)
    ax_eps.legend(fontsize=8)
    ax_eps.grid(alpha=0.3)
    for j, name in enumerate(result.locations):
        shift = (result.means[:, j] - np.asarray(rest.get(name, (0.0, 0.0)))) * 1e6
        draw(ax_pos, shift[:, 0], f"C{2 * j}", f"{name}: v", lw=1.4)
        draw(ax_pos, shift[:, 1], f"C{2 * j + 1}", f"{name}: w", lw=1.4)
    ax_pos.set_xlabel("spin speed [rpm]")
    ax_pos.set_ylabel("mean position − rest position [µm]")
    ax_pos.legend(fontsize=8, ncol=2)
    ax_pos.grid(alpha=0.3)
    if title:
        ax_eps.set_title(f"{title}: mean journal position over the HB orbit")
    return fig
