"""Analysis ``hb``: nonlinear FRC of the rotor by harmonic balance + arclength continuation.

Writes ``hb_frc.csv`` (speed [rpm, Hz], amplitude per node [m], max ε per SFD, stable, fold,
Floquet's largest |μ| and count outside the circle where evaluated) and
``hb_frc.png``; ``combine`` overlays the FRCs of all grid cases at the first node.
Also provides :func:`fold_boundary`, the fold continuation in an SFD/cubic parameter (the
boundary of the bistable region in the (parameter, speed) plane).

How a branch ends decides the case's outcome. Reaching the end of the speed range (COMPLETED)
gives a result. An SFD's ε reaching ``eps_limit`` (STOPPED) gives a partial one: the files are
written and the summary says ``complete: false``, where the branch ends and why, under
``validity_limit`` too, so the study records the case as "stopped" and the run exits with 1.
A branch cut short by the continuation itself (STEP_TOO_SMALL, MAX_STEPS), or an ε limit
already exceeded at the first speed, is not a result: :class:`BranchIncomplete` is raised,
after the partial CSV and figure are written for diagnosis, so the study records the case as
failed with the reason.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from rotordesign.analyses import hb_bifurcations as bifurcation_outputs
from rotordesign.analyses.base import VALIDITY_LIMIT, AnalysisContext, case_label
from rotordesign.analyses.peaks import branch_max
from rotordesign.continuation import Settings, Status, trace_fold_curve
from rotordesign.hb import HarmonicBalance, frc, write_csv
from rotordesign.hb.frc import FRC, read_csv
from rotordesign.units import RPM


class BranchIncomplete(RuntimeError):
    """The HB branch ended before the end of the speed range for a reason other than ε."""


@dataclass(frozen=True)
class Options:
    speed_range_rpm: tuple[float, float] = (2000.0, 5000.0)  # [rpm], increasing
    n_harmonics: int = 3  # plus the static term
    n_time: int = 0  # AFT samples per period; 0: 8H + 8
    stability: str = "segments"  # all | segments | none (not evaluated: peaks over all points)
    eps_limit: float = 0.95  # stop the branch where an SFD's ε exceeds this
    step: float = 0.01  # initial arclength step (scaled: the speed range is 1)
    step_max: float = 0.05  # largest arclength step (scaled)
    max_step_rpm: float = 25.0  # speed resolution: no step longer than this in speed
    crossing: bool = True  # trace the branches crossing the FRC at its branch points
    orbit_speeds_rpm: tuple[float, ...] = ()  # draw every periodic solution's orbit at these
    log_scale: bool = False  # amplitude axis of the figure (shows the linear reference whole)
    # H too small: warn where H + 2 moves the amplitude or mean by more than this (docs/hb.md)
    harmonic_tol: float = 0.005
    subharmonic: bool = True  # trace the period-2 (and -4) branches born at period doublings
    quasiperiodic: bool = True  # trace the tori (two-frequency HB) born at Neimark–Sacker points
    torus_harmonics: int = 3  # |j| + |l| ≤ this in the torus's two-frequency basis
    isolas: bool = True  # look for branches not connected to the traced one (scaled HB starts)
    isola_time_runs: bool = False  # ... also by time runs from large orbits (slower)

    def __post_init__(self) -> None:
        lo, hi = self.speed_range_rpm
        if not 0 < lo < hi:
            raise ValueError(f"speed_range_rpm must be increasing and positive, got {lo}, {hi}")
        if self.stability not in ("all", "segments", "none"):
            raise ValueError(f"stability must be all, segments or none, got {self.stability!r}")
        if not 0 < self.eps_limit < 1:
            raise ValueError(f"eps_limit must be in (0, 1), got {self.eps_limit}")
        if self.n_harmonics < 1:
            raise ValueError("n_harmonics must be ≥ 1")
        if not self.harmonic_tol > 0:
            raise ValueError(f"harmonic_tol must be > 0, got {self.harmonic_tol}")
        if self.n_time and self.n_time < 2 * self.n_harmonics + 1:  # found at check, not at run
            raise ValueError(
                f"n_time must be 0 (auto) or ≥ 2 n_harmonics + 1 = "
                f"{2 * self.n_harmonics + 1} (the DFT would alias), got {self.n_time}"
            )
        if not 0 < self.step <= self.step_max:
            raise ValueError(f"step must be > 0 and ≤ step_max, got {self.step}, {self.step_max}")
        if not self.max_step_rpm > 0:
            raise ValueError(f"max_step_rpm must be > 0, got {self.max_step_rpm}")
        if self.torus_harmonics < 1:
            raise ValueError(f"torus_harmonics must be ≥ 1, got {self.torus_harmonics}")
        outside = [w for w in self.orbit_speeds_rpm if not lo <= w <= hi]
        if outside:
            raise ValueError(
                f"orbit_speeds_rpm must lie in the traced range {lo:g} … {hi:g} rpm (no branch is "
                f"traced elsewhere), got {', '.join(f'{w:g}' for w in outside)}"
            )


def check(options: Options, model) -> None:
    """Options against the study's model (when the study is loaded): harmonic balance solves
    the orbit's mean position (its 0th harmonic) with the static stiffness K, so the supports
    must hold the rotor whatever the load (an InputError at ``supports.<name>`` otherwise)."""
    from rotordesign.model.rest import check_held_statically

    check_held_statically(model, "harmonic balance")


def locations(rotor, names: tuple[str, ...]) -> dict[str, np.ndarray]:
    """Placements of the output nodes (support or mass names; empty: every support)."""
    names = names or tuple(s.name for s in rotor.model.supports)
    return {n: rotor.placement(rotor.location(n)) for n in names}


def run(ctx: AnalysisContext, options: Options) -> dict:
    from rotordesign.analyses.hb_forces import case_outputs, standard_keys
    from rotordesign.forces.transmitted import rotor_supports
    from rotordesign.model.assembly import assemble, rotor_system

    start = time.perf_counter()
    rotor = assemble(ctx.model)
    system = rotor_system(ctx.model, rotor)
    locs = locations(rotor, tuple(ctx.nodes))
    lo, hi = (s / RPM for s in options.speed_range_rpm)
    ctx.progress(
        f"hb: {system.n_dof} DOFs, {system.n_local} nonlinear coordinates, H = "
        f"{options.n_harmonics}, {options.speed_range_rpm[0]:g}–{options.speed_range_rpm[1]:g} rpm"
    )
    dlam = options.max_step_rpm / (options.speed_range_rpm[1] - options.speed_range_rpm[0])
    settings = Settings(step=options.step, step_max=options.step_max, max_dlam=dlam)
    hb = HarmonicBalance(system, options.n_harmonics, options.n_time or None)
    ctx.progress(f"hb: linear structure by {hb.receptance_path}")
    result = frc(
        system, (lo, hi), locs, options.n_harmonics, options.n_time or None, settings,
        options.stability, options.eps_limit, crossing=options.crossing, hb=hb,
        harmonic_tol=options.harmonic_tol,
    )  # fmt: skip
    search = bifurcation_outputs.BranchSearch(
        options.subharmonic, options.quasiperiodic, options.torus_harmonics, options.isolas,
        options.isola_time_runs, options.harmonic_tol,
    )  # fmt: skip
    result, isola_search = bifurcation_outputs.extend(
        hb, result, (lo, hi), locs, settings, options.stability, options.eps_limit, search
    )
    result = with_end_point(result)
    ctx.out_dir.mkdir(parents=True, exist_ok=True)
    write_csv(result, ctx.out_dir / "hb_frc.csv")
    for k, other in enumerate(result.crossing, 1):
        write_csv(other, ctx.out_dir / f"hb_frc_crossing{k}.csv")
    bifurcation_outputs.write(result, ctx.out_dir)
    ref, changes = _vs_linear(ctx, result, options)
    reference = (ref.rpm, ref.amplitudes, "linear (no SFD / cubic)")
    supports = rotor_supports(ctx.model, system)
    tables = case_outputs(ctx, hb, result, supports, locs, options, reference)
    if ctx.figures and result.means.size:  # a static load: where the journals sit, at rest and
        from rotordesign.plots.static_plots import plot_mean_position  # at speed
        from rotordesign.statics import static_equilibrium

        q0 = static_equilibrium(system)
        rest = {n: locs[n].T @ q0 for n in result.locations}
        fig = plot_mean_position(result, _rest_eps(system), rest, ctx.model.name)
        fig.savefig(ctx.out_dir / "hb_mean_position.png", dpi=120)
    _raise_if_incomplete(result, options)
    summary = summarise(result)
    summary.update(bifurcation_outputs.summary(result))  # every branch's, labelled
    summary["isola_search"] = isola_search
    for found, kind in zip(summary["isolas"], isola_search.get("relations", ()), strict=False):
        found["relation"] = kind  # an isola, isolated, or may join the traced branch
    if result.status == Status.STOPPED.name:
        summary[VALIDITY_LIMIT] = result.message
    if result.means.size:
        summary["eps_rest"] = _rest_eps(system)
    for key, value in standard_keys(result, tables).items():  # eps_max, bistable_rpm: already
        summary.setdefault(key, value)
    summary["peaks_vs_linear"] = [c.as_dict() for c in changes]
    summary["receptance_path"] = hb.receptance_path  # plane split or not, speed tables
    summary["time_s"] = time.perf_counter() - start
    ctx.progress(f"hb: {len(result.speeds)} points, {len(result.folds)} folds, {result.message}")
    for line in bifurcation_outputs.progress_lines(result, isola_search):
        ctx.progress(f"hb: {line}")
    if isola_search:
        ctx.progress(f"hb: {bifurcation_outputs.isola_line(isola_search)}")
    for k, c in enumerate(summary["crossing"], 1):
        lo_c, hi_c = c["speed_range_traced_rpm"]
        peak = ", ".join(
            f"{n} {p['amplitude_m'] * 1e6:.2f} µm @ {p['rpm']:.0f} rpm"
            for n, p in c["peak_stable"].items()
            if p
        )
        ctx.progress(
            f"hb: crossing branch {k} ({lo_c:.0f}–{hi_c:.0f} rpm, {c['n_points']} points, "
            f"{c['message']}): stable peak {peak or 'none'}"
        )
    trunc = summary["harmonic_truncation"]
    # the share is a first-order estimate that only picks where to check (near a fold it can
    # exceed 100 % while H + 2 changes little): say so, and what the check found
    check = trunc["check"]
    ctx.progress(f"hb: H = {options.n_harmonics}: the neglected harmonics estimated (to first "
                 f"order) at {trunc['share']:.2%} of the orbit, largest at {trunc['rpm']:.0f} rpm"
                 + ("" if check is None else
                    f"; solved there with H = {check['n_harmonics']}, the amplitude changes by "
                    f"{check['amplitude_change']:.2%}"
                    + (" (within harmonic_tol)" if max(check["amplitude_change"],
                       check["mean_change"]) <= options.harmonic_tol else "")))  # fmt: skip
    for warning in result.warnings:
        ctx.progress(f"hb: WARNING {warning}")
    return summary


def _rest_eps(system) -> dict[str, float]:
    """ε of each SFD journal at rest (the static equilibrium)."""
    from rotordesign.statics import static_equilibrium

    return {k: float(v[0]) for k, v in system.measures(static_equilibrium(system)).items()}


def with_end_point(result: FRC) -> FRC:
    """A branch stopped by the ε check says where it ends: the check names the rejected next
    point (ε over the limit), the branch's last point is the one before it."""
    crossing = tuple(with_end_point(c) for c in result.crossing)
    if result.status != Status.STOPPED.name or len(result.speeds) == 0:
        return replace(result, crossing=crossing)
    eps = f" (max ε = {result.eps[-1].max():.4f})" if result.eps.size else ""
    end = f"; the branch ends at {result.speeds[-1] * RPM:.1f} rpm{eps}, its last point"
    return replace(result, message=result.message + end, crossing=crossing)


