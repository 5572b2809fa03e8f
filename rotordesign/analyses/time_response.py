"""Analysis ``time``: steady time response and orbits at chosen speeds (paper Figs 9, 11, 13,
17, 21), by time integration of the nonlinear rotor until the motion is periodic.

For each speed in ``speeds_rpm`` writes ``time_<rpm>rpm.csv`` (t [s], then v, w [m] per
location, then the force on the casing F_v, F_w [N] per support, over the last
``keep_revolutions`` revolutions; every ``trace_every``-th sample), ``history_<rpm>rpm.csv``
(max orbit radius and max force on the casing in every revolution, the transient) and
``time_<rpm>rpm.png`` (traces, orbits with the SFD clearance circle, force on the casing; at most
the last 30 kept revolutions). The summary gives, per speed, whether and after how many
revolutions a periodic state was detected, its period in revolutions (≥ 2: subharmonic), the
amplitude per location, the force on the casing per support and ε per SFD. A run that does not
settle within ``max_revolutions`` is reported as such, never as a steady state; its summary
then also says what the motion does over the kept revolutions: the range (min, max) of the
orbit radius per location (the envelope of a quasi-periodic motion) and the strongest lines of
its whirl spectrum (:mod:`rotordesign.integrate.spectrum`), from every sample.
"""

from __future__ import annotations

import csv
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rotordesign.analyses.base import AnalysisContext, check_steps_per_revolution
from rotordesign.model.loads import housing_centres
from rotordesign.units import RPM

FIGURE_REVOLUTIONS = 30  # the figure draws at most the last 30 kept revolutions


@dataclass(frozen=True)
class Options:
    speeds_rpm: tuple[float, ...] = (3000.0,)  # one run per speed [rpm]
    steps_per_revolution: int = 128  # Newmark's steps per revolution (IDAS/CVODES: output samples)
    tol: float = 1e-5  # periodic when the watched displacements repeat to this × the orbit size
    max_revolutions: int = 400  # give up on a steady state after this many (then: not settled)
    max_period: int = 4  # longest subharmonic looked for [revolutions]
    keep_revolutions: int = 8  # revolutions written and drawn
    integrator: str = "newmark"  # "newmark" | "idas" | "cvodes"
    newton: str = "full"  # Newmark: "full" | "modified"
    jit: bool = False  # Newmark: compile the step kernels to C (≈ 5 s once, ≈ 2.5× faster steps)
    start: str = "linear"  # "linear" (linearised harmonic response) | "rest"
    positions: tuple[float, ...] = ()  # extra output positions [m] besides the named nodes
    trace_every: int = 1  # write every k-th sample of the kept revolutions to time_<rpm>.csv

    def __post_init__(self) -> None:
        if not self.speeds_rpm or min(self.speeds_rpm) <= 0:
            raise ValueError(f"speeds_rpm must be positive, got {self.speeds_rpm}")
        if self.integrator not in ("newmark", "idas", "cvodes"):
            raise ValueError(f"integrator must be newmark, idas or cvodes: {self.integrator!r}")
        if self.start not in ("linear", "rest"):
            raise ValueError(f"start must be 'linear' or 'rest', got {self.start!r}")
        if self.trace_every < 1:
            raise ValueError(f"trace_every must be ≥ 1, got {self.trace_every}")
        check_steps_per_revolution(self.steps_per_revolution)


def make_integrator(name: str, newton: str = "full", jit: bool = False):
    from rotordesign.integrate import CasadiIntegrator, CasadiOptions, Newmark, NewmarkOptions

    if name == "newmark":
        return Newmark(NewmarkOptions(newton=newton, jit=jit))
    return CasadiIntegrator(CasadiOptions(plugin=name))


def outputs_of(ctx: AnalysisContext, rotor, positions: tuple[float, ...]):
    """(labels, (n_dof, 2m) placement, clearances by label) of the output locations."""
    from rotordesign.analyses.unbalance import output_locations

    locs = output_locations(ctx.model, tuple(ctx.nodes), positions)
    labels = tuple(locs)
    xs = [rotor.location(w) if isinstance(w, str) else float(w) for w in locs.values()]
    B = np.hstack([rotor.placement(x) for x in xs])
    clearances = {}
    for s in ctx.model.supports:
        if s.sfd is not None and s.name in locs:
            clearances[s.name] = s.sfd.C
    return labels, B, clearances


