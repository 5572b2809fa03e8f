"""Analysis ``fold_map``: the boundary of the bistable region in a (parameter, speed) plane.

An HB FRC is traced at the model's parameter value (e.g. the SFD clearance ``C``); one of its folds
is then continued in the parameter by :func:`rotordesign.analyses.hb_response.fold_boundary`
(minimally augmented fold system, :mod:`rotordesign.continuation.folds`). Both folds of a bistable
window lie on one fold curve: where it turns in the parameter the window closes ("cusp") — or the
branch is singular there and an isola detaches ("isola": bistability may survive off the branch).
``check_values`` re-traces plain FRCs at a few parameter values, whose folds must lie on the curve;
where the curve turns as an isola, the branches through its fold points at a check value that the
check FRC does not contain are traced too (:mod:`rotordesign.hb.isolas`), and their folds reported.

Writes ``fold_map.csv`` (parameter, fold speed [rpm, Hz], amplitude of the element's local orbit,
ε if the parameter is an SFD clearance), ``fold_map_checks.csv``, ``fold_map.png`` and the
starting FRC ``hb_frc.csv`` / ``hb_frc.png``.
"""

from __future__ import annotations

import csv
import dataclasses
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rotordesign.analyses.base import AnalysisContext
from rotordesign.analyses.hb_response import FoldCurve, fold_boundary, locations
from rotordesign.continuation import Settings
from rotordesign.hb import FRC, HarmonicBalance, frc, write_csv
from rotordesign.units import RPM


@dataclass(frozen=True)
class Options:
    element: str = "support1.sfd"  # nonlinear element whose parameter is continued
    param: str = "C"  # its force-law parameter
    param_end: float = 8.0e-5  # continue from the model's value towards this one
    fold: int = 0  # which fold of the starting FRC to continue (0: lowest arclength)
    check_values: tuple[float, ...] = ()  # parameter values where an FRC checks the curve
    speed_range_rpm: tuple[float, float] = (2000.0, 5000.0)  # of the starting FRC [rpm]
    n_harmonics: int = 1  # plus the static term
    n_time: int = 0  # AFT samples per period; 0: 8H + 8
    eps_limit: float = 0.97  # stop the FRC and the fold curve where an SFD's ε exceeds this
    max_step_rpm: float = 10.0  # FRC speed resolution
    curve_step_max: float = 0.02  # fold curve: largest arclength step (parameter range = 1)

    def __post_init__(self) -> None:
        lo, hi = self.speed_range_rpm
        if not 0 < lo < hi:
            raise ValueError(f"speed_range_rpm must be increasing and positive, got {lo}, {hi}")
        if self.n_harmonics < 1 or self.fold < 0 or not 0 < self.eps_limit < 1:
            raise ValueError(f"invalid fold_map options {self}")
        if not 0 < self.curve_step_max <= 0.2:
            raise ValueError(f"curve_step_max must be in (0, 0.2], got {self.curve_step_max}")


def check(options: Options, model) -> None:
    """The fold map traces harmonic balance branches: the supports must hold the rotor
    (:func:`rotordesign.analyses.hb_response.check`)."""
    from rotordesign.model.rest import check_held_statically

    check_held_statically(model, "harmonic balance")


def _frc(system, options: Options, locs, hb: HarmonicBalance | None = None) -> FRC:
    lo, hi = (s / RPM for s in options.speed_range_rpm)
    dlam = options.max_step_rpm / (options.speed_range_rpm[1] - options.speed_range_rpm[0])
    return frc(
        system, (lo, hi), locs, options.n_harmonics, options.n_time or None,
        Settings(step=0.01, step_max=0.05, max_dlam=dlam), "segments", options.eps_limit, hb=hb,
    )  # fmt: skip


def local_measures(hb: HarmonicBalance, curve: FoldCurve, element: str, param: str):
    """Max radius of the element's local (v, w) orbit along the curve, and ε = radius / C."""
    names = [e.name for e in hb.system.nonlinear]
    sl = hb.system.local_slices()[names.index(element)]
    radius = np.array(
        [np.linalg.norm(hb.local_orbit(x)[:, sl], axis=1).max() for x in curve.states]
    )
    eps = radius / curve.params if param == "C" else np.full(radius.size, np.nan)
    return radius, eps