def _raise_if_incomplete(result: FRC, options: Options) -> None:
    lo, hi = options.speed_range_rpm
    stopped = result.status == Status.STOPPED.name
    if result.status == Status.COMPLETED.name or (stopped and len(result.speeds) > 1):
        return
    where = f"{result.speeds[-1] * RPM:.0f} rpm (range {lo:g}–{hi:g} rpm)"
    reason = result.message if stopped else Status[result.status].value
    raise BranchIncomplete(
        f"HB branch stopped at {where}: {reason}"
        + ("" if stopped else f" [{result.message}]")
        + "; partial branch in hb_frc.csv"
    )


def _vs_linear(ctx: AnalysisContext, result: FRC, options: Options):
    """Linear reference (no SFD / cubic force) and the peak changes near each critical speed;
    writes ``linear_reference.csv`` and ``peaks.csv`` (see rotordesign/analyses/peaks.py)."""
    from rotordesign.analyses import peaks

    ref = peaks.linear_reference(ctx.model, result.locations, options.speed_range_rpm)
    amps = {n: result.amplitude(n) for n in result.locations}
    stable = result.stable if result.stability_evaluated else None
    changes = peaks.compare(result.speeds * RPM, amps, stable, ref)
    peaks.write_csv(changes, ctx.out_dir / "peaks.csv")
    np.savetxt(ctx.out_dir / "linear_reference.csv",
               np.column_stack([ref.rpm] + [ref.amplitudes[n] for n in result.locations]),
               delimiter=",", header=",".join(["speed_rpm"] + [f"amplitude_{n}_m" for n in
               result.locations]), comments="")  # fmt: skip
    for line in peaks.format_table(changes):
        ctx.progress(f"hb: {line}")
    return ref, changes


