"""Analysis ``sweep``: frequency-response curves by stepped time integration, up and down.

Each speed starts from the previous speed's steady state (the paper's way of exposing
hysteresis: in a bistable band the up and down sweeps sit on different branches). Writes
``sweep.csv`` (direction, rpm, Hz, revolutions, converged, period, amplitude per location [m],
force on the casing per support [N], each nonlinear element's own force [N], ε per SFD),
``sweep_<location>.png`` per location, ``sweep_force_<support>.png`` per support; the summary
gives each direction's peak per location and the speeds where up and down differ by more than
1 % with at least one of them settled (the hysteresis band).
``combine`` overlays the grid cases' curves per location (e.g. several clearances C).
"""

from __future__ import annotations

import csv
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rotordesign.analyses.base import AnalysisContext, case_label, check_steps_per_revolution
from rotordesign.analyses.time_response import RPM, make_integrator, outputs_of


@dataclass(frozen=True)
class Options:
    speed_range_rpm: tuple[float, float] = (2000.0, 5000.0)  # [rpm], increasing
    n_speeds: int = 61  # speeds per direction, uniformly spaced
    directions: tuple[str, ...] = ("up", "down")  # each speed started from the last one's state
    steps_per_revolution: int = 128  # Newmark time steps per revolution
    tol: float = 1e-4  # periodic when the watched displacements repeat to this × the orbit
    max_revolutions: int = 300  # per speed; then the speed is reported as not settled
    max_period: int = 4  # longest subharmonic looked for [revolutions]
    integrator: str = "newmark"  # "newmark" | "idas" | "cvodes"
    newton: str = "full"  # Newmark: "full" | "modified"
    jit: bool = True  # Newmark: compile the step kernels to C (≈ 5 s once, ≈ 2.5× faster steps)
    start: str = "linear"  # first speed of each direction: "linear" | "rest"
    positions: tuple[float, ...] = ()  # extra output positions [m] besides the named nodes
    # time-domain bifurcation diagram: revolutions sampled once per rev at each speed (0: off)
    poincare_revolutions: int = 0
    poincare_coordinate: str = "v"  # "v" (displacement) or "radius" at the section
    # the HB branches (all kinds) drawn in the same coordinate (needs poincare_revolutions)
    hb_overlay: bool = False
    hb_harmonics: int = 1  # H of those HB branches

    def __post_init__(self) -> None:
        lo, hi = self.speed_range_rpm
        if not 0 < lo < hi:
            raise ValueError(f"speed_range_rpm must be increasing and positive, got {lo}, {hi}")
        if self.n_speeds < 2:
            raise ValueError("n_speeds must be ≥ 2")
        bad = set(self.directions) - {"up", "down"}
        if bad or not self.directions:
            raise ValueError(f"directions must be drawn from 'up', 'down', got {self.directions}")
        if self.integrator not in ("newmark", "idas", "cvodes"):
            raise ValueError(f"integrator must be newmark, idas or cvodes: {self.integrator!r}")
        if self.poincare_revolutions < 0 or self.hb_harmonics < 1:
            raise ValueError("poincare_revolutions must be ≥ 0 and hb_harmonics ≥ 1")
        check_steps_per_revolution(self.steps_per_revolution)
        if self.poincare_coordinate not in ("v", "radius"):
            raise ValueError(
                f"poincare_coordinate must be v or radius: {self.poincare_coordinate!r}"
            )
        if self.hb_overlay and not self.poincare_revolutions:
            raise ValueError(
                "hb_overlay draws on the bifurcation diagram: set poincare_revolutions"
            )


