"""The hb analysis's bifurcation outputs: the classified bifurcations of every branch and the
branches born at them (sub-harmonic ones at period doublings, quasi-periodic ones at
Neimark–Sacker points).

Writes ``hb_bifurcations.csv`` (one row per fold, branch point, period doubling and
Neimark–Sacker point of every branch: speed, amplitudes, crossing multiplier, secondary
frequency; see :func:`rotordesign.bifurcations.write_csv`), ``hb_frc_period<ν>_<k>.csv`` per
sub-harmonic branch (the ``hb_frc.csv`` columns; amplitudes are the max orbit radius over the
ν revolutions of its period) and ``hb_torus<k>.csv`` per quasi-periodic branch (speed, second
frequency, radius envelope per location; see :func:`rotordesign.hb.torus_branch.write_csv`).
Branch labels: ``main``, ``crossing<k>``, ``period<ν>_<k>``; tori ``torus<k>``.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from rotordesign.bifurcations import NEIMARK_SACKER
from rotordesign.bifurcations import write_csv as write_bifurcations
from rotordesign.hb.frc import FRC, with_isolas, write_csv
from rotordesign.hb.torus_branch import write_csv as write_torus
from rotordesign.hb.truncation import HARMONIC_TOL
from rotordesign.units import RPM


def branches(result: FRC) -> list[tuple[str, FRC]]:
    """Every branch of the result with its label (:meth:`~rotordesign.hb.frc.FRC.branches`)."""
    return result.branches()


@dataclass(frozen=True)
class BranchSearch:
    """Which branches beside the traced one an analysis looks for."""

    subharmonic: bool = True  # period-2k branches at period doublings (k ≤ 2)
    quasiperiodic: bool = True  # tori at Neimark–Sacker points of period-1 branches
    torus_harmonics: int = 3
    isolas: bool = True  # HB solves from scaled states at five speeds (rotordesign.hb.isolas)
    isola_time_runs: bool = False  # ... and time runs from the scaled orbits (slow)
    harmonic_tol: float = HARMONIC_TOL  # share of a torus start's orbit the torus basis may drop


def extend(hb, result: FRC, speed_range, locations, settings, stability, eps_limit,
           search: BranchSearch = BranchSearch()) -> tuple[FRC, dict]:  # fmt: skip
    """(``result`` with the isolated branches, the sub-harmonic branches of the period
    doublings and the tori of the Neimark–Sacker points of its period-1 branches traced — a
    message in its warnings where switching failed or a torus could not be computed —, the
    isola search's report or {})."""
    from rotordesign.hb.isolas import find_isolated_branches
    from rotordesign.hb.subharmonic import trace_subharmonics
    from rotordesign.hb.torus_branch import trace_torus
    from rotordesign.stability import floquet_model

    failed: list[str] = []
    report: dict = {}
    if search.isolas:
        isolas, rep = find_isolated_branches(
            hb, result, speed_range, locations, settings, stability, eps_limit,
            time_runs=search.isola_time_runs,
        )  # fmt: skip
        result, report = (with_isolas(result, isolas) if isolas else result), rep.as_dict()
    if not result.stability_evaluated:
        return replace(result, warnings=result.warnings + tuple(not_located(result))), report
    if search.subharmonic:
        subs, failed = trace_subharmonics(
            hb, result, speed_range, locations, settings, stability, eps_limit
        )
        result = replace(result, subharmonic=subs)
    tori = []
    if search.quasiperiodic and hb.system.speed_dependent:  # the torus HB has no K(Ω), C(Ω)
        ns = [b for _, c in branches(result) if c.period == 1 for b in c.bifurcations
              if b.kind == NEIMARK_SACKER]  # fmt: skip
        if ns:
            names = ", ".join(e.name for e in hb.system.speed_dependent)
            at = ", ".join(f"{b.speed * RPM:.1f}" for b in ns)
            failed.append(f"Neimark–Sacker point(s) at {at} rpm: no torus traced (the torus HB "
                          f"does not support elements tabulated over speed: {names}); a time "
                          "run shows the motion there")  # fmt: skip
    elif search.quasiperiodic:
        model = floquet_model(hb, max(speed_range))
        for _, c in branches(result):
            mine = []  # this branch's tori: one that shrank back at b is b's family already
            for b in c.bifurcations if c.period == 1 else ():
                if b.kind != NEIMARK_SACKER or any(t.ends_at(b.speed) for t in mine):
                    continue
                t = trace_torus(hb.system, hb, model, b, speed_range, locations,
                                search.torus_harmonics, settings, eps_limit)  # fmt: skip
                tori.append(t)
                mine.append(t)
                if t.status not in ("COMPLETED", "STOPPED"):
                    failed.append(f"torus from {b.speed * RPM:.1f} rpm: {t.message}")
                    continue
                H, HT = hb.n_harmonics, search.torus_harmonics
                if (cut := torus_truncation(hb, b.state, HT)) > search.harmonic_tol:
                    failed.append(
                        f"torus from {b.speed * RPM:.1f} rpm: harmonics {HT + 1}–{H} carry "
                        f"{100 * cut:.2g} % of the periodic orbit there (at the nonlinear "
                        f"coordinates), and the torus basis |j| + |l| ≤ {HT} (torus_harmonics) "
                        "leaves them out, so this torus is one of a coarser model than the "
                        f"periodic branch it starts from; set torus_harmonics ≥ {H} to check its "
                        "range, radii and second frequency"
                    )
    failed += not_located(result)
    result = replace(result, quasiperiodic=tuple(tori), warnings=result.warnings + tuple(failed))
    return result, report


def torus_truncation(hb, x: np.ndarray, torus_harmonics: int) -> float:
    """The share of a periodic orbit's dynamic part, at the nonlinear coordinates, in the
    harmonics above ``torus_harmonics``: √(Σ_{h>H_T} |X_h|²) / √(Σ_{h≥1} |X_h|²) over its HB
    coefficients ``x`` (:mod:`rotordesign.hb.fourier` layout). The torus HB's basis
    |j| + |l| ≤ H_T holds the periodic part (l = 0) up to harmonic H_T only, so a torus started
    from an orbit with more leaves that share out."""
    dynamic = np.reshape(x, (-1, hb.k))[1:]  # rows cos 1, sin 1, cos 2, …
    total = float(np.linalg.norm(dynamic))
    return float(np.linalg.norm(dynamic[2 * torus_harmonics :])) / total if total else 0.0


def not_located(result: FRC) -> list[str]:
    """A warning per bifurcation of any branch that carries a note: one not located exactly
    (where the search failed, why, and what is reported instead), a fold that owns a Floquet
    crossing beside it, a crossing the HB branch does not show."""
    return [f"{label}: {b.kind} at {b.speed * RPM:.1f} rpm: {b.note}"
            for label, c in branches(result) for b in c.bifurcations
            if getattr(b, "note", "")]  # fmt: skip


def write(result: FRC, out_dir: Path) -> None:
    rows = [(label, b) for label, c in branches(result) for b in c.bifurcations]
    write_bifurcations(rows, result.locations, Path(out_dir) / "hb_bifurcations.csv")
    for label, c in branches(result):
        if label.startswith(("period", "isola")):
            write_csv(c, Path(out_dir) / f"hb_frc_{label}.csv")
    for k, t in enumerate(result.quasiperiodic, 1):
        write_torus(t, Path(out_dir) / f"hb_torus{k}.csv")


def progress_lines(result: FRC, isola_search: dict | None = None) -> list[str]:
    """One line per bifurcation and per sub-harmonic or found branch (``isola_search``: the
    search's report, :func:`extend`'s, which says how each found branch relates to the traced
    one: an isola, an isolated branch, or another branch that may join it beyond its stop)."""
    from rotordesign.hb.isolas import ISOLATED, relation_text

    relations = list((isola_search or {}).get("relations", ()))
    stopped = (isola_search or {}).get("traced_stopped", "")
    lines = []
    for label, c in branches(result):
        for b in c.bifurcations:
            lines.append(f"{label}: {b.describe(c.locations)}")
        if label.startswith(("period", "isola")) and len(c.speeds):
            lo, hi = min(c.speeds) * RPM, max(c.speeds) * RPM
            what = f"period-{c.period} branch"
            if label.startswith("isola"):
                k = int(label[len("isola") :]) - 1
                what = relation_text(relations[k] if k < len(relations) else ISOLATED, stopped)
            lines.append(
                f"{label}: {what} {lo:.0f}–{hi:.0f} rpm, {len(c.speeds)} points, "
                f"{int(c.stable.sum())} stable, {c.message}"
            )
    for k, t in enumerate(result.quasiperiodic, 1):
        if not len(t.speeds):
            lines.append(f"torus{k}: none from {t.start_speed * RPM:.1f} rpm: {t.message}")
            continue
        i = int(np.argmax(t.speeds)) if t.speeds[-1] > t.start_speed else int(np.argmin(t.speeds))
        env = ", ".join(f"{m} {t.radius_min[i, j] * 1e6:.2f}–{t.radius_max[i, j] * 1e6:.2f} µm"
                        for j, m in enumerate(t.locations))  # fmt: skip
        lines.append(
            f"torus{k}: quasi-periodic from {t.start_speed * RPM:.1f} to {t.speeds[i] * RPM:.1f} "
            f"rpm, second frequency {t.secondary[0] / (2 * np.pi):.2f} → "
            f"{t.secondary[i] / (2 * np.pi):.2f} Hz, radius envelope there {env}; {t.message}"
        )
    return lines


def isola_line(report: dict) -> str:
    """One progress line for the isola search's report (:class:`~rotordesign.hb.isolas.
    SearchReport`): what was tried and what was found."""
    from rotordesign.hb.isolas import ISOLA, ISOLATED, MAY_JOIN

    speeds = ", ".join(f"{s:.0f}" for s in report["speeds_rpm"])
    scales = ", ".join(f"{s:g}" for s in report["scales"])
    n = report["new_branches"]
    relations = report.get("relations", [ISOLATED] * n)
    words = {
        ISOLA: "isola (closed, apart from the traced branch)",
        ISOLATED: "not connected to the traced one",
        MAY_JOIN: "other branch that may join the traced one beyond "
                  f"{report.get('traced_stopped') or 'its stop'} (not an isola)",
    }  # fmt: skip
    parts = [f"{relations.count(r)} {words[r]}" for r in (ISOLA, ISOLATED, MAY_JOIN)
             if r in relations]  # fmt: skip
    found = "; ".join(parts) if n else "none found"
    return (f"isola search: {report['starts']} starts at {speeds} rpm (the linear response, "
            f"the known states scaled ×{scales} and to ε = 0.9 where ε < 1): {found}")  # fmt: skip


def refined_peaks(result: FRC, peaks: dict) -> dict:
    """``peaks`` ({location: {rpm, hz, amplitude_m, branch}} at sampled points) refined on their
    own branch as every other peak of the summary (:func:`~rotordesign.analyses.hb_forces.
    stable_max`), so that ``peak_all_branches`` and ``peak_stable`` agree where they name the
    same peak (they differed by 3 rpm on the sampled point)."""
    from rotordesign.analyses.hb_forces import stable_max

    curves = dict(result.branches())
    out = {}
    for name, p in peaks.items():
        if p is None:
            out[name] = None
            continue
        c = curves[p["branch"]]
        amp, rpm = stable_max(c, c.amplitude(name), refine=True)
        out[name] = {"rpm": rpm, "hz": rpm / 60, "amplitude_m": amp, "branch": p["branch"]}
    return out


def summary(result: FRC) -> dict:
    """``bifurcations``: every bifurcation of every branch (plain JSON types, with its branch);
    ``quasiperiodic``: each torus branch's range, second frequency and envelope at its ends;
    ``quasiperiodic_max``: per location the largest radius over the tori;
    ``peak_all_branches``: per location the largest stable amplitude over every branch found
    (:func:`rotordesign.hb.isolas.stable_peaks`), with the branch it is on."""
    from rotordesign.hb.isolas import stable_peaks

    return {
        "peak_all_branches": refined_peaks(result, stable_peaks(result)),
        "bifurcations": [
            {"branch": label, **b.as_dict(c.locations)}
            for label, c in branches(result)
            for b in c.bifurcations
        ],
        "quasiperiodic": [t.as_dict() for t in result.quasiperiodic],
        "quasiperiodic_max": quasiperiodic_max(result.quasiperiodic),
    }


def quasiperiodic_max(tori) -> dict:
    """{location: {"amplitude_m", "rpm", "branch": "torus<k>"}}: the largest orbit radius over
    every torus branch per location ({} without one). The stable-periodic peaks leave the
    quasi-periodic motion out; a designer needs both (its stability is not computed)."""
    out: dict[str, dict] = {}
    for k, t in enumerate(tori, 1):
        for name, p in t.largest_radius().items():
            if name not in out or p["amplitude_m"] > out[name]["amplitude_m"]:
                out[name] = {**p, "branch": f"torus{k}"}
    return out