def _read_linear(path: Path):
    from rotordesign.analyses.peaks import LinearReference

    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    names = [h[len("amplitude_") : -2] for h in path.read_text().splitlines()[0].split(",")[1:]]
    return LinearReference((), data[:, 0], {n: data[:, j + 1] for j, n in enumerate(names)})


def unstable_bands(result: FRC, min_width: float = 1e-3) -> list[list[float]]:
    """Speed bands [rpm] inside the traced range where no traced branch (this one, the branches
    crossing it, isolas, sub-harmonic branches) has a stable periodic solution: there the motion
    is not periodic (quasi-periodic past a Neimark–Sacker point, say), the answer a summary
    must give. A stable stretch is two consecutive stable points; gaps narrower than
    ``min_width`` of the traced range (a fold's own point) are not bands. Empty where
    stability was not evaluated."""
    if not result.stability_evaluated or not len(result.speeds):
        return []
    covered = []
    for c in (result, *result.crossing, *result.isolas, *result.subharmonic):
        s, ok = np.asarray(c.speeds), np.asarray(c.stable, dtype=bool)
        covered += [sorted((s[k], s[k + 1])) for k in range(len(s) - 1) if ok[k] and ok[k + 1]]
    lo, hi = float(np.min(result.speeds)), float(np.max(result.speeds))
    bands, reach = [], lo
    for a, b in sorted(covered):
        if a > reach:
            bands.append((reach, a))
        reach = max(reach, b)
    if reach < hi:
        bands.append((reach, hi))
    width = min_width * (hi - lo)
    return [[a * RPM, b * RPM] for a, b in bands if b - a > width]


