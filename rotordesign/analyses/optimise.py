"""Analysis ``optimise``: Ipopt on the true peaks (amplitude, casing force, ε).

Design variables: SFD gaps and land lengths, support positions and stiffnesses.

The objective is the epigraph over the peaks of the ``objective`` outputs, each over its
baseline value (``force_support2``: the largest force the rotor puts on the casing at support 2;
``amplitude_c1``: the largest orbit at disk c1); ``limits`` bound peaks in their own units (m,
N, -), ε ≤ ``eps_max`` holds at every SFD, ``no_bistability`` forbids a fold on the branch.
``method: tracked`` follows the peaks from design to design (the augmented peak system: two
continuations per start, one to find the peaks, one to check the optimum); ``continuation``
traces the whole branch at every Ipopt evaluation. ``pareto_points`` adds an ε-constraint sweep:
the objective minimised with the ``pareto_outputs`` bounded by a common limit, each point
checked by a continuation. Writes ``designs.csv`` / ``designs.md`` (baseline, every start's
optimum, best grid point, reference design: variables, every output's peak and speed, change vs
baseline, evaluations), ``ipopt_history.csv``, ``grid.csv``, ``pareto.csv`` / ``pareto.png``,
``verification.csv``, ``frc_before.csv`` / ``frc_after.csv`` and ``optimise_frc.png`` (FRCs of
every objective and limited output before and after). The summary says loudly if verification
failed.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np

from rotordesign.analyses.base import AnalysisContext
from rotordesign.units import RPM


@dataclass(frozen=True)
class Variable:
    name: str  # supports.<s>.position | .sfd.C | .sfd.L | .k_bnl | .k_b
    lower: float
    upper: float
    initial: float | None = None

    def __post_init__(self) -> None:
        if not self.lower < self.upper:
            raise ValueError(f"lower {self.lower:g} must be below upper {self.upper:g}")
        if self.initial is not None and not self.lower <= self.initial <= self.upper:
            raise ValueError(
                f"initial: {self.initial:g} is outside [lower, upper] = "
                f"[{self.lower:g}, {self.upper:g}]"
            )


@dataclass(frozen=True)
class Options:
    variables: tuple[Variable, ...] = ()  # each {name: model path, lower, upper, initial}
    # outputs minimised together (amplitude_<node>, force_<support>, eps_<support>): the largest
    # of their peaks over the baseline's; empty: the amplitude at objective_nodes
    objective: tuple[str, ...] = ()
    objective_nodes: tuple[str, ...] = ()  # empty: the study's output nodes (or every support)
    # each: every objective peak over its own baseline peak; largest: over the largest baseline
    # peak among them (outputs of one kind: minimise the largest force any support passes on)
    normalise: Literal["each", "largest"] = "each"
    limits: dict[str, float] | None = None  # output -> upper bound on its peak [m, N or -]
    # tracked: the peaks solved inside the NLP (exact derivatives); continuation: an FRC per
    # evaluation (docs/optimise.md)
    method: Literal["tracked", "continuation"] = "tracked"
    speed_range_rpm: tuple[float, float] = (2000.0, 5000.0)  # where peaks are sought [rpm]
    n_harmonics: int = 3  # HB harmonics (plus the static term)
    n_time: int = 0  # 0: 8H + 8
    step: float = 0.05  # continuation (scaled arclength; peaks are refined, so coarse is fine)
    step_max: float = 0.2  # largest continuation step (scaled)
    n_peaks: int = 2  # epigraph slots per output (method continuation)
    eps_max: float = 0.9  # constraint: every SFD's ε ≤ this over the speed range
    no_bistability: bool = False  # constraint: no fold pair (bistable band) in the range
    bistability_margin: float = 0.02  # ... as: the unit branch tangent's speed part ≥ this
    max_iter: int = 25  # Ipopt iterations per start
    tol: float = 1e-5  # Ipopt's tolerance (scaled design and objective)
    multistart: int = 1  # starts: the initial design, then the centre and corners of the box
    grid_points: int = 0  # per variable for the brute-force baseline (0: none)
    pareto_points: int = 0  # ε-constraint sweep (0: none; else ≥ 2, the ends included)
    pareto_outputs: tuple[str, ...] = ()  # swept outputs (default: the amplitude limits')
    verify_newmark: bool = True  # check the optimum's peaks by a Newmark sweep too
    reference_design: dict[str, float] | None = None  # e.g. the paper's best case, for the table

    def __post_init__(self) -> None:
        from rotordesign.optimise.outputs import parse

        if not self.variables:
            raise ValueError("optimise: give at least one design variable under `variables`")
        lo, hi = self.speed_range_rpm
        if not 0 < lo < hi:
            raise ValueError(f"speed_range_rpm must be increasing and positive, got {lo}, {hi}")
        if not 0 < self.eps_max < 1:
            raise ValueError(f"eps_max must be in (0, 1), got {self.eps_max}")
        names = [v.name for v in self.variables]
        for i, name in enumerate(names):
            if name in names[:i]:
                raise ValueError(f"variables[{i}].name: {name!r} is given twice")
        for name in self.reference_design or {}:
            if name not in names:
                raise ValueError(
                    f"reference_design.{name}: not a design variable ({', '.join(names)})"
                )
        if self.objective and self.objective_nodes:
            raise ValueError("objective_nodes: give either objective or objective_nodes")
        kinds = {o.partition("_")[0] for o in self.objective} or {"amplitude"}
        if self.normalise == "largest" and len(kinds) > 1:
            raise ValueError("normalise: 'largest' needs objective outputs of one kind")
        for field in ("objective", "pareto_outputs"):
            for i, text in enumerate(getattr(self, field)):
                if "_" not in text:
                    raise ValueError(
                        f"{field}[{i}]: {text!r} is not an output name "
                        "(amplitude_<node>, force_<support> or eps_<support>)"
                    )
                parse(text)
        for name, value in (self.limits or {}).items():
            if not value > 0:
                raise ValueError(f"limits.{name}: must be positive, got {value:g}")
            if name.startswith("amplitude_") and value > MAX_ORBIT_LIMIT:
                raise ValueError(
                    f"limits.{name}: {value:g} m is no orbit limit (SI: metres; "
                    f"{value:g} µm is {value * 1e-6:g}, {value:g} mm is {value * 1e-3:g})"
                )
        if self.pareto_points == 1 or self.pareto_points < 0:
            raise ValueError(f"pareto_points must be 0 or ≥ 2, got {self.pareto_points}")
        if self.pareto_points and not (self.pareto_outputs or self._amplitude_limits()):
            raise ValueError("pareto_outputs: name the swept outputs (or give amplitude limits)")

    def _amplitude_limits(self) -> tuple[str, ...]:
        return tuple(n for n in self.limits or {} if n.startswith("amplitude_"))

    def sweep(self) -> tuple[str, ...]:
        return self.pareto_outputs or self._amplitude_limits()


MAX_ORBIT_LIMIT = 0.01  # [m]: an amplitude limit above 10 mm is a units slip (µm or mm as m)


def objective_outputs(options: Options, nodes: tuple[str, ...]) -> tuple[str, ...]:
    return options.objective or tuple(f"amplitude_{n}" for n in nodes)


def check(options: Options, model) -> None:
    """Check ``options`` against the study's model (called when the study is loaded): every
    design variable names a known field of an existing support (an SFD variable a support with
    an SFD), every output an existing node / support (with an SFD for ε). Raises ValueError
    ``field.path: reason``."""
    from rotordesign.model.rest import check_held_statically
    from rotordesign.optimise.design import _kind
    from rotordesign.optimise.outputs import parse

    _check_constant_coefficients(model)
    if not any(v.name.endswith((".k_b", ".position")) for v in options.variables):
        # harmonic balance needs the rotor held (K⁻¹); a design that moves a support or sets
        # k_b may hold it where the model does not (HB says so at the design it cannot solve)
        check_held_statically(model, "harmonic balance")
    supports = {s.name: s for s in model.supports}
    for i, v in enumerate(options.variables):
        try:
            support, field = _kind(v.name)
        except ValueError as e:
            reason = str(e).removeprefix("design variable ")
            raise ValueError(f"variables[{i}].name: {reason}") from None
        if support not in supports:
            have = ", ".join(supports)
            raise ValueError(f"variables[{i}].name: {v.name}: no support {support!r} ({have})")
        if field.startswith("sfd") and supports[support].sfd is None:
            raise ValueError(f"variables[{i}].name: {v.name}: support {support} has no SFD")
        _check_bounds(i, v, field, supports[support], model)
    names = {s.name for s in model.supports} | {m.name for m in model.masses}
    for i, node in enumerate(options.objective_nodes):
        if node not in names:
            have = ", ".join(sorted(names))
            raise ValueError(f"objective_nodes[{i}]: no support or mass {node!r} ({have})")
    fields = [("objective", i, n) for i, n in enumerate(options.objective)]
    fields += [("pareto_outputs", i, n) for i, n in enumerate(options.pareto_outputs)]
    fields += [("limits", n, n) for n in options.limits or {}]
    for field, where, text in fields:
        path = f"{field}[{where}]" if isinstance(where, int) else f"{field}.{where}"
        try:
            o = parse(text)
        except ValueError as e:
            raise ValueError(f"{path}: {e}") from None
        if o.kind == "amplitude" and o.location not in names:
            have = ", ".join(sorted(names))
            raise ValueError(f"{path}: no support or mass {o.location!r} ({have})")
        if o.kind != "amplitude" and o.location not in supports:
            raise ValueError(f"{path}: no support {o.location!r} ({', '.join(supports)})")
        if o.kind == "eps" and supports[o.location].sfd is None:
            raise ValueError(f"{path}: support {o.location} has no SFD")


def _check_constant_coefficients(model) -> None:
    """InputError at ``supports.<name>.speed_rpm`` (or ``seals.``) of the model file for a bearing
    or seal tabulated over speed: the design (symbolic) assembly builds K and C once, for every
    speed, so it cannot take a table yet. Found when the study is loaded (``check`` and ``run``),
    not after ``run`` has started the case."""
    from rotordesign.errors import InputError
    from rotordesign.model.config import COEFFICIENTS

    for group, items in (("supports", model.supports), ("seals", model.seals)):
        for item in items:
            if not item.tabulated:
                continue
            tables = [n for n in COEFFICIENTS if isinstance(getattr(item, n), tuple)]
            raise InputError(
                model.source or model.name,
                f"{group}.{item.name}.speed_rpm",
                f"{', '.join(tables)} tabulated over speed: the optimise analysis needs constant "
                "coefficients (its design assembly does not interpolate a table yet); for the "
                "optimisation give each one value, e.g. the table's value at the operating speed, "
                "in a copy of the model without speed_rpm (the other analyses take the table)",
            )


def _check_bounds(i: int, v, field: str, support, model) -> None:
    """The model's own rules at both ends of a design variable's range: a design the optimiser
    may reach must be a model the loader would accept (an SFD clearance below its radius, a
    support on the shaft, no negative stiffness or land length)."""
    where = f"variables[{i}]"
    if field in ("k_b", "k_bnl") and v.lower < 0:
        raise ValueError(f"{where}.lower: {v.name}: {v.lower:g} N/m is negative")
    if field == "position" and not (0.0 <= v.lower and v.upper <= model.length):
        raise ValueError(
            f"{where}: {v.name}: [{v.lower:g}, {v.upper:g}] m leaves the shaft "
            f"(0 … {model.length:g} m)"
        )
    if field in ("sfd.C", "sfd.L") and v.lower <= 0:
        raise ValueError(f"{where}.lower: {v.name}: {v.lower:g} m must be positive")
    if field == "sfd.C" and v.upper >= support.sfd.R:
        raise ValueError(
            f"{where}.upper: {v.name}: {v.upper:g} m is not below the damper radius "
            f"R = {support.sfd.R:g} m (a clearance in µm is 1e-6 m)"
        )


def starts(lower: np.ndarray, upper: np.ndarray, p0: np.ndarray, n: int) -> list[np.ndarray]:
    """p0, then the box centre, then corners pulled 20 % inwards (deterministic multistart)."""
    out, m = [np.asarray(p0, dtype=float)], lower.size
    design = lambda z: lower + np.asarray(z) * (upper - lower)  # noqa: E731
    if n > 1:
        out.append(design(np.full(m, 0.5)))
    corners = np.array(np.meshgrid(*[[0.2, 0.8]] * m)).reshape(m, -1).T
    out += [design(c) for c in corners]
    return out[:n]


def linear_peaks(space, nodes, speed_range, n: int = 1500):
    """Linear rotor (every SFD and cubic element removed): (peak per node, speeds, curves)."""
    from rotordesign.model.assembly import rotor_system
    from rotordesign.optimise.sensitivity import orbit_max

    s = rotor_system(space.model, space.rotor, nonlinear=False)
    K, M, C, G = (m.toarray() if hasattr(m, "toarray") else m for m in (s.K, s.M, s.C, s.G))
    pl = np.hstack([space.rotor.placement(space.rotor.location(m)) for m in nodes])
    f = s.excitation.f_cos - 1j * s.excitation.f_sin
    speeds = np.linspace(*speed_range, n)
    curves = {m: np.zeros(n) for m in nodes}
    for i, w in enumerate(speeds):
        q = np.linalg.solve(K - w * w * M + 1j * w * (C + w * G), w**s.excitation.power * f)
        P = pl.T @ q
        for j, m in enumerate(nodes):
            curves[m][i] = orbit_max(np.vstack([[0, 0], P[2 * j : 2 * j + 2]]))[0]
    return {m: float(c.max()) for m, c in curves.items()}, speeds, curves


def run(ctx: AnalysisContext, options: Options) -> dict:
    from rotordesign.analyses import optimise_report as report
    from rotordesign.continuation import Settings
    from rotordesign.optimise import (
        DesignProblem,
        DesignSpace,
        OptimiseSettings,
        PeakEvaluator,
        PeakSettings,
        grid_search,
        optimise,
        optimise_tracked,
        verify,
    )
    from rotordesign.optimise import Variable as DV
    from rotordesign.optimise.outputs import parse
    from rotordesign.optimise.pareto import pareto_front

    start = time.perf_counter()
    out = Path(ctx.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    model = ctx.model
    supports = tuple(s.name for s in model.supports)
    nodes = options.objective_nodes or tuple(ctx.nodes) or supports
    objective = objective_outputs(options, nodes)
    limits = dict(options.limits or {})
    sweep = options.sweep() if options.pareto_points else ()
    wanted = tuple(dict.fromkeys((*objective, *limits, *sweep)))
    outputs = [parse(n) for n in wanted]
    located = [o.location for o in outputs if o.kind != "eps"]
    locations = tuple(dict.fromkeys((*located, *nodes, *(ctx.nodes or ()), *supports)))
    variables = [DV(v.name, v.lower, v.upper, v.initial) for v in options.variables]
    space = DesignSpace(model, variables, locations)
    w = tuple(r / RPM for r in options.speed_range_rpm)
    cont = Settings(step=options.step, step_max=options.step_max)
    ps = PeakSettings(w, options.n_harmonics, options.n_time or None, options.n_peaks,
                      continuation=cont)  # fmt: skip
    ev = PeakEvaluator(space, ps, outputs, tangent=options.no_bistability)
    p0 = space.baseline()
    said = f"; limits {limits}" if limits else ""
    ctx.progress(f"optimise: {space.rotor.n_dof} DOFs, H = {ps.n_harmonics}, variables "
                 f"{', '.join(space.names)}; minimise {', '.join(objective)}{said}; "
                 f"method {options.method}")  # fmt: skip
    base = ev.evaluate(p0, gradient=True)
    if base.status != "COMPLETED":
        raise RuntimeError(f"optimise: the baseline's branch is incomplete: {base.message}")
    reference = {n: base.top(n).value for n in objective}
    if options.normalise == "largest":
        reference = dict.fromkeys(objective, max(reference.values()))
    settings = OptimiseSettings(options.eps_max, options.no_bistability, options.bistability_margin,
                                options.max_iter, options.tol, n_peaks=options.n_peaks)  # fmt: skip
    problem = DesignProblem(ev, settings, reference, limits)
    results = []
    for k, p_start in enumerate(starts(space.lower, space.upper, p0, options.multistart)):
        ctx.progress(f"optimise: start {k + 1}/{options.multistart} at {p_start}")
        try:
            if options.method == "tracked":
                first = base if k == 0 else None  # the baseline's continuation starts start 1
                r = optimise_tracked(ev, settings, reference, limits, p0=p_start, start=first,
                                     progress=ctx.progress, count_start=k == 0)  # fmt: skip
            else:
                r = optimise(problem, p_start, ctx.progress)
        except RuntimeError as err:  # a start whose branch cannot be traced: reported, skipped
            ctx.progress(f"optimise: start {k + 1} failed: {err}")
            continue
        results.append(r)
        ctx.progress(f"optimise: start {k + 1} ended at {r.p}, objective {r.objective:.6f} "
                     f"({r.status}; feasible {r.feasible}; {r.evaluations['continuation_runs']} "
                     f"continuations)")  # fmt: skip
    if not results:
        raise RuntimeError("optimise: every Ipopt start failed (see the progress log)")
    results.sort(key=lambda r: (not r.feasible, r.objective))
    best = results[0]
    grid = grid_search(problem, options.grid_points, ctx.progress) if options.grid_points else None
    front = []
    if options.pareto_points:
        # the front's unbounded end is the optimum itself only if no swept output was limited
        first = None if any(n in limits for n in sweep) else best
        front = pareto_front(ev, settings, reference, sweep, limits, best.evaluation,
                             options.pareto_points, first=first, progress=ctx.progress)  # fmt: skip
    ctx.progress("optimise: verifying the optimum by continuation and Newmark")
    checked = (*objective, *limits)
    # every output node is reported (frc_before/after.csv, the summary), not only those checked
    extra = tuple(f"force_{s}" for s in supports) + tuple(f"amplitude_{n}" for n in locations)
    ver = verify(space, best.p, ps, {n: best.peaks[n] for n in checked},
                 newmark=options.verify_newmark, progress=ctx.progress, extra=extra)  # fmt: skip
    before = verify(space, p0, ps, {n: base.top(n).value for n in checked}, newmark=False,
                    progress=ctx.progress, extra=extra)  # fmt: skip
    rows = [report.row("baseline", space.names, base, reference, {})]
    for k, r in enumerate(results):
        rows.append(report.result_row(f"ipopt start {k + 1}", space.names, r, reference))
    if grid is not None:
        pg, _ = grid.best
        rows.append(report.row("best grid point", space.names, ev.evaluate(pg, False), reference,
                               grid.evaluations))  # fmt: skip
    reference_eval = None
    if options.reference_design:
        pr = p0.copy()
        for name, value in options.reference_design.items():
            pr[space.names.index(name)] = value
        reference_eval = ev.evaluate(pr, False)
        rows.append(report.row("reference design", space.names, reference_eval, reference, {}))
    amp_nodes = tuple(o.location for o in outputs if o.kind == "amplitude")
    linear = linear_peaks(space, amp_nodes, w)[0] if amp_nodes else {}
    for row in rows:
        for n, a in linear.items():
            row[f"change_vs_linear_amplitude_{n}_%"] = 100 * (row[f"amplitude_{n}_m"] / a - 1)
    report.write(out, results, rows, grid, ver, before, space.names, front, sweep, objective)
    if ctx.figures:
        report.figures(out, before, ver, checked, model.name, results, front, sweep, objective,
                       base, limits, reference_eval)  # fmt: skip
    summary = report.summary(space, best, base, reference, objective, limits, ver, results, grid,
                             front, linear, ps, options)  # fmt: skip
    summary["time_s"] = time.perf_counter() - start
    ctx.progress(f"optimise: {summary['verification']}")
    ctx.progress(f"optimise: optimum {summary['optimum_text']}; objective {best.objective:.6g} "
                 f"(Ipopt {best.status})")  # fmt: skip
    for b in summary["bounds_active"]:
        ctx.progress(f"optimise: {b['note']}")
    verdict = "PASS" if summary["passed"] else "FAIL"
    ctx.progress(f"optimise: {verdict}: {summary['verdict']}")
    return summary
