"""Tables, figures and the summary of the ``optimise`` analysis (:mod:`.optimise` runs it).

Column names carry the unit: ``amplitude_c1_m``, ``force_support2_N``, ``eps_support2`` (-), and
``<output>_rpm`` where its peak is; ``change_<output>_%`` against the baseline for the objective.
"""

from __future__ import annotations

import csv
from dataclasses import replace
from pathlib import Path

import numpy as np

from rotordesign.units import RPM

UNIT_SUFFIX = {"amplitude": "_m", "force": "_N", "eps": ""}


def column(name: str) -> str:
    return name + UNIT_SUFFIX[name.partition("_")[0]]


def row(label, names, e, reference, counts) -> dict:
    """One design: variables, every output's peak and speed, change of the objective outputs."""
    out = {"design": label, **{n: float(v) for n, v in zip(names, e.p, strict=True)}}
    for name, peaks in e.peaks.items():
        out[column(name)] = peaks[0].value
        out[f"{name}_rpm"] = peaks[0].speed * RPM
    for name, ref in reference.items():
        out[f"change_{name}_%"] = 100 * (e.top(name).value / ref - 1)
    out["min_tangent"] = e.min_tangent
    out.update(counts or {})
    return out


def result_row(label, names, r, reference) -> dict:
    out = row(label, names, r.evaluation, reference, r.evaluations)
    out["ipopt_status"] = r.status
    out["feasible"] = r.feasible
    return out


