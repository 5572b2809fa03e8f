"""Analysis ``campbell``: Campbell diagram with log decrements, critical speeds, mode shapes.

Writes ``campbell.csv`` (rpm, then per branch its damped frequency [Hz] and damping ratio, the
column names carrying the branch's whirl), ``campbell_logdec.csv`` (rpm, the logarithmic
decrement of each branch), ``critical_speeds.csv`` (with each critical's log decrement, and the
undamped crossings whose damped critical was not found, with why), ``mode_shapes.csv``
(deflection lines along the shaft at each critical speed) and, with figures on, ``campbell.png``
(frequencies over speed and, below, the log decrements) and ``mode_shapes.png``. The summary
lists the critical speeds and the modes at rest with their damping ratios and log decrements
(summary.csv: ``critical_rpm``, ``critical_log_dec``, ``min_log_dec``).

Bearings and seals tabulated over speed are taken at each speed. ``linearise: true`` includes
each nonlinear element (SFD, cubic support) linearised about the static equilibrium at rest (the
centred state of a weightless rotor)
(:mod:`rotordesign.linearise`: a centred π-film SFD is the damper c = π μ R L³ / (2 C³));
without it they are left out, the rotor on its linear supports only.
"""

from __future__ import annotations

import csv
import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rotordesign.analyses.base import AnalysisContext
from rotordesign.units import RPM


@dataclass(frozen=True)
class Options:
    speed_range_rpm: tuple[float, float] = (0.0, 6000.0)  # the Campbell diagram's speeds [rpm]
    n_speeds: int = 101  # speeds of the diagram, uniformly spaced over speed_range_rpm
    n_modes: int = 8  # branches drawn (forward and backward count separately)
    n_critical: int = 3  # forward critical speeds found (1× crossings), lowest first
    critical_range_rpm: tuple[float, float] | None = None  # default: speed_range_rpm
    damped_critical: bool = True  # damped branch crossings (brentq); False: undamped 1× roots
    shape_points: int = 201  # points along the shaft for the mode-shape lines
    linearise: bool = False  # include the SFDs and cubic supports linearised (static state)
    # shaded in the figure; each critical's separation margin from it, against the API 684
    # required margin at AF = π/δ (its modal log decrement)
    operating_range_rpm: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        lo, hi = self.speed_range_rpm
        if not 0 <= lo < hi:
            raise ValueError(f"speed_range_rpm must be increasing and ≥ 0, got {lo}, {hi}")
        if self.operating_range_rpm is not None:
            a, b = self.operating_range_rpm
            if not 0 < a < b:
                raise ValueError(f"operating_range_rpm must be increasing and > 0, got {a}, {b}")
        if self.n_speeds < 2 or self.n_modes < 1 or self.n_critical < 0:
            raise ValueError("need n_speeds ≥ 2, n_modes ≥ 1 and n_critical ≥ 0")


