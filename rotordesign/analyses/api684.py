"""Analysis ``api684``: API 684 / API 617 unbalance-response checks, pass/fail per critical
speed, on the linear and on the nonlinear (HB) response.

The rotor is driven by the standard's test unbalance (``unbalance: api``): U = 2 × 6350 W/N
[g mm] with W the static load of its journals [kg] (from the linear static deflection under
gravity, or ``load_kg``) and N the maximum continuous speed [rpm], put where the model's
unbalances are (their phases kept, their magnitudes scaled to U in total); ``unbalance: model``
keeps the model's. For each response — ``linear`` (the rotor without its SFD and cubic elements,
or with them linearised about the static equilibrium at rest, the centred state of a weightless
rotor: ``linearise``), ``hb`` (the nonlinear rotor by
harmonic balance and continuation; the response a sweep can meet is the largest stable
amplitude at each speed) — every resonance peak at the output probes is a critical: its
amplification factor by the half-power method, its actual and required separation margins
against ``operating_range_rpm`` = (minimum operating speed, maximum continuous speed), pass or
fail; the peak-to-peak amplitude at each probe over the operating range against A₁. The HB
response also fails where it jumps or is bistable inside the operating range (the response is
not single-valued there). Formulas and edition: :mod:`rotordesign.analyses.api_checks`.

Writes ``api684_criticals.csv`` (one row per critical and response), ``api684_amplitudes.csv``
(one row per probe and response), ``api684.png``; the summary holds the verdicts, W, U, A₁ and
the standard keys.
"""

from __future__ import annotations

import csv
import dataclasses
import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from rotordesign.analyses import api_checks as api
from rotordesign.analyses.base import AnalysisContext
from rotordesign.units import RPM


@dataclass(frozen=True)
class Options:
    operating_range_rpm: tuple[float, float]  # (minimum operating speed, max continuous speed)
    speed_range_rpm: tuple[float, float] | None = None  # response range; None: 0.5 Nmin–1.5 Nmc
    n_speeds: int = 601  # speeds of the linear response over speed_range_rpm
    response: str = "auto"  # linear | hb | both | auto (both with SFD/cubic elements, else linear)
    linearise: bool = False  # linear: SFD/cubic linearised about the rest state (not left out)
    unbalance: str = "api"  # api: the test unbalance at the model's unbalance positions | model
    unbalance_multiplier: float = 2.0  # U = multiplier × 6350 W / N
    load_kg: float = 0.0  # W [kg]; 0: the static load of the journals in load_supports
    load_supports: tuple[str, ...] = ()  # journals whose static loads make W (empty: all)
    min_peak_fraction: float = 0.05  # peaks below this fraction of the largest are not judged
    n_harmonics: int = 1  # HB
    n_time: int = 0  # HB: AFT samples per period; 0: 8H + 8
    eps_limit: float = 0.95  # HB: stop the branch where an SFD's ε exceeds this
    max_step_rpm: float = 10.0  # HB: speed resolution of the branch

    def __post_init__(self) -> None:
        lo, hi = self.operating_range_rpm
        if not 0 < lo <= hi:
            raise ValueError(f"operating_range_rpm must be 0 < min ≤ max, got {lo}, {hi}")
        if self.speed_range_rpm is not None:
            a, b = self.speed_range_rpm
            if not 0 < a < b:
                raise ValueError(f"speed_range_rpm must be increasing and positive: {a}, {b}")
        if self.response not in ("linear", "hb", "both", "auto"):
            raise ValueError(f"response must be linear, hb, both or auto: {self.response!r}")
        if self.unbalance not in ("api", "model"):
            raise ValueError(f"unbalance must be api or model, got {self.unbalance!r}")
        if self.n_speeds < 11 or self.unbalance_multiplier <= 0 or self.load_kg < 0:
            raise ValueError("n_speeds ≥ 11, unbalance_multiplier > 0 and load_kg ≥ 0 needed")

        if self.speed_range_rpm is not None:  # the margins are measured from its ends
            a, b = self.speed_range_rpm
            if not (a <= lo and hi <= b):
                raise ValueError(
                    f"speed_range_rpm: {a:g} … {b:g} rpm must contain the operating range "
                    f"{lo:g} … {hi:g} rpm (the amplitude limit is checked over it)"
                )

    def speed_range(self) -> tuple[float, float]:
        lo, hi = self.operating_range_rpm
        return self.speed_range_rpm or (0.5 * lo, 1.5 * hi)