def run(ctx: AnalysisContext, options: Options) -> dict:
    from rotordesign.forces.transmitted import rotor_supports
    from rotordesign.integrate import SteadyStateOptions, linearised_start, steady_state
    from rotordesign.model.assembly import assemble, rotor_system
    from rotordesign.progress import progress

    start = time.perf_counter()
    rotor = assemble(ctx.model)
    system = rotor_system(ctx.model, rotor)
    labels, B, clearances = outputs_of(ctx, rotor, options.positions)
    supports = rotor_supports(ctx.model, system)
    nl = ", ".join(e.name for e in system.nonlinear) or "none (linear rotor)"
    ctx.progress(f"time: {system.n_dof} DOFs, nonlinear elements: {nl}; "
                 f"{options.integrator}, {options.steps_per_revolution} steps/rev")  # fmt: skip
    ss_opts = SteadyStateOptions(
        steps_per_revolution=options.steps_per_revolution,
        tol=options.tol,
        max_revolutions=options.max_revolutions,
        max_period=options.max_period,
        keep_revolutions=options.keep_revolutions,
    )
    out = Path(ctx.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    results = []
    integ = make_integrator(options.integrator, options.newton, options.jit)  # kernels reused
    for rpm in progress(options.speeds_rpm, len(options.speeds_rpm), "time"):
        speed = rpm / RPM
        q0, v0 = linearised_start(system, speed) if options.start == "linear" else (None, None)
        ss = steady_state(system, speed, B, integ, ss_opts, q0, v0, labels, supports)
        tag = f"{rpm:.6g}rpm"
        _write_trace(out / f"time_{tag}.csv", ss, labels, options.trace_every)
        _write_history(out / f"history_{tag}.csv", ss, labels)
        if ctx.figures:
            from rotordesign.plots.time_plots import plot_time_response

            tail = slice(-FIGURE_REVOLUTIONS * options.steps_per_revolution, None)
            traces = {n: ss.y[tail, 2 * j : 2 * j + 2] for j, n in enumerate(labels)}
            forces = {n: ss.force_trace[tail, 2 * j : 2 * j + 2]
                      for j, n in enumerate(ss.force_names)}  # fmt: skip
            state = f"period {ss.period} rev" if ss.converged else "NOT settled"
            fig = plot_time_response(
                ss.t[tail], traces, clearances,
                f"{ctx.model.name}: {rpm:.0f} rpm ({speed / (2 * np.pi):.2f} Hz), {state} "
                f"after {ss.revolutions} revolutions", housing_centres(system), forces,
            )  # fmt: skip
            fig.savefig(out / f"time_{tag}.png", dpi=120)
        amps = ", ".join(
            f"{n} {a * 1e6:.4g} µm" for n, a in zip(labels, ss.amplitudes, strict=True)
        )
        loads = ", ".join(f"{n} {f:.4g} N" for n, f in zip(ss.force_names, ss.forces, strict=True))
        verdict = f"period {ss.period}" if ss.converged else f"not settled (error {ss.error:.2g})"
        ctx.progress(f"time: {rpm:.0f} rpm: {verdict} after {ss.revolutions} rev; {amps}; "
                     f"force on the casing {loads}")  # fmt: skip
        results.append(_summary(rpm, ss, labels))
        if not ss.converged:
            rng = ", ".join(f"{n} {a * 1e6:.4g}–{b * 1e6:.4g} µm"
                            for n, (a, b) in results[-1]["radius_range_m"].items())  # fmt: skip
            top = [f"{f:.2f}" for f, _ in results[-1]["spectral_lines"][labels[0]][:4]]
            res = results[-1]["line_resolution_hz"]
            coarse = (f" (coarse: raise keep_revolutions, e.g. to {COARSE_LINES}, to resolve a "
                      "quasi-periodic motion's lines)"
                      if results[-1]["kept_revolutions"] < COARSE_LINES else "")  # fmt: skip
            ctx.progress(f"time: {rpm:.0f} rpm: over the last {results[-1]['kept_revolutions']} "
                         f"rev the orbit radius ranges {rng}; strongest lines at {labels[0]}: "
                         f"{', '.join(top)} Hz, ± {res / 2:.2g} Hz{coarse}")  # fmt: skip
    return {
        "speeds": results,
        "integrator": options.integrator,
        "n_dof": system.n_dof,
        "not_settled_rpm": [r["rpm"] for r in results if not r["converged"]],
        "time_s": time.perf_counter() - start,
        **standard_keys(results),
    }


def standard_keys(results: list[dict]) -> dict:
    """The standard summary keys over the speeds run (the largest of each, and where)."""
    from rotordesign.analyses.summary_keys import at, standard

    def largest(field: str, key: str) -> dict:
        names = dict.fromkeys(n for r in results for n in r[field])
        best = {n: max(results, key=lambda r, n=n: r[field].get(n, -np.inf)) for n in names}
        return {n: at(r[field][n], r["rpm"], key) for n, r in best.items()}

    eps = {
        n: max(r["eps_max"][n] for r in results) for n in (results[0]["eps_max"] if results else ())
    }
    return standard(
        largest("amplitude_m", "amplitude_m"), largest("force_max_N", "force_N"),
        largest("element_force_max_N", "force_N"), eps,
    )  # fmt: skip


def _summary(rpm: float, ss, labels) -> dict:
    out = {
        "rpm": float(rpm),
        "hz": float(ss.speed / (2 * np.pi)),
        "converged": ss.converged,
        "period_revolutions": ss.period,
        "revolutions": ss.revolutions,
        "error_estimate": ss.error,
        "amplitude_m": {n: float(a) for n, a in zip(labels, ss.amplitudes, strict=True)},
        "force_max_N": {n: float(f) for n, f in zip(ss.force_names, ss.forces, strict=True)},
        "element_force_max_N": dict(ss.element_forces),
        "eps_max": dict(ss.measures),
    }
    if not ss.converged:  # what the motion does instead: its envelope and its lines
        out.update(_unsettled_motion(ss, labels))
    if ss.means is not None:  # a static load: amplitudes are about this mean position
        out["mean_position_m"] = {n: [float(x) for x in m]
                                  for n, m in zip(labels, ss.means, strict=True)}  # fmt: skip
    return out


# fewer kept revolutions than this: the lines of a motion that does not settle are reported with
# a hint (the bin width is the speed / kept revolutions: 8 revolutions at 78 Hz are 10 Hz bins)
COARSE_LINES = 100


def _unsettled_motion(ss, labels, n_lines: int = 6) -> dict:
    """Over the kept revolutions of a run that did not settle: per location the range of the
    orbit radius (min and max of the cubic spline through the samples, the last sample taken as
    the end point) and the ``n_lines`` strongest lines of the whirl spectrum [Hz, m] (negative
    frequency: backward whirl), up to 4× the speed, and the spectrum's bin width [Hz] (the speed
    over the kept revolutions: a line's frequency is interpolated within a bin)."""
    from scipy.interpolate import CubicSpline

    from rotordesign.integrate.spectrum import lines, whirl_spectrum

    n = ss.y.shape[0]
    fine = CubicSpline(np.arange(n), ss.y, axis=0)(np.linspace(0, n - 1, 8 * (n - 1) + 1))
    r = np.hypot(fine[:, 0::2], fine[:, 1::2])
    dt = float(ss.t[1] - ss.t[0]) if n > 1 else 0.0
    freq, amp = whirl_spectrum(ss.y, dt, 4 * ss.speed / (2 * np.pi))
    return {
        "radius_range_m": {m: [float(r[:, j].min()), float(r[:, j].max())]
                           for j, m in enumerate(labels)},
        "spectral_lines": {m: [[f, a] for f, a in lines(freq, amp[:, j], 1e-3, n_lines)]
                           for j, m in enumerate(labels)},
        "kept_revolutions": int(round(n * dt * ss.speed / (2 * np.pi))),
        "line_resolution_hz": float(freq[1] - freq[0]) if freq.size > 1 else float("nan"),
    }  # fmt: skip


def _write_trace(path: Path, ss, labels, every: int = 1) -> None:
    """t, then v, w per location [m], then the force on the casing F_v, F_w per support [N]
    (every ``every``-th sample)."""
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["t_s"] + [f"{n}_{c}_m" for n in labels for c in ("v", "w")]
                   + [f"force_{n}_{c}_N" for n in ss.force_names for c in ("v", "w")])  # fmt: skip
        forces = ss.force_trace if len(ss.force_names) else np.zeros((len(ss.t), 0))
        for t, row, fr in zip(ss.t[::every], ss.y[::every], forces[::every], strict=True):
            w.writerow([f"{t:.9g}"] + [f"{x:.8g}" for x in row] + [f"{x:.8g}" for x in fr])


def _write_history(path: Path, ss, labels) -> None:
    """Per revolution: the max orbit radius per location [m], the max force per support [N]."""
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["revolution"] + [f"{n}_max_radius_m" for n in labels]
                   + [f"force_{n}_max_N" for n in ss.force_names])  # fmt: skip
        forces = (
            ss.force_history if len(ss.force_names) else np.zeros((len(ss.amplitude_history), 0))
        )
        for i, (row, fr) in enumerate(zip(ss.amplitude_history, forces, strict=True), 1):
            w.writerow([i] + [f"{x:.8g}" for x in row] + [f"{x:.8g}" for x in fr])