def run(ctx: AnalysisContext, options: Options) -> dict:
    from rotordesign.model.assembly import assemble, rotor_system
    from rotordesign.plots.branches import plot_frc

    start = time.perf_counter()
    rotor = assemble(ctx.model)
    system = rotor_system(ctx.model, rotor)
    locs = locations(rotor, tuple(ctx.nodes))
    hb = HarmonicBalance(system, options.n_harmonics, options.n_time or None)
    p0 = float(hb.params[hb.param_index(options.element, options.param)])
    ctx.progress(f"fold_map: FRC at {options.param} = {p0:g}")
    result = _frc(system, options, locs, hb)
    ctx.out_dir.mkdir(parents=True, exist_ok=True)
    write_csv(result, ctx.out_dir / "hb_frc.csv")
    if ctx.figures:
        fig = plot_frc(result, title=f"{ctx.model.name}: HB FRC at {options.param} = {p0:g}")
        fig.savefig(ctx.out_dir / "hb_frc.png", dpi=120)
    if len(result.folds) <= options.fold:
        raise ValueError(
            f"the FRC at {options.param} = {p0:g} has {len(result.folds)} folds over "
            f"{options.speed_range_rpm[0]:g}-{options.speed_range_rpm[1]:g} rpm: no fold "
            f"{options.fold} to continue (the rotor is not bistable there; choose another start)"
        )
    ctx.progress(
        f"fold_map: continuing fold {options.fold} in {options.param} to {options.param_end:g}"
    )
    settings = Settings(
        step=0.005, step_max=options.curve_step_max, max_dlam=options.curve_step_max
    )
    curve = fold_boundary(
        hb, result, options.element, options.param, (p0, options.param_end), options.fold, settings
    )
    radius, eps = local_measures(hb, curve, options.element, options.param)
    checks, isolas = [], []
    for value in options.check_values:
        ctx.progress(f"fold_map: check FRC at {options.param} = {value:g}")
        system_v = _with_param(system, options, value)
        hb_v = HarmonicBalance(system_v, options.n_harmonics, options.n_time or None)
        checks.append((value, _frc(system_v, options, locs, hb_v)))
        found = isolas_from_turns(hb_v, checks[-1][1], curve, value, options, locs)
        isolas.append(found)
        for k, c in enumerate(found, 1):
            lo, hi = c.speeds.min() * RPM, c.speeds.max() * RPM
            folds = ", ".join(f"{f.speed * RPM:.1f}" for f in c.folds)
            ctx.progress(f"fold_map: isolated branch {k} at {options.param} = {value:g}: "
                         f"{lo:.0f}–{hi:.0f} rpm, folds {folds or 'none'} rpm")  # fmt: skip
    _write(ctx, curve, radius, eps, checks, options)
    if ctx.figures:
        _figure(ctx, curve, checks, options).savefig(ctx.out_dir / "fold_map.png", dpi=120)
    summary = {
        "start": {options.param: p0, "folds_rpm": [f.speed * RPM for f in result.folds]},
        "curve_status": curve.status,
        "n_points": int(curve.params.size),
        "param_range_traced": [float(curve.params.min()), float(curve.params.max())],
        "turns": [{"param": p, "rpm": w * RPM, "kind": k} for p, w, k in curve.turns],
        "eps_max_on_curve": float(np.nanmax(eps)) if eps.size else float("nan"),
        "checks": [
            {
                options.param: v,
                "folds_rpm": [f.speed * RPM for f in r.folds],
                "curve_rpm": _curve_speeds_at(curve, v),
                "isola_folds_rpm": [f.speed * RPM for c in found for f in c.folds],
            }
            for (v, r), found in zip(checks, isolas, strict=True)
        ],  # fmt: skip
        "time_s": time.perf_counter() - start,
    }
    from rotordesign.analyses.hb_forces import standard_keys

    summary.update(standard_keys(result))  # of the FRC at the start value
    ctx.progress(f"fold_map: {curve.params.size} curve points, {turns_text(curve, options.param)}")
    return summary