def check(options: Options, model) -> None:
    """Options against the study's model (when it is loaded): load_supports name supports; the
    supports hold the rotor (the journal loads solve with the static stiffness K, as does the
    harmonic balance response's 0th harmonic)."""
    from rotordesign.model.rest import check_held_statically

    check_held_statically(model, "api684 (the journal static loads)")
    have = [s.name for s in model.supports]
    for i, name in enumerate(options.load_supports):
        if name not in have:
            raise ValueError(
                f"load_supports[{i}]: no support named {name!r} (have: {', '.join(have)})"
            )


def journal_loads(system, supports) -> dict[str, float]:
    """Static load of each support [kg]: the linear rotor's deflection under its own weight,
    K q = g M r (r: a rigid translation), and each support's spring force on it, / g."""
    r = np.zeros(system.n_dof)
    r[0::4] = 1.0  # the v DOFs (the rotor's 4 DOFs a node: v, w, θz, θy)
    K = sp.csc_matrix(system.stiffness(0.0))
    try:
        q = spla.spsolve(K, api.G * (system.M @ r))
    except RuntimeError:
        q = np.full(system.n_dof, np.nan)
    if not np.all(np.isfinite(q)):
        raise ValueError(
            "the journal static loads cannot be computed: the linear supports do not hold the "
            "rotor statically (an SFD without centring spring carries no static load here); "
            "give load_kg"
        )
    return {s.name: float(np.linalg.norm(s.linear_force(s.placement.T @ q, np.zeros(2), 0.0)))
            / api.G for s in supports}  # fmt: skip