def write(out: Path, results, rows, grid, ver, before, names, front, sweep, objective) -> None:
    from rotordesign.hb import write_csv

    with (out / "ipopt_history.csv").open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["start", "round", "iter", "objective", "inf_pr", "inf_du"])
        for k, r in enumerate(results):
            for h in r.history:
                w.writerow([k + 1, h.get("round", 1), h["iter"], f"{h['objective']:.9g}",
                            f"{h['inf_pr']:.3e}", f"{h['inf_du']:.3e}"])  # fmt: skip
    _table(out / "designs.csv", rows)
    (out / "designs.md").write_text(_markdown(rows))
    if grid is not None:
        with (out / "grid.csv").open("w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow([*names, "objective", "feasible"])
            for p, o, f in zip(grid.points, grid.objective, grid.feasible, strict=True):
                w.writerow([*map(float, p), f"{o:.9g}", int(f)])
    _table(out / "verification.csv", ver.rows)
    if front:
        _table(out / "pareto.csv", pareto_rows(front, names, sweep, objective))
    write_csv(before.frc, out / "frc_before.csv")
    write_csv(ver.frc, out / "frc_after.csv")


def pareto_rows(front, names, sweep, objective) -> list[dict]:
    rows = []
    for k, pt in enumerate(front, start=1):
        r = pt.result
        rows.append({
            "point": k, "sweep_limit": pt.limit, "sweep_peak": pt.sweep_peak,
            **{column(n): v for n, v in pt.objective_peaks.items()},
            **{n: float(v) for n, v in zip(names, r.p, strict=True)},
            **{column(n): r.peaks[n] for n in sweep},
            "feasible": r.feasible,
            "closing_check_rel_diff": r.evaluations.get("closing_check_rel_diff"),
            "verified_by_continuation": pt.verified,
            "continuation_runs": r.evaluations.get("continuation_runs"),
            "tracked_peak_solves": r.evaluations.get("tracked_peak_solves"),
        })  # fmt: skip
    return rows


def _table(path: Path, rows: list[dict]) -> None:
    keys = list(dict.fromkeys(k for r in rows for k in r))
    with path.open("w", newline="") as fh:
        w = csv.DictWriter(fh, keys)
        w.writeheader()
        w.writerows(rows)


def _markdown(rows) -> str:
    keys = list(dict.fromkeys(k for r in rows for k in r))
    fmt = lambda v: f"{v:.5g}" if isinstance(v, float) else str(v)  # noqa: E731
    lines = ["| " + " | ".join(keys) + " |", "|" + "---|" * len(keys)]
    lines += ["| " + " | ".join(fmt(r.get(k, "")) for k in keys) + " |" for r in rows]
    return "\n".join(lines) + "\n"


def figures(out: Path, before, ver, checked, name, results, front, sweep, objective, base,
            limits=None, reference_design=None):  # fmt: skip
    from rotordesign.plots.optimise_plots import plot_before_after, plot_history, plot_pareto

    labelled = ver.labelled and before.labelled
    curves = []
    for v in (before, ver):
        frc = v.frc if labelled else replace(v.frc, stable=np.ones_like(v.frc.stable))
        curves.append((frc, v.values))
    title = name + ("" if labelled else " (stability not labelled)")
    fig = plot_before_after(*curves, checked, title, limits)
    fig.savefig(out / "optimise_frc.png", dpi=120)
    plot_history(results).savefig(out / "ipopt_history.png", dpi=120)
    if front:
        fig = plot_pareto(front, sweep, objective, base, title, results[0].evaluation,
                          reference_design)  # fmt: skip
        fig.savefig(out / "pareto.png", dpi=120)


def engineer(name: str, value: float) -> str:
    """A design variable's value in the units a designer reads it in: an SFD clearance in µm,
    a land length in mm, a position in m (0.1 mm), a stiffness in N/m (N/m³ cubic)."""
    if name.endswith(".sfd.C"):
        return f"{value * 1e6:.4g} µm"
    if name.endswith(".sfd.L"):
        return f"{value * 1e3:.4g} mm"
    if name.endswith(".position"):
        return f"{value:.4f} m"
    return f"{value:.4g} N/m³" if name.endswith(".k_bnl") else f"{value:.4g} N/m"


def _output_value(name: str, value: float) -> str:
    kind = name.partition("_")[0]
    if kind == "amplitude":
        return f"{value * 1e6:.4g} µm"
    return f"{value:.4g} N" if kind == "force" else f"{value:.4g}"


# Ipopt's stopping, for telling a variable on a bound from one near it. Ipopt is an interior
# point method: it never lands on a bound (bound_push moves its start inside, and its bounds are
# relaxed by bound_relax_factor = 1e-8), it stops when, among others, the complementarity
# s·λ of each bound is at most about ``tol`` (s the slack, λ the bound's multiplier in the
# scaled design z ∈ [0, 1], the objective normalised to ~1). An active bound with λ ≥ 0.1 so
# ends within tol/λ ≤ 10·tol of its range; measured at tol = 1e-5: 2.3e-6 of the range (a trial
# user's brgB position, missed by the old 1e-6) and 1.7e-6 with λ = 0.031 (the stand-in rotor).
# A weaker bound (λ < 0.1: the whole range moves the objective by less than a tenth) may end
# further in and is not called active. The multiplier itself is not the test: an Ipopt run
# stopped by max_iter has large multipliers far from any bound.
BOUND_TOL_FACTOR = 10.0
BOUND_RELAX = 1e-8  # Ipopt's default bound_relax_factor


def on_bounds(names, p, lower, upper, tol: float, multipliers=()) -> list[dict]:
    """The design variables that ended on a bound (within ``BOUND_TOL_FACTOR`` · Ipopt's ``tol``
    of their range): name, which bound, value, the slack as a fraction of the range, and Ipopt's
    multiplier of that bound (d objective / d(fraction of the range), NaN if unknown)."""
    out = []
    lam = np.asarray(multipliers, dtype=float)
    for i, (n, v, lo, hi) in enumerate(zip(names, p, lower, upper, strict=True)):
        z = (float(v) - lo) / (hi - lo)
        side, slack = ("lower", z) if z <= 0.5 else ("upper", 1.0 - z)
        if slack <= max(BOUND_TOL_FACTOR * tol, BOUND_RELAX):
            mult = abs(float(lam[i])) if lam.size == len(names) else float("nan")
            out.append({"variable": n, "bound": side, "value": float(v),
                        "bound_value": float(lo if side == "lower" else hi),
                        "slack_of_range": float(max(slack, 0.0)), "multiplier": mult})  # fmt: skip
    return out


def bound_note(entry: dict) -> str:
    """One variable on a bound, and what that means, for the log and the summary."""
    n, lam = entry["variable"], entry["multiplier"]
    gain = "" if not np.isfinite(lam) else (
        f"; Ipopt's bound multiplier {lam:.3g}: widening it by a tenth of its range would lower "
        f"the objective by about {0.1 * lam:.2g} (to first order)"
    )  # fmt: skip
    return (
        f"{n} = {engineer(n, entry['value'])} ended on its {entry['bound']} bound "
        f"{engineer(n, entry['bound_value'])} ({entry['slack_of_range']:.1e} of its range "
        "inside: Ipopt stops just inside an active bound): the bound is active, the optimum "
        f"would go further; widen it if the design allows{gain}"
    )


def infeasibility(best, limits, eps_max: float, no_bistability: bool, margin: float) -> list:
    """Why an optimum is infeasible: each violated limit with its value, in the output's unit."""
    e, out = best.evaluation, []
    if e.status != "COMPLETED":
        out.append(f"the branch is incomplete ({e.status})")
    for n, lim in limits.items():
        value = e.top(n).value
        if value > lim * (1 + 1e-6):
            out.append(f"{n} {_output_value(n, value)} > limit {_output_value(n, lim)}")
    for n, value in best.peaks.items():
        if n.startswith("eps_") and n not in limits and value > eps_max * (1 + 1e-6):
            out.append(f"{n} {value:.4g} > eps_max {eps_max:g}")
    if no_bistability and e.min_tangent < margin - 1e-6:
        out.append(f"the branch folds (τ_min {e.min_tangent:.3g} < {margin:g})")
    return out


def summary(space, best, base, reference, objective, limits, ver, results, grid, front, linear,
            settings, options=None) -> dict:  # fmt: skip
    """The analysis summary: the optimum, its verification, the standard case keys, and the
    verdict: ``passed`` (the study table's PASS / FAIL column) only for a feasible, verified
    optimum; ``verdict`` says why not (INFEASIBLE and the violated limits, VERIFICATION FAILED,
    NOT VERIFIED BY NEWMARK)."""
    from rotordesign.analyses.hb_response import summarise

    tol = options.tol if options is not None else 1e-5
    eps_max = options.eps_max if options is not None else 0.9
    e = best.evaluation
    bounds = on_bounds(space.names, best.p, space.lower, space.upper, tol,
                       best.bound_multipliers)  # fmt: skip
    out = {
        "variables": list(space.names),
        "objective_outputs": list(objective),
        "limits": dict(limits),
        "baseline": dict(zip(space.names, map(float, base.p), strict=True)),
        "optimum": dict(zip(space.names, map(float, best.p), strict=True)),
        "objective": best.objective,
        "optimum_text": ", ".join(
            f"{n} = {engineer(n, float(v))}" for n, v in zip(space.names, best.p, strict=True)
        ),
        "at_bounds": [b["variable"] for b in bounds],
        "bounds_active": [{**b, "note": bound_note(b)} for b in bounds],
        "peaks_at_optimum": {
            n: {"value": e.top(n).value, "rpm": e.top(n).speed * RPM} for n in e.peaks
        },  # fmt: skip
        "change_percent": {n: 100 * (best.peaks[n] / ref - 1) for n, ref in reference.items()},
        "linear_peak_m": linear,
        "ipopt_status": best.status,
        "feasible": best.feasible,
        "evaluations": best.evaluations,
        "starts": [
            {"p0": list(map(float, r.p0)), "p": list(map(float, r.p)), "objective": r.objective}
            for r in results
        ],  # fmt: skip
        "verified": ver.ok,
        "verification_state": ver.state,  # verified | failed | unverified (Newmark could not check)
        "verification": ver.message,
        **_standard(space, best, ver, settings),
        "optimum_frc": {k: v for k, v in summarise(ver.frc).items() if k != "crossing"},
    }
    if grid is not None:
        pg, og = grid.best
        out["grid"] = {
            "best": list(map(float, pg)),
            "objective": og,
            "evaluations": grid.evaluations,
            "optimum_at_least_as_good": bool(best.objective <= og + 1e-9),
        }
    if front:
        out["pareto"] = {
            "points": len(front),
            "verified_by_continuation": all(pt.verified for pt in front),
            "sweep_peak": [pt.sweep_peak for pt in front],
            "objective_peaks": [pt.objective_peaks for pt in front],
        }
    if not best.feasible:
        out["verification"] = "INFEASIBLE OPTIMUM (constraints violated): " + ver.message
    why = []
    if not best.feasible:
        margin = options.bistability_margin if options is not None else 0.02
        reasons = infeasibility(best, limits, eps_max, bool(options and options.no_bistability),
                                margin)  # fmt: skip
        why.append("INFEASIBLE" + (f" ({'; '.join(reasons)})" if reasons else ""))
    if ver.state == "failed":
        why.append("VERIFICATION FAILED")
    elif ver.state == "unverified":
        why.append("NOT VERIFIED BY NEWMARK")
    out["passed"] = not why  # the study table's verdict column: PASS / FAIL, as api684's
    out["verdict"] = "; ".join(why) if why else "feasible and verified"
    return out


def _standard(space, best, ver, settings) -> dict:
    """The standard case keys (:mod:`rotordesign.analyses.summary_keys`) at the optimum, from its
    verification FRC (stable points; all points where stability could not be labelled) and the
    casing forces along it."""
    from rotordesign.analyses.hb_forces import branch_forces, standard_keys
    from rotordesign.forces.transmitted import rotor_supports
    from rotordesign.hb import HarmonicBalance

    frc = ver.frc if ver.labelled else replace(ver.frc, stability_evaluated=False)
    system = space.system(best.p)
    hb = HarmonicBalance(system, settings.n_harmonics, settings.n_time)
    table = branch_forces(hb, frc, rotor_supports(space.model, system))
    return standard_keys(frc, [table])
