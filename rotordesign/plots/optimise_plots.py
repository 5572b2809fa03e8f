"""Figures of the optimise analysis: FRCs before/after the optimum, Ipopt history.

Functions of results only; x in rpm, y in µm; stable solid, unstable dashed (via plot_frc).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib.figure import Figure

from rotordesign.plots.branches import plot_frc


def plot_before_after(before, after, nodes: Sequence[str], name: str = "", linear=None) -> Figure:
    """One panel per objective node: the baseline FRC (grey), the optimal design's FRC and, given
    ``linear = (speeds [rad/s], {node: amplitude [m]})``, the rotor without SFD/cubic elements."""
    fig = Figure(figsize=(8, 3.2 * len(nodes)), layout="constrained")
    axes = np.atleast_1d(fig.subplots(len(nodes), 1, squeeze=False)[:, 0])
    for ax, node in zip(axes, nodes, strict=True):
        plot_frc(before, [node], ax=ax, label_prefix="baseline ", color="0.55", annotate=False)
        plot_frc(after, [node], ax=ax, label_prefix="optimum ", color="C3", annotate=False)
        if linear is not None:
            top = 1.3e6 * max(before.amplitude(node).max(), after.amplitude(node).max())
            lin = linear[1][node] * 1e6
            clipped = " (clipped)" if lin.max() > top else ""
            ax.plot(linear[0] * 30 / np.pi, lin, ":", color="k", lw=1.0,
                    label=f"linear (no SFD/cubic) {node}{clipped}")  # fmt: skip
            ax.set_ylim(0, max(top, 1.05 * lin.max()) if not clipped else top)
            ax.legend(fontsize=8)
        ax.set_title(f"{name}: amplitude at {node}, before / after optimisation")
    return fig


def plot_history(results) -> Figure:
    """Ipopt objective and primal infeasibility per iteration, one line per start."""
    fig = Figure(figsize=(8, 5), layout="constrained")
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    for k, r in enumerate(results):
        it = [h["iter"] for h in r.history]
        ax1.plot(it, [h["objective"] for h in r.history], "o-", ms=3, label=f"start {k + 1}")
        ax2.semilogy(it, [max(h["inf_pr"], 1e-16) for h in r.history], "o-", ms=3)
    ax1.set_ylabel("objective: max peak / baseline peak [-]")
    ax2.set_ylabel("constraint violation [-]")
    ax2.set_xlabel("Ipopt iteration")
    ax1.grid(True, alpha=0.3)
    ax2.grid(True, alpha=0.3)
    ax1.legend(fontsize=8)
    return fig