def run(ctx: AnalysisContext, options: Options) -> dict:
    from rotordesign.forces.transmitted import rotor_supports
    from rotordesign.integrate import SteadyStateOptions, stepped_sweep
    from rotordesign.model.assembly import assemble, rotor_system

    start = time.perf_counter()
    rotor = assemble(ctx.model)
    system = rotor_system(ctx.model, rotor)
    labels, B, _ = outputs_of(ctx, rotor, options.positions)
    supports = rotor_supports(ctx.model, system)
    lo, hi = options.speed_range_rpm
    speeds = np.linspace(lo, hi, options.n_speeds) / RPM
    nl = ", ".join(e.name for e in system.nonlinear) or "none (linear rotor)"
    ctx.progress(f"sweep: {system.n_dof} DOFs, nonlinear: {nl}; {options.n_speeds} speeds "
                 f"{lo:g}–{hi:g} rpm, {'/'.join(options.directions)}")  # fmt: skip
    ss_opts = SteadyStateOptions(
        steps_per_revolution=options.steps_per_revolution,
        tol=options.tol,
        max_revolutions=options.max_revolutions,
        max_period=options.max_period,
    )
    sweeps = {}
    integ = make_integrator(options.integrator, options.newton, options.jit)  # kernels reused
    for d in options.directions:
        res = stepped_sweep(system, speeds, B, d, integ, ss_opts, labels, options.start, True,
                            supports, options.poincare_revolutions)  # fmt: skip
        sweeps[d] = res.sorted()
        unsettled = int(np.sum(~res.converged))
        ctx.progress(f"sweep {d}: {res.revolutions.sum()} revolutions in all, "
                     f"{unsettled} speeds not settled")  # fmt: skip
    out = Path(ctx.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    write_csv(out / "sweep.csv", sweeps, labels)
    if ctx.figures:
        from rotordesign.plots.time_plots import FORCE_LABEL as FORCE
        from rotordesign.plots.time_plots import plot_sweep

        for j, name in enumerate(labels):
            curves = [(d, s.rpm, s.amplitudes[:, j]) for d, s in sweeps.items()]
            plot_sweep(curves, name, f"{ctx.model.name}: stepped sweep").savefig(
                out / f"sweep_{name}.png", dpi=120
            )
        for j, name in enumerate(next(iter(sweeps.values())).force_names):
            curves = [(d, s.rpm, s.forces[:, j]) for d, s in sweeps.items()]
            plot_sweep(curves, name, f"{ctx.model.name}: stepped sweep", FORCE).savefig(
                out / f"sweep_force_{name}.png", dpi=120
            )
    hysteresis = _hysteresis(sweeps, labels)
    summary = {
        "peaks": {d: _peaks(s, labels) for d, s in sweeps.items()},
        "hysteresis_rpm": hysteresis,
        "not_settled_rpm": {d: s.rpm[~s.converged].tolist() for d, s in sweeps.items()},
        "subharmonic_rpm": {d: s.rpm[s.periods > 1].tolist() for d, s in sweeps.items()},
        "n_dof": system.n_dof,
        **standard_keys(sweeps, labels, hysteresis, speeds * RPM),
    }
    if options.poincare_revolutions:
        summary.update(_bifurcation_diagram(ctx, options, system, sweeps, labels, B, out))
    summary["time_s"] = time.perf_counter() - start
    return summary


def _bifurcation_diagram(ctx, options, system, sweeps, labels, B, out: Path) -> dict:
    """poincare.csv, the bifurcation diagram per location (over the HB branches with
    ``hb_overlay``) and a waterfall per location and direction; summary keys ``motion`` (per
    direction, rpm → "period-k" / "not periodic") and ``secondary_hz`` (per direction and
    location, the strongest non-synchronous spectral line [Hz] at each speed, or None)."""
    from rotordesign.analyses import poincare

    poincare.write_csv(out / "poincare.csv", sweeps, labels)
    curves: dict = {}
    if options.hb_overlay:
        from rotordesign.analyses.hb_response import Options as HBOptions

        hb_opts = HBOptions(speed_range_rpm=options.speed_range_rpm,
                            n_harmonics=options.hb_harmonics)  # fmt: skip
        places = {n: B[:, 2 * j : 2 * j + 2] for j, n in enumerate(labels)}
        lo, hi = (s / RPM for s in options.speed_range_rpm)
        curves, _ = poincare.hb_sections(system, hb_opts, (lo, hi), places, ctx.progress,
                                         options.poincare_coordinate)  # fmt: skip
    if ctx.figures:
        from rotordesign.plots.bifurcation_plots import plot_bifurcation_diagram, plot_waterfall

        for j, name in enumerate(labels):
            kind = options.poincare_coordinate
            samples = {d: (s.rpm, [poincare.coordinate(p[:, 2 * j : 2 * j + 2], kind)
                                   for p in s.poincare]) for d, s in sweeps.items()}  # fmt: skip
            title = f"{ctx.model.name}: bifurcation diagram at {name}"
            fig = plot_bifurcation_diagram(samples, curves.get(name, ()), name, title, kind)
            fig.savefig(out / f"bifurcation_{name}.png", dpi=120)
            for d, s in sweeps.items():
                fig = plot_waterfall(
                    s.rpm, s.spectra, j, name, f"{ctx.model.name}: waterfall at {name}, sweep {d}"
                )
                fig.savefig(out / f"waterfall_{name}_{d}.png", dpi=120)  # fmt: skip
    motion = {d: dict(zip(s.rpm.tolist(), poincare.motion_kinds(s), strict=True))
              for d, s in sweeps.items()}  # fmt: skip
    secondary = {d: {n: poincare.secondary_lines(s, j) for j, n in enumerate(labels)}
                 for d, s in sweeps.items()}  # fmt: skip
    return {"motion": motion, "secondary_hz": secondary}


def standard_keys(sweeps: dict, labels, hysteresis: dict, grid_rpm: np.ndarray) -> dict:
    """The standard summary keys over both directions. Bistable bands: runs of grid speeds
    where the up and down sweeps differ (at the first location, > 1 %); a sweep up jumps at the
    top of a band (onto the other branch at the next speed), a sweep down at its bottom."""
    from rotordesign.analyses.summary_keys import at, standard

    every = list(sweeps.values())

    def largest(values_of, names, key) -> dict:
        out = {}
        for j, n in enumerate(names):
            v, rpm = max((float(values_of(s)[i, j]), float(s.rpm[i])) for s in every
                         for i in range(len(s.rpm)))  # fmt: skip
            out[n] = at(v, rpm, key)
        return out

    first = every[0]
    bands = _bands(hysteresis.get(labels[0], []) if labels else [], grid_rpm)
    return standard(
        largest(lambda s: s.amplitudes, labels, "amplitude_m"),
        largest(lambda s: s.forces, first.force_names, "force_N"),
        largest(lambda s: s.element_forces, first.element_names, "force_N"),
        {n: max(float(s.measures[:, j].max()) for s in every)
         for j, n in enumerate(first.measure_names)},
        {"up": [b[1] for b in bands], "down": [b[0] for b in bands]},
        bands,
    )  # fmt: skip


def _bands(speeds_rpm: list[float], grid_rpm: np.ndarray) -> list[list[float]]:
    """Runs of consecutive grid speeds in ``speeds_rpm``, as [first, last] [rpm]."""
    on = np.isin(np.round(grid_rpm, 6), np.round(speeds_rpm, 6))
    out, start = [], None
    for i, flag in enumerate(list(on) + [False]):
        if flag and start is None:
            start = i
        elif not flag and start is not None:
            out.append([float(grid_rpm[start]), float(grid_rpm[i - 1])])
            start = None
    return out


def _peaks(s, labels) -> dict:
    out = {}
    for j, name in enumerate(labels):
        i = int(np.argmax(s.amplitudes[:, j]))
        out[name] = {"rpm": float(s.rpm[i]), "hz": float(s.hz[i]),
                     "amplitude_m": float(s.amplitudes[i, j])}  # fmt: skip
    return out


def _hysteresis(sweeps: dict, labels) -> dict:
    """Speeds [rpm] where the up and down sweeps differ by more than 1 %, per location, and at
    least one of them settled: where neither did (a quasi-periodic or chaotic motion, or a slow
    transient) the amplitudes are maxima over different stretches of the same kind of motion,
    and their difference says nothing about two coexisting states."""
    if set(sweeps) != {"up", "down"}:
        return {}
    up, down = sweeps["up"], sweeps["down"]
    rel = np.abs(up.amplitudes - down.amplitudes) / np.maximum(up.amplitudes, down.amplitudes)
    settled = up.converged | down.converged
    return {name: up.rpm[(rel[:, j] > 0.01) & settled].tolist() for j, name in enumerate(labels)}


def write_csv(path: Path, sweeps: dict, labels) -> None:
    """direction, rpm, Hz, revolutions, converged, period, amplitude per location [m], then per
    support the force on the casing [N], per nonlinear element its own force [N] (max over the
    period) and per SFD its max ε."""
    s0 = next(iter(sweeps.values()))
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["direction", "rpm", "hz", "revolutions", "converged", "period"]
                   + [f"{n}_amplitude_m" for n in labels]
                   + [f"force_{n}_N" for n in s0.force_names]
                   + [f"element_{n}_N" for n in s0.element_names]
                   + [f"eps_{n}" for n in s0.measure_names])  # fmt: skip
        for d, s in sweeps.items():
            for i in range(len(s.speeds)):
                extra = [row[i] for row in (s.forces, s.element_forces, s.measures) if len(row)]
                w.writerow([d, f"{s.rpm[i]:.6g}", f"{s.hz[i]:.6g}", int(s.revolutions[i]),
                            int(s.converged[i]), int(s.periods[i])]
                           + [f"{a:.8g}" for a in s.amplitudes[i]]
                           + [f"{x:.8g}" for r in extra for x in r])  # fmt: skip