def param_scale(param: str) -> tuple[float, str]:
    """(factor, unit) the parameter is shown in: a clearance C in µm (it reads best so, and
    the case files keep it in m), any other parameter as it is."""
    return (1e6, "µm") if param == "C" else (1.0, "")


def turns_text(curve: FoldCurve, param: str) -> str:
    """The fold curve's turns for the progress line: kind, parameter (in its shown unit), speed."""
    if not curve.turns:
        return "no turns"
    scale, unit = param_scale(param)
    value = (lambda p: f"{p * scale:.2f} {unit}") if unit else (lambda p: f"{p:.5g}")
    parts = [f"{kind} at {param} = {value(p)} ({w * RPM:.1f} rpm)" for p, w, kind in curve.turns]
    return "turns: " + ", ".join(parts)


def _with_param(system, options: Options, value: float):
    """The same system with one force-law parameter changed (no reassembly)."""
    nl = []
    for e in system.nonlinear:
        if e.name == options.element:
            p = np.array(e.params, dtype=float)
            p[e.law.param_names.index(options.param)] = value
            e = dataclasses.replace(e, params=p)
        nl.append(e)
    return dataclasses.replace(system, nonlinear=tuple(nl))


def isolas_from_turns(hb, check: FRC, curve: FoldCurve, value: float, options, locs):
    """Branches at parameter ``value`` not connected to the check FRC, started where the fold
    curve turns as an isola: beyond the turn (on the side of the parameter the curve does not
    reach there) an isola has detached, and near the turn it passes close to the turn's state.
    Newton starts from that state scaled by 0.9–1.1, 1 % either side of the turn's speed (the
    branch is singular at the turn itself, and the main branch passes as close: on the
    Jeffcott SFD rotor 1 % below the turn's C the two differ by 0.5 % in ε there); the curve's
    own points at ``value`` are tried too, and the scaled starts of
    :func:`~rotordesign.hb.isolas.find_isolated_branches`. Nothing without an isola turn."""
    from rotordesign.hb.isolas import find_isolated_branches

    p, starts = curve.params, []
    for (p_turn, w_turn, kind), x_turn in zip(curve.turns, curve.turn_states, strict=True):
        near = int(np.argmin(np.abs(p - p_turn)))
        side = np.sign(np.mean(p[max(near - 3, 0) : near + 4]) - p_turn)  # where the curve is
        if kind == "isola" and np.sign(value - p_turn) == -side:
            starts += [(a * x_turn, f * w_turn) for a in (0.9, 0.95, 0.98, 1.02, 1.05, 1.1)
                       for f in (0.99, 1.01)]  # fmt: skip
    if not starts:
        return ()
    for i in range(p.size - 1):
        if (p[i] - value) * (p[i + 1] - value) <= 0 and p[i] != p[i + 1]:
            s = (value - p[i]) / (p[i + 1] - p[i])
            x = (1 - s) * curve.states[i] + s * curve.states[i + 1]
            w = (1 - s) * curve.speeds[i] + s * curve.speeds[i + 1]
            starts += [(x, w * 0.999), (x, w * 1.001)]
    lo, hi = (r / RPM for r in options.speed_range_rpm)
    dlam = options.max_step_rpm / (options.speed_range_rpm[1] - options.speed_range_rpm[0])
    found, _ = find_isolated_branches(
        hb, check, (lo, hi), locs, Settings(step=0.01, step_max=0.05, max_dlam=dlam),
        "segments", options.eps_limit, extra_starts=tuple(starts),
    )  # fmt: skip
    return found


def _curve_speeds_at(curve: FoldCurve, value: float) -> list[float]:
    """Fold speeds [rpm] where the traced curve crosses parameter ``value`` (interpolated)."""
    p, w, out = curve.params, curve.speeds, []
    for i in range(p.size - 1):
        if (p[i] - value) * (p[i + 1] - value) <= 0 and p[i] != p[i + 1]:
            s = (value - p[i]) / (p[i + 1] - p[i])
            out.append(float((w[i] + s * (w[i + 1] - w[i])) * RPM))
    return sorted(set(round(v, 6) for v in out))