def run(ctx: AnalysisContext, options: Options) -> dict:
    from rotordesign.forces.transmitted import rotor_supports
    from rotordesign.model.assembly import assemble, rotor_system

    start = time.perf_counter()
    rotor = assemble(ctx.model)
    full = rotor_system(ctx.model, rotor)
    if not ctx.model.unbalances:
        raise ValueError(f"{ctx.model.name}: the model has no unbalance: nothing places the test "
                         "unbalance")  # fmt: skip
    supports = rotor_supports(ctx.model, full)
    bearings = {s.name for s in ctx.model.supports}  # the journals: seals carry no weight share
    loads = journal_loads(rotor_system(ctx.model, rotor, nonlinear=False),
                          [s for s in supports if s.name in bearings])  # fmt: skip
    names = options.load_supports or tuple(loads)
    unknown = set(names) - set(loads)
    if unknown:
        raise ValueError(f"load_supports: no support named {sorted(unknown)}; have {list(loads)}")
    W = options.load_kg or sum(loads[n] for n in names)
    lo, hi = options.operating_range_rpm
    U = api.test_unbalance(W, hi, options.unbalance_multiplier)
    model_me = sum(abs(u.me) for u in ctx.model.unbalances)
    excitation = _excitation(full.excitation, model_me, U if options.unbalance == "api" else None)
    limit = api.amplitude_limit(hi)
    probes = {n: rotor.placement(rotor.location(n))
              for n in (ctx.nodes or tuple(s.name for s in ctx.model.supports))}  # fmt: skip
    kinds = _responses(options.response, bool(full.nonlinear))
    ctx.progress(
        f"api684: W = {W:.4g} kg ({', '.join(names)}), U = {U * 1e6:.4g} g mm, A1 = "
        f"{limit * 1e6:.3g} µm pk-pk, operating range {lo:g}–{hi:g} rpm; {', '.join(kinds)}"
    )
    a, b = options.speed_range()
    edges = [x for x in (lo, hi) if a <= x <= b]  # the range's ends are on the grid
    rpm = np.union1d(np.linspace(a, b, options.n_speeds), edges)
    curves, criticals, extra = {}, [], {}
    unstable = []
    if "linear" in kinds:
        from rotordesign.analyses.modal import modal_system, undamped_text, unstable_modes

        # the linear rotor (SFD / cubic left out or linearised, as modal): response and modes
        lin = dataclasses.replace(modal_system(rotor, options.linearise), excitation=excitation)
        curves["linear"], crit = _linear(ctx, lin, rotor, probes, rpm, options)
        criticals += crit
        unstable, undamped = unstable_modes(rotor, lin, (lo, 0.5 * (lo + hi), hi))
        for m in unstable:
            ctx.progress(f"api684: linear rotor unstable at {m['rpm']:g} rpm: {m['whirl']} mode "
                         f"{m['hz']:.2f} Hz, log dec {m['log_dec']:.3g} < 0 (its unbalance "
                         "response is no steady state there): FAIL")  # fmt: skip
        if undamped:
            ctx.progress(f"api684: {undamped_text(undamped)}")
    hb_error = ""
    if "hb" in kinds:
        try:
            curves["hb"], crit, extra = _nonlinear(ctx, full, excitation, probes, rpm, options,
                                                   rotor)  # fmt: skip
            criticals += crit
        except RuntimeError as err:  # the linear check stands; the nonlinear one fails
            hb_error = str(err)
            ctx.progress(f"{hb_error}: the nonlinear (HB) check FAILS, the linear one stands")
    amplitudes = _amplitude_checks(curves, rpm, (lo, hi), limit)
    out = Path(ctx.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    _write(out, criticals, amplitudes)
    if ctx.figures:
        from rotordesign.plots.api_plots import plot_api

        plot_api(
            rpm,
            curves,
            criticals,
            (lo, hi),
            limit,
            f"{ctx.model.name}: API 684 check",
            labels=_panel_labels(full, options),
        ).savefig(out / "api684.png", dpi=120)
    for c in criticals:
        af = f"{c.af:.2f}" if c.af is not None else "not determined"
        ctx.progress(
            f"api684: {c.response} critical {c.rpm:.0f} rpm at {c.location}: AF {af}, {c.position}"
            f", SM {c.margin_pct:.1f} % (required {c.required_pct:.1f} %): "
            f"{'PASS' if c.passed else 'FAIL'}{f' ({c.note})' if c.note else ''}"
        )
    for a in amplitudes:
        value = (f"{a['max_pp_m'] * 1e6:.3g} µm pk-pk" if np.isfinite(a["max_pp_m"])
                 else "no amplitude")  # fmt: skip
        note = f" ({a['note']})" if a.get("note") else ""
        verdict = "PASS" if a["passed"] else "FAIL"
        ctx.progress(f"api684: {a['response']} {a['location']}: {value} in the operating range, "
                     f"limit {limit * 1e6:.3g}: {verdict}{note}")  # fmt: skip
    if "hb" not in curves and "linear" in curves:  # the standard keys from the linear response
        from rotordesign.analyses.summary_keys import at, standard

        extra["summary"] = standard({n: at(float(a.max()), float(rpm[np.argmax(a)]), "amplitude_m")
                                     for n, a in curves["linear"].items()})  # fmt: skip
    verdicts = [c.passed for c in criticals] + [a["passed"] for a in amplitudes]
    verdicts += [not extra.get("jumps_in_range"), not extra.get("bistable_in_range")]
    verdicts.append(not unstable)
    verdicts.append(not hb_error)
    summary = {
        "passed": bool(all(verdicts)),
        "load_kg": W,
        "journal_loads_kg": loads,
        "test_unbalance_kg_m": U if options.unbalance == "api" else None,
        "amplitude_limit_pp_m": limit,
        "operating_range_rpm": [lo, hi],
        "criticals": [c.as_dict() for c in criticals],
        "amplitudes": amplitudes,
        "linear_unstable_modes": unstable,  # a mode with log dec < 0 in the operating range
        "hb_error": hb_error or None,  # why the nonlinear response was not computed
        **extra.pop("summary", {}),
        **extra,
        "time_s": time.perf_counter() - start,
    }
    ctx.progress(f"api684: {'PASS' if summary['passed'] else 'FAIL'}")
    return summary


def _responses(response: str, nonlinear: bool) -> tuple[str, ...]:
    if response == "auto":
        return ("linear", "hb") if nonlinear else ("linear",)
    if response in ("hb", "both") and not nonlinear:
        raise ValueError("response hb needs an SFD or cubic support in the model")
    return {"linear": ("linear",), "hb": ("hb",), "both": ("linear", "hb")}[response]


def _excitation(excitation, model_me: float, total: float | None):
    """The model's unbalance load with every unbalance scaled by ``total / model_me`` (their
    magnitudes then add up to ``total`` [kg m]; the load is linear in them); None: as is."""
    if total is None:
        return excitation
    scale = total / model_me
    return dataclasses.replace(excitation, f_cos=scale * excitation.f_cos,
                               f_sin=scale * excitation.f_sin)  # fmt: skip


def _linear(ctx, lin, rotor, probes, rpm, options):
    """The ``linear`` response of the linear system ``lin`` (its excitation the test unbalance):
    the amplitudes at the probes and the criticals judged."""
    from rotordesign.analyses.frequency_response import LinearSolves, orbit_axes

    P = np.hstack(list(probes.values()))
    response = LinearSolves(rotor, lin.excitation, lin)

    def solve(speed: float) -> np.ndarray:  # probes' complex (v, w) at one speed [rad/s]
        return P.T @ response(speed)

    def amplitudes(speed: float) -> np.ndarray:
        vw = solve(speed)
        return np.array([orbit_axes(vw[2 * j], vw[2 * j + 1])[0] for j in range(len(probes))])

    A = np.array([amplitudes(w) for w in rpm / RPM])  # (n_speeds, n_probes)
    curves = {n: A[:, j] for j, n in enumerate(probes)}
    floor = options.min_peak_fraction * A.max()
    found = []
    for j, n in enumerate(probes):
        for i in api.local_peaks(rpm, A[:, j], floor):
            w, a = _refine_peak(lambda r, j=j: amplitudes(r / RPM)[j], rpm[i - 1], rpm[i + 1])
            found.append((n, w, max(a, A[i, j])))
    out = []
    for n, w, a in api.group_peaks(found):
        j = list(probes).index(n)
        hp = api.half_power(rpm, A[:, j], w, a, refine=lambda r, j=j: amplitudes(r / RPM)[j])
        hp = modal_af(hp, rotor, lin, w)
        out.append(api.judge("linear", n, w, a, hp, options.operating_range_rpm))
    how = "SFD / cubic linearised" if options.linearise else "no SFD / cubic"
    ctx.progress(f"api684: linear response ({how}) at {len(rpm)} speeds, {len(out)} criticals")
    return curves, out


def modal_af(hp, rotor, system, rpm: float):
    """``hp`` itself where the half-power method gave an AF; else AF = π/δ from the log
    decrement δ of the mode an unbalance drives (:func:`whirl.unbalance_excited`: forward, mixed,
    or an elliptical backward one) of the linear rotor ``system`` at ``rpm`` whose damped
    frequency is nearest the running speed (API 684's estimate from the damping), said in the
    note. A broad hump of a heavily damped mode (ζ ≈ 0.4: AF ≈ 1.1) never falls to peak/√2
    within the range; taking its AF as ∞ demanded a 16 % margin of a critically damped mode."""
    from rotordesign.analyses.modal import natural_frequencies, typical_length
    from rotordesign.analyses.whirl import unbalance_excited

    if hp.af is not None:
        return hp
    ell = typical_length(rotor)
    modes = [m for m in natural_frequencies(rotor, rpm / RPM, n_modes=8, system=system)
             if unbalance_excited(m.shape, ell) and m.log_dec > 0]  # fmt: skip
    if not modes:
        return hp
    m = min(modes, key=lambda m: abs(m.hz - rpm / 60.0))
    # a heavily damped mode peaks well above its damped frequency (ζ = 0.45: 1.45×); beyond a
    # factor 2 the hump is no mode's
    if not 0.5 <= m.hz / (rpm / 60.0) <= 2.0:
        return hp
    af = math.pi / m.log_dec
    note = (f"{hp.note}; " if hp.note else "") + (
        f"AF = π/δ = {af:.3g} from the log decrement {m.log_dec:.3g} of the {m.hz:.1f} Hz "
        f"{m.whirl} mode at {rpm:.0f} rpm"
    )
    return api.HalfPower(hp.n1, hp.n2, af, note)


def _refine_peak(f, a: float, b: float) -> tuple[float, float]:
    from scipy.optimize import minimize_scalar

    res = minimize_scalar(lambda r: -f(r), bounds=(a, b), method="bounded",
                          options={"xatol": 1e-9 * b})  # fmt: skip
    return float(res.x), float(-res.fun)


def _nonlinear(ctx, system, excitation, probes, rpm, options, rotor):
    """The HB branch (and the branches crossing it) under the test unbalance, the largest
    stable amplitude at each grid speed, its criticals, and the jumps / bistable bands in the
    operating range."""
    from rotordesign.analyses.hb_forces import standard_keys
    from rotordesign.analyses.hb_response import summarise
    from rotordesign.continuation import Settings
    from rotordesign.hb import frc

    nl = dataclasses.replace(system, excitation=excitation)
    a, b = options.speed_range()
    dlam = options.max_step_rpm / (b - a)
    result = frc(nl, (a / RPM, b / RPM), probes, options.n_harmonics, options.n_time or None,
                 Settings(step=0.01, step_max=0.05, max_dlam=dlam), "segments", options.eps_limit,
                 crossing=True)  # fmt: skip
    if result.status not in ("COMPLETED", "STOPPED"):
        raise RuntimeError(f"api684: the HB branch under the test unbalance ended early: "
                           f"{result.message}")  # fmt: skip
    env = envelope(result, rpm)
    curves = {n: env[:, j] for j, n in enumerate(probes)}
    jumps = [w * RPM for c in (result, *result.crossing) for d in ("up", "down")
             for w in c.jump_speeds[d]]  # fmt: skip
    floor = options.min_peak_fraction * np.nanmax(env)
    found = [(n, *_parabola(rpm, env[:, j], i)) for j, n in enumerate(probes)
             for i in api.local_peaks(rpm, np.nan_to_num(env[:, j], nan=-np.inf), floor)
             ]  # fmt: skip
    out, linearised = [], None
    for n, w, amp in api.group_peaks(found):
        j = list(probes).index(n)
        hp = api.half_power(rpm, np.nan_to_num(env[:, j]), w, amp)
        near = [x for x in jumps if hp.n1 is None or hp.n2 is None or hp.n1 <= x <= hp.n2]
        near = [x for x in near if abs(x - w) <= 0.15 * w]
        if near:  # the curve jumps between the peak and a half-power point: no half-power AF
            why = f"it jumps at {near[0]:.0f} rpm next to the peak: no half-power AF"
            hp = api.HalfPower(hp.n1, hp.n2, None, why)
        elif hp.af is None:  # a broad hump: the damping of the rotor with the SFDs linearised
            from rotordesign.analyses.modal import modal_system

            linearised = linearised or modal_system(rotor, True)
            hp = modal_af(hp, rotor, linearised, w)
        out.append(api.judge("hb", n, w, amp, hp, options.operating_range_rpm))
    lo, hi = options.operating_range_rpm
    s = summarise(result)
    bands = [band for band in s["bistable_rpm"] if band[1] >= lo and band[0] <= hi]
    in_range = sorted(x for x in jumps if lo <= x <= hi)
    if in_range or bands:
        listed = ", ".join(f"{x:.0f}" for x in in_range) or "-"
        ctx.progress(f"api684: HB response jumps at {listed} rpm, bistable {bands or '-'} "
                     "inside the operating range: FAIL")  # fmt: skip
    extra = {
        "jumps_in_range_rpm": in_range,
        "bistable_in_range_rpm": bands,
        "jumps_in_range": bool(in_range),
        "bistable_in_range": bool(bands),
        "hb_status": result.status,
        "summary": standard_keys(result),
    }
    return curves, out, extra


def _parabola(rpm: np.ndarray, amp: np.ndarray, i: int) -> tuple[float, float]:
    """(rpm, amplitude) of the peak at grid point i refined by the parabola through i − 1, i,
    i + 1 (the sample itself where that is not a maximum, e.g. next to a jump)."""
    x, y = rpm[i - 1 : i + 2], amp[i - 1 : i + 2]
    if not np.all(np.isfinite(y)):
        return float(rpm[i]), float(amp[i])
    c2, c1, c0 = np.polyfit(x - x[1], y, 2)
    if c2 >= 0:
        return float(rpm[i]), float(amp[i])
    dx = float(np.clip(-c1 / (2 * c2), x[0] - x[1], x[2] - x[1]))
    return float(x[1] + dx), float(max(np.polyval([c2, c1, c0], dx), amp[i]))


def envelope(result, rpm: np.ndarray) -> np.ndarray:
    """(n_speeds, n_locations): the largest amplitude over the stable segments of the branch and
    the branches crossing it at each speed [rpm] (NaN where none is stable)."""
    out = np.full((len(rpm), len(result.locations)), np.nan)
    for c in (result, *result.crossing):
        s = c.speeds * RPM
        ok = c.stable if c.stability_evaluated else np.ones(len(s), bool)
        for k in range(len(s) - 1):
            if not (ok[k] and ok[k + 1]) or s[k] == s[k + 1]:
                continue
            a, b = sorted((s[k], s[k + 1]))
            sel = (rpm >= a) & (rpm <= b)
            if not np.any(sel):
                continue
            t = (rpm[sel] - s[k]) / (s[k + 1] - s[k])
            vals = (1 - t)[:, None] * c.amplitudes[k] + t[:, None] * c.amplitudes[k + 1]
            out[sel] = np.fmax(out[sel], vals)
    return out


def _amplitude_checks(curves, rpm, operating, limit) -> list[dict]:
    lo, hi = operating
    inside = (rpm >= lo) & (rpm <= hi)
    out = []
    for response, by_loc in curves.items():
        for name, amp in by_loc.items():
            stable = inside & np.isfinite(amp)  # NaN: no stable HB response at that speed
            row = {"response": response, "location": name, "limit_pp_m": limit}
            if not np.any(stable):  # nothing to compare with A1: that is a failure too
                row.update(max_pp_m=float("nan"), rpm=float("nan"), passed=False,
                           note="no stable response in the operating range")  # fmt: skip
            else:
                i = int(np.argmax(np.where(stable, amp, -np.inf)))
                pp = 2.0 * float(amp[i])
                row.update(max_pp_m=pp, rpm=float(rpm[i]), passed=bool(pp <= limit))
                if not np.all(stable[inside]):
                    row["note"] = "no stable response at part of the operating range"
            out.append(row)
    return out


def _write(out: Path, criticals, amplitudes) -> None:
    fields = [f.name for f in dataclasses.fields(api.Critical)]
    with open(out / "api684_criticals.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fields)
        w.writeheader()
        for c in criticals:
            w.writerow({k: ("" if v is None else v) for k, v in c.as_dict().items()})
    with open(out / "api684_amplitudes.csv", "w", newline="") as f:
        w = csv.DictWriter(
            f,
            ["response", "location", "max_pp_m", "rpm", "limit_pp_m", "passed", "note"],
            restval="",
        )
        w.writeheader()
        w.writerows(amplitudes)


def _panel_labels(system, options: Options) -> dict[str, str]:
    """The linear panel says what it did with the SFDs / cubic supports (left out, linearised)."""
    if not system.nonlinear:
        return {}
    how = "SFD / cubic linearised" if options.linearise else "SFD / cubic left out"
    return {"linear": f"linear ({how})"}
