"""Verification of an optimum, independently of the optimiser's own peak evaluation.

1. A full FRC of the optimal design by :func:`rotordesign.hb.frc` (its own, finer continuation
   settings, stability labels), and the peak refined by :func:`rotordesign.hb.frc.refine_peak`
   (a different refinement: finite-difference slope along the branch).
2. Newmark steady state (:mod:`rotordesign.integrate.steady_state`) at the peak speed, started
   from the HB orbit: an independent time-domain check of the HB amplitude itself.

The verified peak must match the optimiser's within ``tolerance`` (1 %); otherwise ``ok`` is False
and ``message`` says so in capitals, which the analysis copies into its summary. A Newmark check
that was asked for but could not be made at a stable peak (the integration raised, or did not
settle) is not a pass either: ``ok`` is False, ``state`` is ``"unverified"`` and the message says
why. At a peak on an unstable branch Newmark is not compared (it cannot stay there); the message
says that too.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from rotordesign.continuation.arclength import Settings
from rotordesign.hb.frc import FRC, frc, refine_peak
from rotordesign.hb.residual import HarmonicBalance
from rotordesign.optimise.design import DesignSpace
from rotordesign.optimise.peaks import PeakSettings
from rotordesign.units import RPM


@dataclass(frozen=True)
class Verification:
    ok: bool
    message: str
    rows: list[dict]  # per location: optimiser, continuation, newmark amplitudes and errors
    frc: FRC = field(repr=False)
    labelled: bool = True  # False: Floquet labelling failed, ``frc.stable`` is meaningless
    # "verified" (ok), "failed" (a peak disagrees), or "unverified": continuation agrees but
    # Newmark, asked for, could not check a stable peak (it raised or did not settle)
    state: str = "verified"


def verify(
    space: DesignSpace,
    p: np.ndarray,
    settings: PeakSettings,
    expected: dict[str, float],
    tolerance: float = 0.01,
    newmark: bool = True,
    progress=print,
) -> Verification:
    system = space.system(p)
    hb = HarmonicBalance(system, settings.n_harmonics, settings.n_time)
    pl = space.placements(p)
    locs = {n: pl[n] for n in expected}
    fine = Settings(step=0.01, step_max=0.05)
    note = ""
    try:
        res = frc(system, settings.speed_range, locs, hb=hb, settings=fine, stability="segments",
                  eps_limit=settings.eps_stop)  # fmt: skip
    except (np.linalg.LinAlgError, ValueError) as err:  # the Floquet labelling, not the branch
        note = f" (stability not labelled: {type(err).__name__}: {err})"
        progress(f"verify: stability labelling failed, FRC without it: {err}")
        res = frc(system, settings.speed_range, locs, hb=hb, settings=fine, stability="none",
                  eps_limit=settings.eps_stop)  # fmt: skip
    rows, ok = [], res.status == "COMPLETED"
    unverified, skipped = [], []  # Newmark could not check a peak / was not applicable
    for name, a_opt in expected.items():
        i = int(np.argmax(res.amplitude(name)))
        if 0 < i < res.speeds.size - 1:
            w, a = refine_peak(hb, res, pl[name], index=i)
        else:
            w, a = float(res.speeds[i]), float(res.amplitude(name)[i])
        row = {"location": name, "optimiser_m": a_opt, "continuation_m": a,
               "continuation_rpm": w * RPM, "rel_error": abs(a - a_opt) / a_opt,
               "stable_at_peak": bool(res.stable[i])}  # fmt: skip
        ok &= row["rel_error"] <= tolerance
        if newmark:
            row.update(_newmark(hb, res, i, name, pl[name], progress))
            if not (row["stable_at_peak"] or note):  # Newmark cannot stay on an unstable orbit
                skipped.append(f"{name} (peak on an unstable branch)")
            elif row.get("newmark_note"):
                unverified.append(f"{name}: {row['newmark_note']}")
            elif not row.get("newmark_converged"):
                unverified.append(
                    f"{name}: did not settle to a steady state at {row['newmark_rpm']:.1f} rpm"
                    " (the amplitude is not a steady-state value)"
                )
            else:
                ok &= row["newmark_rel_error"] <= tolerance
        rows.append(row)
    newmark_said = (f"; Newmark not compared at {', '.join(skipped)}" if skipped else "") + (
        f"; Newmark did not verify {'; '.join(unverified)}" if unverified else ""
    )
    if ok and not unverified:
        state = "verified"
        checked = "continuation and Newmark" if newmark else "continuation (Newmark not run)"
        message = f"verified: {checked} peaks within {tolerance:.0%}{newmark_said}"
    elif ok:
        state = "unverified"  # continuation agrees, the independent time-domain check is missing
        message = (
            f"NOT VERIFIED BY NEWMARK: continuation peaks within {tolerance:.0%}, but Newmark did"
            f" not verify {'; '.join(unverified)}"
            + (f"; not compared at {', '.join(skipped)}" if skipped else "")
        )
    else:
        state = "failed"
        message = (
            "VERIFICATION FAILED: "
            + "; ".join(
                f"{r['location']}: optimiser {r['optimiser_m']:.4e} m vs continuation "
                f"{r['continuation_m']:.4e} m ({r['rel_error']:.2%})"
                + (f", Newmark {r['newmark_m']:.4e} m" if r.get("newmark_m") else "")
                for r in rows
            )
            + (f" [FRC status {res.status}: {res.message}]" if res.status != "COMPLETED" else "")
            + newmark_said
        )
    return Verification(state == "verified", message + note, rows, res, not note, state)


def _newmark(hb: HarmonicBalance, res: FRC, i: int, name, placement, progress) -> dict:
    try:
        from rotordesign.integrate.steady_state import SteadyStateOptions, steady_state
    except ImportError as err:
        note = f"Newmark not available ({err})"
        return {"newmark_m": None, "newmark_rel_error": None, "newmark_note": note}
    w, x = float(res.speeds[i]), res.states[i]
    q0, v0 = hb.initial_state(x, w)
    opts = SteadyStateOptions(steps_per_revolution=128, tol=1e-6, max_revolutions=200)
    try:
        ss = steady_state(hb.system, w, placement, options=opts, q0=q0, v0=v0)
    except Exception as err:  # noqa: BLE001 — reported, not hidden
        note = f"Newmark at {w * RPM:.1f} rpm raised {type(err).__name__}: {err}"
        progress(f"verify: {note}")
        return {"newmark_m": None, "newmark_rel_error": None, "newmark_note": note}
    a_hb = float(res.amplitude(name)[i])
    a_nm = float(ss.amplitudes[0])
    return {
        "newmark_rpm": w * RPM,
        "newmark_m": a_nm,
        "hb_at_newmark_speed_m": a_hb,
        "newmark_rel_error": abs(a_nm - a_hb) / a_hb,
        "newmark_converged": ss.converged,
    }