def summarise(result: FRC) -> dict:
    """Status, folds, bistable bands, peaks and max ε of a branch (plain JSON types), and the
    same for each branch crossing it (``crossing``; in ``hb_frc_crossing<k>.csv``).

    The peaks are taken over the stable points, or over all points where stability was not
    evaluated (``peaks_over`` says which); a location without stable points gets None."""
    evaluated = result.stability_evaluated
    stable = result.stable if evaluated else np.ones(len(result.speeds), dtype=bool)
    peaks = {}
    for j, name in enumerate(result.locations):  # refined as peaks_vs_linear's (issue 13 item 9)
        amp, rpm = branch_max(result.speeds * RPM, result.amplitudes[:, j], stable)
        ok = np.isfinite(amp)
        peaks[name] = {"rpm": rpm, "hz": rpm / 60, "amplitude_m": amp} if ok else None
    # a sweep may jump from one branch onto another: the bands from the jumps of all of them
    jumps = [result.jump_speeds, *(c.jump_speeds for c in (*result.crossing, *result.isolas))]
    up, down = ({round(w, 5) for j in jumps for w in j[d]} for d in ("up", "down"))  # rad/s
    speeds = result.speeds
    return {
        "status": result.status,
        "message": result.message,
        "complete": result.status == Status.COMPLETED.name,
        "aft_sampling_error": result.sampling_error,  # relative to the amplitude scale
        "branch_points_rpm": [[a * RPM, b * RPM] for a, b in result.branch_points],
        "warnings": list(result.warnings),
        "speed_range_traced_rpm": [float(x * RPM) for x in (min(speeds), max(speeds))],
        "n_points": int(len(result.speeds)),
        "folds": [
            {
                "rpm": f.speed * RPM,
                "hz": f.speed / 2 / np.pi,
                "amplitude_m": f.amplitude,
                "kind": f.kind,
                "sweep": f.sweep,
            }  # fmt: skip
            for f in result.folds
        ],
        "bistable_rpm": [
            [d * RPM, u * RPM] for d, u in zip(sorted(down), sorted(up), strict=False)
        ],
        "unstable_rpm": unstable_bands(result),  # no stable periodic response there
        "stability_evaluated": evaluated,
        "peaks_over": "stable points" if evaluated else "all points (stability not evaluated)",
        "peak_stable": peaks,
        "eps_max": {e: float(result.eps[:, i].max()) for i, e in enumerate(result.eps_names)},
        "crossing": [summarise(c) for c in result.crossing],
        "period_revolutions": result.period,
        "subharmonic": [summarise(c) for c in result.subharmonic],
        "isolas": [summarise(c) for c in result.isolas],
        **_static_summary(result),
    }