def read_csv(path: Path) -> dict[str, tuple[np.ndarray, dict[str, np.ndarray]]]:
    """direction -> (rpm, {location: amplitude [m]})."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    head, body = rows[0], rows[1:]
    cols = {h[: -len("_amplitude_m")]: j for j, h in enumerate(head) if h.endswith("_amplitude_m")}
    out = {}
    for d in dict.fromkeys(r[0] for r in body):
        sel = np.array([[float(x) for x in r[1:]] for r in body if r[0] == d])  # all numeric
        out[d] = (sel[:, 0], {n: sel[:, j - 1] for n, j in cols.items()})
    return out


def combine(cases: list[tuple[dict, dict, Path]], out_dir: Path) -> dict:
    """Overlay every case's up/down curves per location (one figure per location)."""
    from rotordesign.plots.time_plots import plot_sweep

    curves: dict[str, list] = {}
    for values, _, case_dir in cases:
        path = Path(case_dir) / "sweep.csv"
        if not path.exists():
            continue
        label = case_label(values, case_dir)
        for d, (rpm, amps) in read_csv(path).items():
            for name, amp in amps.items():
                curves.setdefault(name, []).append((f"{label} {d}", rpm, amp))
    for name, cs in curves.items():
        plot_sweep(cs, name, "stepped sweeps").savefig(
            Path(out_dir) / f"sweep_overlay_{name}.png", dpi=120
        )
    return {"n_curves": max((len(c) for c in curves.values()), default=0)}
