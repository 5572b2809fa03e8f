"""Analysis ``unbalance``: linear unbalance response (frequency domain) at chosen locations.

Writes ``frc_linear.csv`` (rpm, Hz, then per location the amplitude = max orbit radius [m], the
semi-minor axis [m] and the phase of v [deg], then per support the force on the casing [N], the
semi-major axis of the force ellipse (K + iΩC) U) and ``frc_linear.png``; the summary lists every
peak (refined between grid points) per location. ``combine`` overlays the grid cases' curves.
Only the linear rotor is solved: SFD and cubic support forces are left out (the paper's
"linear" case), unless ``linearise: true`` includes each linearised about the static state
(:mod:`rotordesign.linearise`: a centred π-film SFD is the damper π μ R L³ / (2 C³)).
"""

from __future__ import annotations

import csv
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rotordesign.analyses.base import AnalysisContext, case_label
from rotordesign.units import RPM


@dataclass(frozen=True)
class Options:
    speed_range_rpm: tuple[float, float] = (2000.0, 5000.0)  # [rpm], increasing
    n_speeds: int = 301  # speeds, uniformly spaced over the range
    positions: tuple[float, ...] = ()  # extra output positions [m] besides the named nodes
    log_scale: bool = False  # figure's amplitude axis
    linearise: bool = False  # include the SFDs and cubic supports linearised (static state)

    def __post_init__(self) -> None:
        lo, hi = self.speed_range_rpm
        if not 0 <= lo < hi:  # from rest: the response there is zero (no unbalance force)
            raise ValueError(f"speed_range_rpm must be increasing and ≥ 0, got {lo}, {hi}")
        if self.n_speeds < 3:
            raise ValueError("n_speeds must be ≥ 3")


def check(options: Options, model) -> None:
    """Options against the study's model (when it is loaded): positions on the shaft."""
    for i, x in enumerate(options.positions):
        if not 0.0 <= x <= model.length:
            raise ValueError(
                f"positions[{i}]: {x:g} m is outside the shaft (0 … {model.length:g} m)"
            )


def output_locations(model, names: tuple[str, ...], positions: tuple[float, ...]) -> dict:
    """Name -> location (a feature name or an axial position); empty names: every support."""
    names = names or tuple(s.name for s in model.supports)
    out: dict[str, str | float] = {n: n for n in names}
    out.update({f"x={p:g}m": float(p) for p in positions})
    return out