def _static_summary(result: FRC) -> dict:
    """Harmonic truncation (is H enough?) and, with a static load, the mean journal ε range."""
    check = result.truncation_check
    out = {
        "harmonic_truncation": {
            "share": result.truncation,  # neglected harmonics' share of the orbit, largest
            "rpm": result.truncation_speed * RPM,
            "check": None
            if check is None
            else {"n_harmonics": check[0], "amplitude_change": check[1], "mean_change": check[2]},
        }  # fmt: skip
    }
    if result.eps_mean.size:
        out["eps_mean_range"] = {
            e: [float(result.eps_mean[:, i].min()), float(result.eps_mean[:, i].max())]
            for i, e in enumerate(result.eps_names)
        }
    return out


def combine(cases: list[tuple[dict, dict, Path]], out_dir: Path) -> dict:
    """Overlays of every case: the amplitude FRC per location (``hb_frc_overlay_<loc>.png``; the
    first also as ``hb_frc_overlay.png``) and the force on the casing per support
    (``hb_force_overlay_<support>.png``)."""
    from rotordesign.analyses.hb_forces import read_max
    from rotordesign.plots.branches import FORCE, draw_reference, legend, plot_overlay, with_values

    curves, forces = [], []
    for values, summary, case_dir in cases:
        path = case_dir / "hb_frc.csv"
        if path.exists():  # the CSV has no status: a branch stopped at the ε limit is marked so
            label = case_label(values, case_dir)
            back = replace(read_csv(path), status=summary.get("status", ""))
            curves.append((label, back))
            if (case_dir / "hb_forces.csv").exists():
                f = read_max(case_dir / "hb_forces.csv")
                forces.append(
                    (label, with_values(back, list(f), np.column_stack(list(f.values()))))
                )
    if not curves:
        return {"n_curves": 0}
    lin = cases[0][2] / "linear_reference.csv"  # the same linear rotor for every case
    for k, loc in enumerate(curves[0][1].locations):
        fig = plot_overlay(curves, loc)
        if lin.exists():
            ref = _read_linear(lin)
            draw_reference(
                fig.axes[0], ref.rpm, ref.amplitudes[loc] * 1e6, "linear (no SFD / cubic)"
            )
            legend(fig.axes[0])
        fig.savefig(out_dir / f"hb_frc_overlay_{loc}.png", dpi=120)
        if k == 0:
            fig.savefig(out_dir / "hb_frc_overlay.png", dpi=120)
    for support in forces[0][1].locations if forces else ():
        title = f"force on the casing at {support}"
        plot_overlay(forces, support, title, FORCE).savefig(
            out_dir / f"hb_force_overlay_{support}.png", dpi=120
        )
    peaks = {case_dir.name: s.get("peaks_vs_linear", []) for _, s, case_dir in cases}
    return {"n_curves": len(curves), "peaks_vs_linear": peaks}


@dataclass(frozen=True)
class FoldCurve:
    """A fold continued in a force-law parameter: the boundary of the bistable region."""

    params: np.ndarray  # parameter value along the curve
    speeds: np.ndarray  # fold speed [rad/s]
    states: np.ndarray  # HB coefficients at each fold
    turns: tuple[tuple[float, float, str], ...]  # (parameter, speed, "cusp" | "isola")
    turn_states: tuple[np.ndarray, ...]
    status: str


def fold_boundary(
    hb: HarmonicBalance,
    result: FRC,
    element: str,
    param: str,
    p_range: tuple[float, float],
    fold: int = 0,
    settings: Settings | None = None,
) -> FoldCurve:
    """Continue fold number ``fold`` of ``result`` in a force-law parameter (e.g. the SFD ``C``).

    ``hb`` is the HarmonicBalance that produced ``result``; ``p_range`` starts at its current
    value. Where the curve turns in the parameter, either the two folds of a bistable region
    meet and the region ends ("cusp"), or the branch is singular there and the upper branch
    detaches as an isola ("isola": bistability may survive, off the traced branch).
    """
    f = result.folds[fold]
    lo, hi = result.speeds.min(), result.speeds.max()
    p0 = hb.params[hb.param_index(element, param)]
    if not np.isclose(p_range[0], p0):
        raise ValueError(f"p_range must start at the FRC's {param} = {p0:g}")
    curve = trace_fold_curve(
        hb.with_parameter(element, param), result.states[f.index], f.speed, p_range,
        x_scale=result.x_scale, lam_scale=hi - lo, p_scale=abs(p_range[1] - p_range[0]),
        settings=settings,
    )  # fmt: skip
    return FoldCurve(
        params=curve.lam,
        speeds=curve.x[:, -1],
        states=curve.x[:, :-1],
        turns=tuple(
            (float(c.lam), float(c.x[-1]), kind)
            for c, kind in zip(curve.folds, curve.extra["turn_kinds"], strict=True)
        ),
        turn_states=tuple(c.x[:-1] for c in curve.folds),
        status=curve.status.name,
    )
