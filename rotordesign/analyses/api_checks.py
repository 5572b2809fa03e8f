"""The API unbalance-response criteria, as plain functions of a response curve.

Sources. API RP 684, 2nd ed. (2005), *Rotordynamic tutorial*, and API 617, 8th ed. (2014),
§ 2.6.2 (lateral analysis); the standards themselves are not public, so the formulas below
were checked against the secondary sources that quote them (implementations in public code
that cite those clauses, and ROSS 3.1.0's API 617 unbalance and clearance checks) — they agree
on every formula used here:

* test unbalance: U_r = 6350 W / N [g mm] with W the journal static load [kg] and N the maximum
  continuous speed [rpm] (N ≥ 25 000 rpm: U_r = W / 3.937, i.e. N taken as 25 000), applied as
  U = 2 U_r (API 617: "twice the value"; ``multiplier``);
* amplification factor by the half-power method: AF = N_c / (N₂ − N₁), N₁ < N_c < N₂ the speeds
  where the response falls to 1/√2 of its peak;
* required separation margin: none for AF < 2.5 (a critically damped peak); for AF ≥ 2.5
  SM = min(16, 17 (1 − 1/(AF − 1.5))) % of the minimum operating speed for a critical below it,
  SM = min(26, 10 + 17 (1 − 1/(AF − 1.5))) % of the maximum continuous speed for one above it;
  a critical inside the operating range fails unless AF < 2.5;
* amplitude limit: A₁ = 25.4 √(12 000 / N) µm peak to peak, and no more than 25.4 µm, at every
  probe over the operating range (N: maximum continuous speed, rpm).

Where a half-power point cannot be found (the response does not fall to 1/√2 of the peak before
the next peak or the end of the range, or the curve jumps: a fold) AF is not determined here;
``analyses/api684.py`` then takes AF = π/δ of the nearest mode (``modal_af``) where there is
one, else the required margin at AF → ∞ (16 % / 26 %), the conservative reading, and says so.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import asdict, dataclass

import numpy as np

G = 9.80665  # [m/s²], for the journal static loads in kg


def test_unbalance(load_kg: float, mcs_rpm: float, multiplier: float = 2.0) -> float:
    """API test unbalance ``multiplier`` × 6350 W / N [kg m] (W [kg], N [rpm], N capped at
    25 000 rpm)."""
    return multiplier * 6350.0 * load_kg / min(mcs_rpm, 25000.0) * 1e-6


def amplitude_limit(mcs_rpm: float) -> float:
    """A₁ = 25.4 √(12000 / N) µm peak to peak, at most 25.4 µm; in metres."""
    return min(25.4, 25.4 * math.sqrt(12000.0 / mcs_rpm)) * 1e-6


def required_margin(af: float | None, below: bool) -> float:
    """Required separation margin [%] of a critical with amplification factor ``af`` (None: not
    determined, taken as AF → ∞) below (``below``) or above the operating range; 0: none."""
    if af is not None and af < 2.5:
        return 0.0
    base = 17.0 if af is None or not math.isfinite(af) else 17.0 * (1 - 1 / (af - 1.5))
    return min(16.0, base) if below else min(26.0, 10.0 + base)


@dataclass(frozen=True)
class HalfPower:
    n1: float | None  # [rpm], None: not found
    n2: float | None
    af: float | None  # N_c / (N₂ − N₁), None where either point is missing
    note: str = ""


def half_power(
    rpm: np.ndarray, amp: np.ndarray, peak_rpm: float, peak: float,
    refine: Callable[[float], float] | None = None,
) -> HalfPower:  # fmt: skip
    """Half-power points of the peak (``peak_rpm``, ``peak``) of the curve (``rpm`` increasing,
    ``amp`` its samples): walking down each flank from the peak itself — not from the grid point
    nearest to it: a sharp resonance (half-power band narrower than the grid spacing) is below
    peak/√2 at its neighbouring grid points already — to the first sample below peak/√2, then
    the crossing between that sample and the last one above (or the peak) refined by
    ``refine(rpm) -> amplitude`` (a root search on the exact response, linear rotors; ``amp``
    must be its values on the grid) or by linear interpolation. A flank that turns up again (a
    neighbouring peak) before crossing, or runs out of the range, has no half-power point; with
    ``refine`` the valley between two grid samples is searched first, and a valley below
    peak/√2 that the grid stepped over is a crossing."""
    level = peak / math.sqrt(2.0)
    points, notes = [], []
    for side, order in (
        ("lower", range(int(np.searchsorted(rpm, peak_rpm, "left")) - 1, -1, -1)),
        ("upper", range(int(np.searchsorted(rpm, peak_rpm, "right")), len(rpm))),
    ):
        walked = [(float(peak_rpm), float(peak))]  # the peak, then the samples above the level
        found = None
        for j in order:
            r, a = float(rpm[j]), float(amp[j])
            if a < level:
                found = _crossing(*walked[-1], r, a, level, refine)
                break
            if a > walked[-1][1] and walked[-1][1] < 0.999 * peak:  # a valley on the grid
                # (not at the peak: walked[-2] exists), above the level at the samples
                found = _valley_crossing(walked[-2], walked[-1], r, level, refine)
                if found is None:
                    notes.append(f"the {side} flank rises into another peak above peak/√2")
                break
            walked.append((r, a))
        else:
            notes.append(f"the {side} flank stays above peak/√2 to the end of the range")
        points.append(found)
    n1, n2 = points
    af = peak_rpm / (n2 - n1) if n1 is not None and n2 is not None else None
    return HalfPower(n1, n2, af, "; ".join(notes))


def _crossing(r0, a0, r1, a1, level, refine) -> float:
    """Speed between r0 (amplitude a0 ≥ level) and r1 (a1 < level) where the amplitude is
    ``level``."""
    if refine is None:
        return float(r0 + (level - a0) * (r1 - r0) / (a1 - a0))
    from scipy.optimize import brentq

    return float(brentq(lambda r: refine(r) - level, r0, r1, xtol=1e-9 * abs(r0)))


def _valley_crossing(before, low, r_up, level, refine) -> float | None:
    """The walk down a flank reached ``low`` (rpm, amplitude), above ``level``, and the next
    sample ``r_up`` is higher: the valley's minimum lies between ``before`` (the point walked
    before ``low``) and ``r_up``. With ``refine``, that minimum is found; below the level, the
    flank crosses it between the last walked point on the peak's side of the minimum and the
    minimum. None: no crossing (or no ``refine`` to look between the samples)."""
    if refine is None:
        return None
    from scipy.optimize import minimize_scalar

    lo, hi = sorted((before[0], r_up))
    res = minimize_scalar(refine, bounds=(lo, hi), method="bounded",
                          options={"xatol": 1e-9 * hi})  # fmt: skip
    r_min, a_min = float(res.x), float(res.fun)
    if not a_min < level:
        return None
    # the walked point on the peak's side of the minimum: ``before`` if the minimum lies between
    # it and ``low``, else ``low``
    start = before if (before[0] - r_min) * (low[0] - r_min) < 0 else low
    return _crossing(*start, r_min, a_min, level, refine)


@dataclass(frozen=True)
class Critical:
    """The API verdict on one resonance peak of a response."""

    response: str  # "linear" | "hb"
    location: str  # the probe where the peak is largest
    rpm: float  # N_c
    amplitude_pp_m: float  # peak to peak at N_c [m]
    n1_rpm: float | None
    n2_rpm: float | None
    af: float | None
    position: str  # "below" | "inside" | "above" the operating range
    margin_pct: float  # actual separation margin [%] (negative inside the range)
    required_pct: float  # required [%] (the AF → ∞ value where AF is not determined)
    passed: bool
    note: str = ""

    def as_dict(self) -> dict:
        return asdict(self)


def judge(response: str, location: str, peak_rpm: float, peak_amp: float, hp: HalfPower,
          operating_rpm: tuple[float, float]) -> Critical:  # fmt: skip
    """Separation margin of one peak (amplitude [m], max orbit radius) against the operating
    range (minimum operating speed, maximum continuous speed) [rpm]."""
    position, margin = separation(peak_rpm, operating_rpm)
    required, passed = margin_verdict(hp.af, position, margin)
    note = hp.note
    if position == "inside":
        inside = "a critical inside the operating range"
        note = "; ".join(filter(None, [note, inside + (" (critically damped: AF < 2.5)"
                                                       if passed else "")]))  # fmt: skip
    elif hp.af is None:
        note = "; ".join(filter(None, [note, "AF not determined: required margin at AF → ∞"]))
    return Critical(response, location, float(peak_rpm), 2.0 * float(peak_amp), hp.n1, hp.n2,
                    hp.af, position, margin, required, bool(passed), note)  # fmt: skip


def separation(rpm: float, operating_rpm: tuple[float, float]) -> tuple[str, float]:
    """("below" | "above" | "inside", separation margin [%]) of a critical at ``rpm`` from the
    operating range: % of the minimum operating speed below it, of the maximum continuous speed
    above it, negative inside (the distance to the nearer end, % of the minimum)."""
    lo, hi = operating_rpm
    if rpm < lo:
        return "below", 100.0 * (lo - rpm) / lo
    if rpm > hi:
        return "above", 100.0 * (rpm - hi) / hi
    return "inside", -100.0 * min(rpm - lo, hi - rpm) / max(lo, 1e-300)


def margin_verdict(af: float | None, position: str, margin: float) -> tuple[float, bool]:
    """(required margin [%], passed) of a critical with amplification factor ``af`` (None: not
    determined) at ``position`` with ``margin`` (:func:`separation`): inside the range none is
    required and only a critically damped one (AF < 2.5) passes."""
    if position == "inside":
        return 0.0, af is not None and af < 2.5
    required = required_margin(af, position == "below")
    return required, margin >= required


def local_peaks(rpm: np.ndarray, amp: np.ndarray, floor: float = 0.0) -> list[int]:
    """Indices of the interior local maxima of ``amp`` above ``floor``."""
    return [i for i in range(1, len(amp) - 1)
            if amp[i] >= amp[i - 1] and amp[i] > amp[i + 1] and amp[i] > floor]  # fmt: skip


def group_peaks(found: list[tuple[str, float, float]], tolerance: float = 0.05):
    """Peaks (location, rpm, amplitude) of all probes grouped into criticals: peaks within
    ``tolerance`` (relative) of each other in speed are one critical, represented by its largest
    (API: the probe with the largest response)."""
    groups: list[list[tuple[str, float, float]]] = []
    for p in sorted(found, key=lambda p: p[1]):
        if groups and p[1] <= groups[-1][-1][1] * (1 + tolerance):
            groups[-1].append(p)
        else:
            groups.append([p])
    return [max(g, key=lambda p: p[2]) for g in groups]