def deflection_line(rotor, shape: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Signed v-deflection along the shaft (Hermite interpolation), max |·| = 1.

    The phase is turned so the largest displacement is real: for a lightly damped mode the
    whole line is then (nearly) real, and its sign changes show the nodes of the mode.
    """
    v = np.array([rotor.placement(float(xi))[:, 0] @ shape for xi in x])
    ref = v[np.argmax(np.abs(v))]
    y = np.real(v * np.exp(-1j * np.angle(ref)))
    return y / np.abs(y).max()


def run(ctx: AnalysisContext, options: Options) -> dict:
    from rotordesign.analyses import modal
    from rotordesign.model.assembly import assemble

    start = time.perf_counter()
    rotor = assemble(ctx.model)
    system = modal.modal_system(rotor, linearise=options.linearise)
    lo, hi = options.speed_range_rpm
    speeds = np.linspace(lo, hi, options.n_speeds) / RPM
    ctx.progress(f"campbell: {rotor.n_dof} DOFs, {options.n_speeds} speeds {lo:g}–{hi:g} rpm")
    note = modal.nonlinear_note(rotor, options.linearise)
    nonlinear = list(note)
    if nonlinear:
        from rotordesign.statics import has_static_load

        state = "static equilibrium" if has_static_load(system) else "centred state"
        how = f"linearised about the {state}" if options.linearise else "left out"
        ctx.progress(f"campbell: nonlinear elements {', '.join(nonlinear)} {how}")
    camp = modal.campbell(rotor, speeds, n_modes=options.n_modes, system=system)
    crit_range = options.critical_range_rpm or options.speed_range_rpm
    lost: list = []  # damped crossings that could not be followed: said, not a failed case
    crit = modal.critical_speeds(
        rotor, crit_range, options.n_critical, options.damped_critical, system=system,
        not_found=lost,
    )  # fmt: skip
    for c in lost:
        ctx.progress(f"campbell: critical speed not found near {c.undamped_rpm:.1f} rpm "
                     f"(undamped crossing): {c.reason}")  # fmt: skip
    rest = modal.natural_frequencies(rotor, 0.0, options.n_modes, system=system)
    out = Path(ctx.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    write_campbell(out / "campbell.csv", camp)
    write_log_dec(out / "campbell_logdec.csv", camp)
    write_critical(out / "critical_speeds.csv", crit, lost)

    x = np.linspace(rotor.nodes[0], rotor.nodes[-1], options.shape_points)
    shapes = [(f"{c.order}: {c.rpm:.0f} rpm ({c.hz:.2f} Hz)", c.shape) for c in crit]
    if not shapes:  # no critical speed in range: show the forward modes at rest
        forward = [m for m in rest if m.whirl != "backward"][: max(options.n_critical, 1)]
        shapes = [(f"{m.hz:.2f} Hz at rest", m.shape) for m in forward]
    lines = [(label, deflection_line(rotor, s, x)) for label, s in shapes]
    with open(out / "mode_shapes.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["x_m"] + [label for label, _ in lines])
        for i, xi in enumerate(x):
            w.writerow([f"{xi:.6g}"] + [f"{y[i]:.6g}" for _, y in lines])

    if ctx.figures:
        from rotordesign.plots.modal_plots import plot_campbell, plot_mode_shapes

        told = f" ({modal.nonlinear_text(note)})" if nonlinear else ""
        fig = plot_campbell(camp, crit, title=f"{ctx.model.name}: Campbell diagram{told}",
                            operating_rpm=options.operating_range_rpm)  # fmt: skip
        fig.savefig(out / "campbell.png", dpi=120)
        sup = [(s.name, s.position) for s in ctx.model.supports]
        mas = [(m.name, m.position) for m in ctx.model.masses]
        fig = plot_mode_shapes(x, lines, sup, mas, title=f"{ctx.model.name}: mode shapes")
        fig.savefig(out / "mode_shapes.png", dpi=120)
    ctx.progress("campbell: critical speeds " + ", ".join(f"{c.rpm:.1f}" for c in crit) + " rpm")
    margins = []
    if options.operating_range_rpm is not None:
        margins = [separation_margin(c.rpm, c.log_dec, options.operating_range_rpm) for c in crit]
        for c, m in zip(crit, margins, strict=True):
            verdict = "PASS" if m["passed"] else "FAIL"
            ctx.progress(f"campbell: {c.rpm:.0f} rpm {m['position']} the operating range, "
                         f"SM {m['margin_pct']:.1f} % (required {m['required_pct']:.1f} % at "
                         f"AF = π/δ = {m['af']:.3g}): {verdict}")  # fmt: skip
    from rotordesign.analyses.summary_keys import standard

    return {
        **standard(),  # no response: the standard keys are empty
        "nonlinear_elements": note,
        "critical_speeds_not_found": [
            {"undamped_rpm": c.undamped_rpm, "reason": c.reason} for c in lost
        ],
        "critical_speeds": [
            {
                "order": c.order,
                "rpm": c.rpm,
                "hz": c.hz,
                "whirl": c.whirl,
                "damping_ratio": c.damping_ratio,
                "log_dec": c.log_dec,
                "undamped_rpm": c.undamped_rpm,
            }  # fmt: skip
            for c in crit
        ],
        "natural_frequencies_at_rest": [
            {
                "hz": m.hz,
                "rpm": m.rpm,
                "whirl": m.whirl,
                "damping_ratio": m.damping_ratio,
                "log_dec": m.log_dec,
            }  # fmt: skip
            for m in rest
        ],
        "separation_margins": margins,
        # with an operating range: every critical's margin met (the study table's verdict)
        **({"passed": all(m["passed"] for m in margins)} if margins else {}),
        "min_log_dec": float(np.nanmin(camp.log_dec)),
        "linearised": [e.name for e in system.linear if e.name.endswith(".linearised")],
        "branch_whirl": list(camp.branch_whirl),
        "n_dof": rotor.n_dof,
        "time_s": time.perf_counter() - start,
    }


def separation_margin(rpm: float, log_dec: float, operating: tuple[float, float]) -> dict:
    """A critical speed's API 684 separation margin from the operating range and the required
    one (:func:`~rotordesign.analyses.api_checks.separation`, ``margin_verdict``), at the
    amplification factor AF = π/δ of its log decrement δ (the standard's estimate from the
    damping; ∞ for δ ≤ 0)."""
    from rotordesign.analyses.api_checks import margin_verdict, separation

    af = math.pi / log_dec if log_dec > 0 else math.inf
    position, margin = separation(rpm, operating)
    required, passed = margin_verdict(af, position, margin)
    return {"rpm": float(rpm), "af": float(af), "position": position, "margin_pct": margin,
            "required_pct": required, "passed": bool(passed)}  # fmt: skip


def write_campbell(path: Path, camp) -> None:
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        head = ["rpm"]
        for b, whirl in enumerate(camp.branch_whirl):
            head += [f"branch{b + 1}_{whirl}_hz", f"branch{b + 1}_{whirl}_zeta"]
        w.writerow(head)
        for i, rpm in enumerate(camp.rpm):
            row = [f"{rpm:.6g}"]
            for b in range(len(camp.branch_whirl)):
                row += [f"{camp.hz[i, b]:.8g}", f"{camp.damping_ratio[i, b]:.6g}"]
            w.writerow(row)


def write_log_dec(path: Path, camp) -> None:
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["rpm"] + [f"branch{b + 1}_{whirl}_logdec"
                              for b, whirl in enumerate(camp.branch_whirl)])  # fmt: skip
        for i, rpm in enumerate(camp.rpm):
            w.writerow([f"{rpm:.6g}"] + [f"{x:.6g}" for x in camp.log_dec[i]])


def write_critical(path: Path, crit, lost=()) -> None:
    """One row per critical speed found, with its log decrement; then one per undamped 1×
    crossing whose damped critical was not found, with the reason in ``note``."""
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["order", "rpm", "hz", "whirl", "damping_ratio", "undamped_rpm", "log_dec",
                    "note"])  # fmt: skip
        for c in crit:
            w.writerow([c.order, f"{c.rpm:.8g}", f"{c.hz:.8g}", c.whirl,
                        f"{c.damping_ratio:.6g}", f"{c.undamped_rpm:.8g}", f"{c.log_dec:.6g}",
                        ""])  # fmt: skip
        for c in lost:
            w.writerow(["", "", "", "", "", f"{c.undamped_rpm:.8g}", "", f"not found: {c.reason}"])