def run(ctx: AnalysisContext, options: Options) -> dict:
    from rotordesign.analyses.frequency_response import orbit_axes, peaks, unbalance_response
    from rotordesign.analyses.modal import (
        modal_system,
        nonlinear_note,
        nonlinear_text,
        undamped_text,
        unstable_modes,
    )
    from rotordesign.analyses.summary_keys import at, standard
    from rotordesign.forces.transmitted import linear_force_ellipse, rotor_supports
    from rotordesign.model.assembly import assemble, rotor_system

    start = time.perf_counter()
    rotor = assemble(ctx.model)
    if not ctx.model.unbalances:
        raise ValueError(f"{ctx.model.name}: the model has no unbalance: nothing drives the FRC")
    lo, hi = options.speed_range_rpm
    speeds = np.linspace(lo, hi, options.n_speeds) / RPM
    locs = output_locations(ctx.model, tuple(ctx.nodes), options.positions)
    ctx.progress(f"unbalance: {rotor.n_dof} DOFs, {options.n_speeds} speeds {lo:g}–{hi:g} rpm")
    system = None
    if options.linearise:
        system = modal_system(rotor, linearise=True)
    nonlinear = nonlinear_note(rotor, options.linearise)
    if nonlinear:  # what the linear response does with the SFDs: said in log, figure, summary
        ctx.progress(f"unbalance: {nonlinear_text(nonlinear, long=True)}")
    resp = unbalance_response(rotor, speeds, system=system)
    # a self-excited rotor has no steady unbalance response: say so (api684 fails on it)
    unstable, undamped = unstable_modes(
        rotor, system or modal_system(rotor), (lo, 0.5 * (lo + hi), hi)
    )
    for m in unstable:
        ctx.progress(f"unbalance: WARNING the linear rotor is unstable at {m['rpm']:g} rpm: "
                     f"{m['whirl']} mode {m['hz']:.2f} Hz, log dec {m['log_dec']:.3g} < 0; its "
                     "unbalance response is no steady state there (a time run shows the "
                     "growth)")  # fmt: skip
    if undamped:
        ctx.progress(f"unbalance: {undamped_text(undamped)}")
    axes = {name: orbit_axes(*resp.vw(where)) for name, where in locs.items()}
    phase = {name: resp.phase_deg(where) for name, where in locs.items()}
    found = {name: peaks(resp, where) for name, where in locs.items()}
    supports = rotor_supports(ctx.model, system or rotor_system(ctx.model, rotor, nonlinear=False))
    forces = {s.name: linear_force_ellipse(s, resp.Q @ s.placement, speeds) for s in supports}
    # the forces at the refined amplitude peaks, between grid speeds (figure, log and summary: a
    # sharp resonance's force is otherwise drawn at the grid's, a fraction of it)
    at_peaks = np.unique([p.rpm for ps in found.values() for p in ps]) / RPM
    peak_forces: dict[str, list[tuple[float, float]]] = {n: [] for n in forces}
    if at_peaks.size:
        extra = unbalance_response(rotor, at_peaks, system=system)
        for s in supports:
            f = linear_force_ellipse(s, extra.Q @ s.placement, at_peaks)
            peak_forces[s.name] = [
                (float(w * RPM), float(v)) for w, v in zip(at_peaks, f, strict=True)
            ]

    out = Path(ctx.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "frc_linear.csv", "w", newline="") as f:
        w = csv.writer(f)
        head = ["rpm", "hz"]
        for name in locs:
            head += [f"{name}_amplitude_m", f"{name}_minor_m", f"{name}_phase_deg"]
        w.writerow(head + [f"force_{n}_N" for n in forces])
        for i, s in enumerate(speeds):
            row = [f"{s * RPM:.6g}", f"{s / (2 * np.pi):.6g}"]
            for name in locs:
                a, b = axes[name]
                row += [f"{a[i]:.8g}", f"{b[i]:.8g}", f"{phase[name][i]:.5g}"]
            w.writerow(row + [f"{f[i]:.8g}" for f in forces.values()])
    if ctx.figures:
        from rotordesign.plots.frc_plots import plot_frc

        fig = plot_frc(
            resp.rpm, {n: a for n, (a, _) in axes.items()}, found, log=options.log_scale,
            title=f"{ctx.model.name}: linear unbalance response"
            + (f"\n({nonlinear_text(nonlinear)})" if nonlinear else ""), forces=forces,
            force_peaks=peak_forces, phases=phase,
        )  # fmt: skip
        fig.savefig(out / "frc_linear.png", dpi=120)
    summary_peaks = {
        name: [{"rpm": p.rpm, "hz": p.hz, "amplitude_m": p.amplitude} for p in ps]
        for name, ps in found.items()
    }
    for name, ps in found.items():
        listed = ", ".join(f"{p.amplitude * 1e6:.3g} µm at {p.rpm:.0f} rpm" for p in ps) or "none"
        ctx.progress(f"unbalance: {name}: peaks {listed}")
    rpm = speeds * RPM
    for name, f in forces.items():
        i = int(np.argmax(f))
        best = max(peak_forces[name], key=lambda p: p[1], default=None)
        between = (
            f" on the grid; {best[1]:.4g} N at the {best[0]:.0f} rpm peak (between grid speeds)"
            if best is not None and best[1] > 1.01 * f[i] else ""
        )  # fmt: skip
        ctx.progress(
            f"unbalance: force on the casing at {name}: max {f[i]:.4g} N at {rpm[i]:.0f} rpm"
            + between
        )
    largest = {n: max(ps, key=lambda p: p.amplitude) if ps else None for n, ps in found.items()}
    peak = {n: at(p.amplitude, p.rpm, "amplitude_m") if p else
            at(float(axes[n][0].max()), float(rpm[np.argmax(axes[n][0])]), "amplitude_m")
            for n, p in largest.items()}  # fmt: skip
    # the largest force over the grid and the refined peaks: a sharp resonance's force lies
    # between grid speeds, where the grid alone reports a fraction of it
    force_max = {}
    for n, f in forces.items():
        rpm_max, f_max = max([(float(rpm[np.argmax(f)]), float(f.max())), *peak_forces[n]],
                             key=lambda p: p[1])  # fmt: skip
        force_max[n] = at(f_max, rpm_max, "force_N")
    return {
        "peaks": summary_peaks,
        "max_amplitude_m": {n: float(a.max()) for n, (a, _) in axes.items()},
        "n_dof": rotor.n_dof,
        "time_s": time.perf_counter() - start,
        "nonlinear_elements": nonlinear,
        "unstable_modes": unstable,  # log dec < 0 at the range's ends or middle
        **standard(peak, force_max),
    }


def read_curve(path: Path) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    head, data = rows[0], np.array(rows[1:], dtype=float)
    amps = {h[: -len("_amplitude_m")]: data[:, j] for j, h in enumerate(head)
            if h.endswith("_amplitude_m")}  # fmt: skip
    return data[:, 0], amps


def combine(cases: list[tuple[dict, dict, Path]], out_dir: Path) -> dict:
    """Overlay every case's FRC at each location (one figure per location)."""
    from rotordesign.analyses.modal import nonlinear_text
    from rotordesign.plots.frc_plots import plot_overlay

    curves: dict[str, list] = {}
    notes = set()
    for values, summary, case_dir in cases:
        path = Path(case_dir) / "frc_linear.csv"
        if not path.exists():
            continue
        label = case_label(values, case_dir)
        note = (summary or {}).get("nonlinear_elements") or {}
        if "analysis.linearise" in values and note:  # say what the grid value means
            label += f" ({nonlinear_text(note)})"
        else:
            notes.add(nonlinear_text(note))
        rpm, amps = read_curve(path)
        found = (summary or {}).get("peaks") or {}
        for name, amp in amps.items():
            peaks = [(p["rpm"], p["amplitude_m"]) for p in found.get(name, [])]
            curves.setdefault(name, []).append((label, rpm, amp, peaks))
    title = "linear unbalance response" + (f" ({', '.join(sorted(notes))})" if any(notes) else "")
    for name, cs in curves.items():
        fig = plot_overlay(cs, name, title)
        fig.savefig(Path(out_dir) / f"frc_linear_overlay_{name}.png", dpi=120)
    return {"n_curves": max((len(c) for c in curves.values()), default=0)}