def _write(ctx, curve: FoldCurve, radius, eps, checks, options: Options) -> None:
    with (ctx.out_dir / "fold_map.csv").open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow([options.param, "fold_speed_rpm", "fold_speed_hz", "local_radius_m", "eps"])
        for p, s, r, e in zip(curve.params, curve.speeds, radius, eps, strict=True):
            w.writerow(
                [f"{p:.9e}", f"{s * RPM:.6f}", f"{s / 2 / np.pi:.6f}", f"{r:.9e}", f"{e:.6f}"]
            )
    with (ctx.out_dir / "fold_map_checks.csv").open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow([options.param, "frc_fold_rpm", "frc_fold_kind", "frc_fold_sweep"])
        for v, r in checks:
            for f in r.folds:
                w.writerow([f"{v:.9e}", f"{f.speed * RPM:.6f}", f.kind, f.sweep])


def _figure(ctx, curve: FoldCurve, checks, options: Options):
    from rotordesign.plots.branches import plot_fold_curve

    scale, unit = param_scale(options.param)
    label = f"{options.element} {options.param}" + (f" [{unit}]" if unit else "")
    title = f"{ctx.model.name}: fold curve = boundary of the bistable region"
    fig = plot_fold_curve(curve.params * scale, curve.speeds, label, title=title)
    ax = fig.axes[0]
    for n, (v, r) in enumerate(checks):
        ax.plot([v * scale] * len(r.folds), [f.speed * RPM for f in r.folds], "ks", mfc="none",
                ms=6, label="folds of FRCs (check)" if n == 0 else None)  # fmt: skip
    for p, w, kind in curve.turns:
        ax.plot(p * scale, w * RPM, "x", color="k", ms=9)
        ax.annotate(f"{kind}\n{p * scale:.4g}{' ' + unit if unit else ''}, {w * RPM:.0f} rpm",
                    (p * scale, w * RPM), xytext=(6, -4), textcoords="offset points",
                    fontsize=8)  # fmt: skip
    ax.legend(fontsize=8) if checks else None
    return fig


def read_curve(path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(parameter, fold speed [rpm], ε) back from ``fold_map.csv``."""
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return data[:, 0], data[:, 1], data[:, 4]


def combine(cases: list[tuple[dict, dict, Path]], out_dir: Path) -> dict:
    """All fold curves of a grid (e.g. both folds, both directions in C) in one plane."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7, 4.8), layout="constrained")
    ax = fig.subplots()
    n, seen = 0, set()
    for _, summary, case_dir in cases:
        path = case_dir / "fold_map.csv"
        if not path.exists():
            continue
        p, rpm, _ = read_curve(path)
        key = next(k for k in summary.get("start", {"": 0}) if k != "folds_rpm")
        unit, unit_name = param_scale(key)  # clearances read best in µm
        p = p * unit
        ax.plot(
            p, rpm, "-", color="C3", lw=1.6, label="fold curve (continuation)" if n == 0 else None
        )
        n += 1
        for t in summary.get("turns", []):
            ax.plot(t["param"] * unit, t["rpm"], "kx", ms=9)
            text = (f"{t['kind']}: {key} = {t['param'] * unit:.4g}"
                    f"{' ' + unit_name if unit_name else ''}, {t['rpm']:.0f} rpm")  # fmt: skip
            xy = (t["param"] * unit, t["rpm"])
            ax.annotate(text, xy, xytext=(6, -10), textcoords="offset points", fontsize=8)
        for c in summary.get("checks", []):
            for r in c["folds_rpm"]:
                if (round(c[key], 12), round(r, 3)) in seen:
                    continue
                seen.add((round(c[key], 12), round(r, 3)))
                ax.plot(c[key] * unit, r, "ks", mfc="none", ms=6,
                        label="folds of FRCs (check)" if len(seen) == 1 else None)  # fmt: skip
    if n == 0:
        return {"n_curves": 0}
    ax.set_xlabel("SFD clearance C [µm]" if unit != 1.0 else key)
    ax.set_ylabel("fold speed [rpm]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("boundary of the bistable region: bistable between the fold speeds")
    fig.savefig(out_dir / "fold_map.png", dpi=120)
    return {"n_curves": n}
