"""Frequency-response curves from HB continuation: stable solid, unstable dashed, points marked.

Functions of results only (no solver imports); x in rpm. One drawing routine serves every
quantity along a branch — the amplitude [µm], the force on the casing [N], ε — through a
:class:`Quantity` (label, unit, scale); the transmitted-force FRC is the amplitude FRC's
drawing with the force as its y values, so folds and stability are marked the same way.

Special points are drawn by the marker functions in ``MARKERS`` (one per kind: folds, branch
points, ε-limit stops, period doublings, Neimark–Sacker points), each
``(ax, result, rpm, y, colour) -> None``; a new kind is one function added there, and its legend
entry one line in ``LEGEND``. The branches found beside the traced one are drawn with it:
crossing and isolated branches thinner, sub-harmonic ones thinner still, tori as radius bands.
Fold labels are placed last (:func:`finish`), once the axis limits are known, so they sit inside
the axes and clear of the frame.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np
from matplotlib.figure import Figure  # object API: no pyplot state, no backend change

from rotordesign.plots import case_colours
from rotordesign.units import RPM


@dataclass(frozen=True)
class Quantity:
    """What a branch plot shows on its y axis: ``values(result, name)`` in SI, times ``scale``."""

    label: str
    unit: str
    scale: float = 1.0
    values: Callable | None = None  # (result, name) -> array; default result.amplitude(name)

    def of(self, result, name: str) -> np.ndarray:
        v = self.values(result, name) if self.values else result.amplitude(name)
        return np.asarray(v) * self.scale

    @property
    def axis_label(self) -> str:
        return f"{self.label} [{self.unit}]" if self.unit else self.label


AMPLITUDE = Quantity("amplitude (max orbit radius)", "µm", 1e6)
FORCE = Quantity("force on the casing, max |F|", "N")


def _runs(flags: np.ndarray):
    """(start, stop) index pairs of constant stability, each run sharing its end point."""
    start = 0
    for i in range(1, len(flags) + 1):
        if i == len(flags) or flags[i] != flags[start]:
            yield start, min(i + 1, len(flags)), bool(flags[start])
            start = i


def _label(prefix: str | None, text: str) -> str | None:
    return None if prefix is None else f"{prefix}{text}"


# --- markers of special points, one function per kind --------------------------------------------
def mark_branch_points(ax, result, rpm, y, colour) -> None:
    """Where another branch crosses: an x where it was located (rotordesign.bifurcations), or
    mid-bracket for a result read back from CSV (no bifurcations kept)."""
    located = [b for b in getattr(result, "bifurcations", ()) if b.kind == "branch point"]
    if located:
        _mark_located(ax, located, rpm, y, colour, "x", ms=6)
        return
    for i in result.branch_point_indices():
        ax.plot(0.5 * (rpm[i - 1] + rpm[i]), 0.5 * (y[i - 1] + y[i]), "x", ms=6, color=colour)


def mark_period_doublings(ax, result, rpm, y, colour) -> None:
    """Period doublings (a real Floquet multiplier through −1): an open triangle."""
    located = [b for b in getattr(result, "bifurcations", ()) if b.kind == "period doubling"]
    _mark_located(ax, located, rpm, y, colour, "^", ms=7, mfc="none", mew=1.3)


def mark_neimark_sacker(ax, result, rpm, y, colour) -> None:
    """Neimark–Sacker points (a complex multiplier pair through the unit circle): an open
    diamond."""
    located = [b for b in getattr(result, "bifurcations", ()) if b.kind == "Neimark-Sacker"]
    _mark_located(ax, located, rpm, y, colour, "D", ms=6, mfc="none", mew=1.3)


def _mark_located(ax, bifurcations, rpm, y, colour, marker, **style) -> None:
    """A marker at each located bifurcation: at its speed, on the curve between the branch
    points either side of it (whatever the quantity drawn)."""
    for b in bifurcations:
        i = int(np.clip(b.index, 1, len(rpm) - 1))
        a, c = rpm[i - 1], rpm[i]
        s = float(np.clip((b.speed * RPM - a) / (c - a), 0, 1)) if c != a else 0.0
        ax.plot(b.speed * RPM, y[i - 1] + s * (y[i] - y[i - 1]), marker, color=colour, **style)


def draw_tori(ax, result, name: str, colour) -> None:
    """Each quasi-periodic branch (``result.quasiperiodic``) at location ``name`` as the band
    between the least and the largest orbit radius over the torus, its upper edge dash-dotted
    (along the branch, so a branch turning in speed is drawn right)."""
    for t in getattr(result, "quasiperiodic", ()):
        if name not in t.locations or not len(t.speeds):
            continue
        j = t.locations.index(name)
        rpm, lo, hi = t.speeds * RPM, t.radius_min[:, j] * 1e6, t.radius_max[:, j] * 1e6
        ax.fill(np.r_[rpm, rpm[::-1]], np.r_[hi, lo[::-1]], color=colour, alpha=0.15, lw=0)
        ax.plot(rpm, hi, "-.", color=colour, lw=0.9)


def mark_folds(ax, result, rpm, y, colour) -> None:
    """Folds: an open circle (a crossing branch meeting the one it crosses is its x instead)."""
    for f in result.folds:
        if f.kind != "branch point":
            ax.plot(f.speed * RPM, y[f.index], "o", ms=5, mfc="none", color=colour)


def mark_eps_stop(ax, result, rpm, y, colour) -> None:
    """A branch stopped at the ε limit: an open square on its last point."""
    if getattr(result, "status", "") == "STOPPED" and len(rpm):
        ax.plot(rpm[-1], y[-1], "s", ms=6, mfc="none", color=colour)


MARKERS: list = [mark_branch_points, mark_folds, mark_eps_stop, mark_period_doublings,
                 mark_neimark_sacker]  # fmt: skip


def _everything(r) -> tuple:
    """A result and every branch drawn with it."""
    return (r, *getattr(r, "crossing", ()), *getattr(r, "isolas", ()),
            *getattr(r, "subharmonic", ()))  # fmt: skip


def _has(kind: str):
    return lambda r: any(b.kind == kind for c in _everything(r)
                         for b in getattr(c, "bifurcations", ()))  # fmt: skip


# legend proxies: (kind, whether the result has it, matplotlib style)
LEGEND: list = [
    ("fold", lambda r: any(f.kind != "branch point" for c in (r, *getattr(r, "crossing", ()))
                           for f in c.folds),
     {"ls": "none", "marker": "o", "mfc": "none", "color": "k"}),
    ("branch point", lambda r: bool(getattr(r, "branch_points", ())),
     {"ls": "none", "marker": "x", "color": "k"}),
    ("stopped at the ε limit",
     lambda r: any(c.status == "STOPPED" for c in (r, *getattr(r, "crossing", ()))),
     {"ls": "none", "marker": "s", "mfc": "none", "color": "k"}),
    ("period doubling (μ = −1)", _has("period doubling"),
     {"ls": "none", "marker": "^", "mfc": "none", "color": "k"}),
    ("Neimark–Sacker (complex μ pair)", _has("Neimark-Sacker"),
     {"ls": "none", "marker": "D", "mfc": "none", "color": "k"}),
]  # fmt: skip


def _request_jump_labels(ax, result, rpm, y, scale) -> None:
    """Arrow from each fold to where a sweep lands and a text label, and the label of an ε-limit
    stop, placed by :func:`finish`."""
    pending = ax.__dict__.setdefault("_rotordesign_labels", {})
    for f in result.folds:
        key = (round(f.speed * RPM, 1), round(float(y[f.index]), 3), f.kind)
        if np.isfinite(f.landing) and key not in pending:  # one per jump (mirror halves)
            x0, y0 = f.speed * RPM, float(y[f.index])
            ax.annotate("", xy=(x0, f.landing * scale), xytext=(x0, y0),
                        arrowprops={"arrowstyle": "->", "color": "0.3", "ls": ":"})  # fmt: skip
            pending[key] = (x0, y0, f"{f.kind} (sweep {f.sweep})\n{x0:.0f} rpm", f.sweep)
    if getattr(result, "status", "") == "STOPPED" and len(rpm):  # where the ε limit ended it
        pending[("stop", round(rpm[-1], 1))] = (float(rpm[-1]), float(y[-1]), "ε limit", "up")


def plot_frc(result, locations: Sequence[str] | None = None, ax=None, title: str = "",
             label_prefix: str | None = "", color=None, annotate: bool = True,
             width: float = 1.0, quantity: Quantity = AMPLITUDE):  # fmt: skip
    """Draw ``quantity`` along the branch of ``result`` (an :class:`rotordesign.hb.FRC`) for each
    location, with the branches crossing it at branch points (``result.crossing``) in thinner
    lines; ``width`` scales the line widths, ``label_prefix=None`` leaves the curves out of the
    legend, ``annotate`` draws the jump arrows and their labels."""
    if ax is None:
        ax = Figure(figsize=(8, 4.8), layout="constrained").subplots()
    _draw(ax, result, locations, label_prefix, color, annotate, width, quantity)
    ax.set_xlabel("spin speed [rpm]")
    ax.set_ylabel(quantity.axis_label)
    ax.grid(True, alpha=0.3)
    _style_legend(ax, result, label_prefix)
    if title:
        ax.set_title(title)
    finish(ax)
    return ax.figure


def _draw(ax, result, locations, label_prefix, color, annotate, width, quantity) -> None:
    rpm, stable = result.speeds * RPM, np.asarray(result.stable, dtype=bool)
    evaluated = getattr(result, "stability_evaluated", True)
    for j, name in enumerate(locations or result.locations):
        y = quantity.of(result, name)
        c = color or f"C{j}"
        if not evaluated:  # neither stable nor unstable: its own style, said in the legend
            ax.plot(rpm, y, "-.", color=c, lw=1.4 * width,
                    label=_label(label_prefix, f"{name} (stability not evaluated)"))  # fmt: skip
        for a, b, st in _runs(stable) if evaluated else ():
            lw = (1.6 if st else 1.2) * width
            ax.plot(rpm[a:b], y[a:b], "-" if st else "--", color=c, lw=lw,
                    label=_label(label_prefix, name) if a == 0 else None)  # fmt: skip
        for mark in MARKERS:
            mark(ax, result, rpm, y, c)
        if quantity is AMPLITUDE:  # the tori's envelope is a radius
            draw_tori(ax, result, name, c)
        if annotate and j == 0:
            _request_jump_labels(ax, result, rpm, y, quantity.scale)
    for other in (*getattr(result, "crossing", ()), *getattr(result, "isolas", ())):
        _draw(ax, other, locations, None, color, annotate, 0.6, quantity)  # thinner
    for other in getattr(result, "subharmonic", ()):  # period-k orbits: thinner still
        _draw(ax, other, locations, None, color, False, 0.45, quantity)


def _style_legend(ax, result, label_prefix) -> None:
    labels = ax.get_legend_handles_labels()[1]
    if "stable" not in labels:  # once per axes
        ax.plot([], [], "k-", label="stable")
        ax.plot([], [], "k--", label="unstable")
    for kind, present, style in LEGEND:
        if present(result) and kind not in labels:
            ax.plot([], [], label=kind, **style)
    if getattr(result, "crossing", ()) and label_prefix is not None:
        ax.plot([], [], "k-", lw=1.0, label=f"{label_prefix}crossing branches (thin)")
    if getattr(result, "isolas", ()) and label_prefix is not None:
        ax.plot([], [], "k-", lw=1.0, label=f"{label_prefix}isolated branches (thin)")
    for k in sorted({c.period for c in getattr(result, "subharmonic", ())}):
        if label_prefix is not None:
            ax.plot([], [], "k-", lw=0.7, label=f"{label_prefix}period-{k} orbits (thinnest)")
    torus = "quasi-periodic (torus HB): radius min–max"
    if any(len(t.speeds) for t in getattr(result, "quasiperiodic", ())) and torus not in labels:
        ax.fill([], [], color="k", alpha=0.15, lw=0, label=torus)
    legend(ax)


def legend(ax, **kwargs) -> None:
    """The legend with the curves first and the style keys (stable, fold, ...) after them."""
    keys = {"stable", "unstable", *(kind for kind, _, _ in LEGEND)}
    handles, labels = ax.get_legend_handles_labels()
    order = sorted(range(len(labels)), key=lambda i: labels[i] in keys)
    kwargs = {"fontsize": 8, "loc": "best", **kwargs}  # best: clear of the curves and labels
    ax._rotordesign_legend = kwargs  # finish() redraws it once the fold labels are placed
    ax.legend([handles[i] for i in order], [labels[i] for i in order], **kwargs)


def finish(ax, headroom: float = 0.08) -> None:
    """Place the pending fold labels inside the axes and apart: a sweep-up fold's label to the
    right of its point, a sweep-down fold's to the left (the two folds of a bistable band then
    label away from each other), turned inwards within a quarter of the axes' width of an edge,
    and kept off the top and bottom frame. Safe to call again."""
    for text in ax.__dict__.get("_rotordesign_texts", []):
        text.remove()
    pending = ax.__dict__.get("_rotordesign_labels", {})
    if not pending:
        ax._rotordesign_texts = []
        return
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    if ax.get_yscale() == "linear" and ax.__dict__.get("_rotordesign_ylim") != (y0, y1):
        ax.set_ylim(y0, y1 + headroom * (y1 - y0))  # room for the labels of points near the top
        ax._rotordesign_ylim = ax.get_ylim()
    texts = []
    for x, y, text, sweep in pending.values():
        at = (x - x0) / (x1 - x0)
        right = at < 0.25 or (sweep == "up" and at <= 0.75)
        height = _fraction(ax, y)
        va = "top" if height > 0.85 else "bottom" if height < 0.15 else "center"
        texts.append(
            ax.annotate(
                text,
                xy=(x, y),
                xytext=(8 if right else -8, 0),
                textcoords="offset points",
                fontsize=8,
                ha="left" if right else "right",
                va=va,
                annotation_clip=True,
                bbox={"boxstyle": "round,pad=0.2", "fc": "white", "ec": "none", "alpha": 0.8},
            )  # fmt: skip
        )
    ax._rotordesign_texts = texts
    if "_rotordesign_legend" in ax.__dict__:
        legend(ax, **ax._rotordesign_legend)


def _fraction(ax, y: float) -> float:
    """Where y sits between the bottom (0) and the top (1) of the axes."""
    lo, hi = ax.get_ylim()
    if ax.get_yscale() == "log":
        return (np.log(max(y, 1e-300)) - np.log(lo)) / (np.log(hi) - np.log(lo))
    return (y - lo) / (hi - lo)


# --- the linear reference, without letting it set the scale --------------------------------------
def draw_reference(ax, rpm: np.ndarray, values: np.ndarray, label: str | None,
                   log: bool = False, style: str = ":", color="k", margin: float = 1.15,
                   unit: str = "µm") -> bool:  # fmt: skip
    """A reference curve (e.g. the linear rotor without SFD) that does not set the y axis: on
    a linear axis the limits stay those of what was drawn before (the nonlinear branches, with
    ``margin``), the reference is clipped there and its legend entry (``label``; None: none)
    gives its peak; on a log axis (``log``) all of it is shown. Returns whether it was clipped."""
    values = np.asarray(values, dtype=float)
    if log:
        ax.set_yscale("log")
        ax.plot(rpm, values, style, color=color, lw=1.0, label=label, gid="reference")
        ax.relim()
        ax.autoscale(enable=True, axis="y")
        return False
    top = _data_top(ax) * margin
    clipped = bool(values.max() > top)
    if clipped and label is not None:
        i = int(np.argmax(values))
        label += f" (clipped; peak {values[i]:.3g} {unit} at {rpm[i]:.0f} rpm)"
    ax.plot(rpm, values, style, color=color, lw=1.0, label=label, gid="reference")
    refs = max(np.max(ln.get_ydata()) for ln in ax.get_lines() if ln.get_gid() == "reference")
    ax.set_ylim(0.0, top if refs > top else max(top, margin * refs))
    return clipped


def _data_top(ax) -> float:
    """Top of what is drawn on ``ax`` apart from references."""
    tops = [np.nanmax(np.asarray(line.get_ydata(), dtype=float)) for line in ax.get_lines()
            if len(line.get_ydata()) and line.get_gid() != "reference"]  # fmt: skip
    return max(tops, default=1.0) or 1.0


# --- figures -------------------------------------------------------------------------------------
def plot_overlay(curves: Sequence[tuple[str, object]], location: str, title: str = "",
                 quantity: Quantity = AMPLITUDE):  # fmt: skip
    """Several FRCs (label, result) at one location, e.g. one per SFD clearance."""
    fig = Figure(figsize=(8, 4.8), layout="constrained")
    ax = fig.subplots()
    colours = case_colours(len(curves))
    for i, (label, result) in enumerate(curves):
        plot_frc(result, [location], ax=ax, label_prefix=f"{label}: ", color=colours[i],
                 annotate=False, quantity=quantity)  # fmt: skip
    ax.set_title(title or f"FRC at {location}")
    return fig


def with_values(result, names: Sequence[str], values: np.ndarray, crossing: Sequence = ()):
    """``result`` (an FRC) with other per-point values in place of its amplitudes (columns
    ``names``), e.g. the forces on the casing; ``crossing``: the same for each crossing branch."""
    return replace(
        result,
        locations=tuple(names),
        amplitudes=np.asarray(values, dtype=float).reshape(len(result.speeds), len(names)),
        crossing=tuple(crossing),
        isolas=(), subharmonic=(), quasiperiodic=(),  # their values are not these
    )  # fmt: skip


def plot_eps(ax, result, limit: float | None = None) -> None:
    """ε over the period against speed per SFD (stable solid, unstable dashed, folds marked, the
    crossing branches thin) with the limit the branch was traced to drawn."""
    if not result.eps_names:
        return
    eps = with_values(result, result.eps_names, result.eps,
                      [with_values(c, c.eps_names, c.eps) for c in result.crossing])  # fmt: skip
    _draw(ax, eps, None, "", None, False, 1.0, Quantity("ε", ""))
    if limit is not None:
        ax.axhline(limit, color="C3", lw=1.0, ls="-.", label=f"ε limit {limit:g}")
    ax.set_ylim(0.0, max(1.0, 1.05 * float(np.nanmax(result.eps))))
    ax.set_xlabel("spin speed [rpm]")
    ax.set_ylabel("max ε = e/C [-]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")


def plot_frc_panels(result, forces=None, title: str = "", eps_limit: float | None = None,
                    reference=None, log: bool = False):  # fmt: skip
    """The HB figure of one case: amplitude FRC, transmitted-force FRC (``forces``: the result
    with the casing forces as values, :func:`with_values`) and ε per SFD, sharing the speed
    axis. ``reference = (rpm, {location: amplitude [m]}, label)`` draws the linear rotor without
    letting it set the amplitude axis (see :func:`draw_reference`)."""
    rows = [("amplitude", 3.0)] + ([("force", 3.0)] if forces is not None else [])
    rows += [("eps", 1.8)] if result.eps_names else []
    fig = Figure(figsize=(10, 0.6 + sum(h for _, h in rows)), layout="constrained")
    axes = fig.subplots(len(rows), 1, sharex=True, height_ratios=[h for _, h in rows],
                        squeeze=False)[:, 0]  # fmt: skip
    panel = dict(zip((name for name, _ in rows), axes, strict=True))
    ax = panel["amplitude"]
    plot_frc(result, ax=ax)
    if reference is not None:  # one legend entry for all the dotted reference curves
        rpm, amps, label = reference
        clipped = [draw_reference(ax, rpm, amps[n] * 1e6, None, log=log, color=f"C{j}")
                   for j, n in enumerate(result.locations)]  # fmt: skip
        label += ", dotted"
        if any(clipped):
            top = max(amps[n].max() for n in result.locations) * 1e6
            label += f"\n(clipped; up to {top:.3g} µm)"
        ax.plot([], [], ":", color="k", lw=1.0, label=label)
    if forces is not None:
        plot_frc(forces, ax=panel["force"], annotate=False, quantity=FORCE)
    if "eps" in panel:
        plot_eps(panel["eps"], result, eps_limit)
    for a in axes:  # legends beside the panels: clear of the curves and of the fold labels
        legend(a, fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    finish(ax)
    for a in axes[:-1]:
        a.set_xlabel("")
    if title:
        axes[0].set_title(title)
    return fig


def plot_orbits(solutions: Sequence[tuple[str, bool | None, dict]],
                clearances: dict | None = None, title: str = "",
                centres: dict | None = None):  # fmt: skip
    """Orbits of the periodic solutions at one speed: ``solutions`` = (label, stable, {location:
    (N, 2) v, w samples [m]}), all coexisting ones on one panel per location (stable solid,
    unstable dashed, ``stable`` None — stability not evaluated — solid and said so in the
    legend); ``clearances[location]`` draws the SFD clearance circle, about
    ``centres[location]`` [m] (its housing centre; default the axis)."""
    names = list(dict.fromkeys(n for _, _, orbit in solutions for n in orbit))
    fig = Figure(figsize=(3.2 * max(len(names), 1) + 0.4, 3.6), layout="constrained")
    axes = np.atleast_1d(fig.subplots(1, max(len(names), 1), squeeze=False)[0])
    for ax, name in zip(axes, names, strict=False):
        for k, (label, stable, orbit) in enumerate(solutions):
            if name in orbit:
                vw = np.asarray(orbit[name]) * 1e6
                vw = np.vstack([vw, vw[:1]])  # closed
                state = {True: "stable", False: "unstable", None: "stability not evaluated"}
                ax.plot(vw[:, 0], vw[:, 1], "--" if stable is False else "-", color=f"C{k}",
                        lw=1.3, label=f"{label} ({state[stable]})")  # fmt: skip
        c = (clearances or {}).get(name)
        if c:
            th = np.linspace(0, 2 * np.pi, 181)
            cv, cw = (centres or {}).get(name) or (0.0, 0.0)
            ax.plot((cv + c * np.cos(th)) * 1e6, (cw + c * np.sin(th)) * 1e6, "-", color="0.5",
                    lw=0.8, label="clearance C")  # fmt: skip
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("v [µm]")
        ax.set_ylabel("w [µm]")
        ax.set_title(name, fontsize=9)
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=7, loc="upper left")
    if title:
        fig.suptitle(title)
    return fig


def plot_fold_curve(p_values: np.ndarray, speeds: np.ndarray, p_label: str, title: str = ""):
    """Fold speeds against a second parameter: the boundary of the bistable region."""
    fig = Figure(figsize=(6, 4.5), layout="constrained")
    ax = fig.subplots()
    ax.plot(p_values, np.asarray(speeds) * RPM, "-", color="C3")
    ax.set_xlabel(p_label)
    ax.set_ylabel("fold speed [rpm]")
    ax.grid(True, alpha=0.3)
    ax.set_title(title or "fold curve (boundary of the bistable region)")
    return fig
