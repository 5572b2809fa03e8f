"""The API 684 / API 617 unbalance-response check (rotordesign/analyses/api684.py).

Reference: a case worked by hand — a disk of m = 10 kg on a rigid, massless shaft between two
springs of 5e5 N/m and dampers of 150 N s/m (a single-DOF rotor: k = 1e6 N/m, c = 300 N s/m,
ζ = c / (2√(km)) = 0.04743, ω_n = 316.23 rad/s):

* journal static loads W = 5 kg each, 10 kg in all; with the maximum continuous speed N = 4200
  rpm the test unbalance is U = 2 × 6350 × 10 / 4200 = 30.238 g mm;
* the unbalance response X = U Ω² / |k − mΩ² + icΩ| peaks at Ω_p = ω_n / √(1 − 2ζ²) = 3026.57
  rpm with A = U / (2ζ m √(1 − ζ²)); its half-power points X = A/√2 solve, with x = Ω²,
  (A²m² − 2U²) x² + A² (c² − 2km) x + A² k² = 0: N₁ = 2892.05, N₂ = 3181.79 rpm, so
  AF = 3026.57 / 289.74 = 10.446 (≈ 1/(2ζ) = 10.54);
* below a minimum operating speed of 3800 rpm: actual SM = (3800 − 3026.57)/3800 = 20.35 %,
  required min(16, 17 (1 − 1/(AF − 1.5))) = 15.10 %: pass; at 3500 rpm: 13.53 % < 15.10 %: fail;
* A₁ = min(25.4, 25.4 √(12000/4200)) = 25.4 µm; the largest response in 3800–4200 rpm is at
  3800 rpm, X = 8.04 µm, 16.08 µm peak to peak: pass.
"""

import dataclasses
import json
import math

import numpy as np
import pytest
from _rotors import jeffcott

from rotordesign.analyses import api684
from rotordesign.analyses import api_checks as api
from rotordesign.analyses.base import AnalysisContext
from rotordesign.model.config import (
    SFD,
    Material,
    MeshControl,
    PointMass,
    RotorModel,
    ShaftSection,
    Unbalance,
)
from rotordesign.model.config import Support as SupportConfig

RPM = 30 / math.pi


def single_dof_rotor(E: float = 2.1e18, c_b: float = 150.0) -> RotorModel:
    shaft = Material(E, 1e-3)  # near rigid, near massless (1e-6 kg)
    return RotorModel(
        "sdof",
        (ShaftSection(0.6, 0.02, material=shaft),),
        (SupportConfig("a", 0.0, 5e5, c_b=c_b), SupportConfig("b", 0.6, 5e5, c_b=c_b)),
        (PointMass("disk", 0.3, 10.0, 0.05, 0.08),),
        (Unbalance("u", 0.3, 1e-4, phase=0.4),),
        mesh=MeshControl(0.1),
    )


def hand_numbers(N_mc: float = 4200.0, c: float = 300.0):
    m, k = 10.0, 1e6
    zeta = c / (2 * math.sqrt(k * m))
    U = 2 * 6350 * 10.0 / N_mc * 1e-6
    A = U / (2 * zeta * m * math.sqrt(1 - zeta**2))
    wp = math.sqrt(k / m) / math.sqrt(1 - 2 * zeta**2)
    x1, x2 = sorted(np.roots([A**2 * m**2 - 2 * U**2, A**2 * (c**2 - 2 * k * m), A**2 * k**2]))
    n1, n2 = math.sqrt(x1) * RPM, math.sqrt(x2) * RPM
    return {"U": U, "A": A, "Nc": wp * RPM, "N1": n1, "N2": n2, "AF": wp * RPM / (n2 - n1)}


def test_formulas():
    assert api.test_unbalance(10.0, 4200.0) == pytest.approx(2 * 6350 * 10 / 4200 * 1e-6)
    assert api.test_unbalance(10.0, 30000.0) == pytest.approx(2 * 10 / 3.937 * 1e-6, rel=1e-4)
    assert api.amplitude_limit(4200.0) == pytest.approx(25.4e-6)
    assert api.amplitude_limit(20000.0) == pytest.approx(25.4e-6 * math.sqrt(0.6))
    assert api.required_margin(2.4, True) == 0.0 and api.required_margin(2.4, False) == 0.0
    assert api.required_margin(5.0, True) == pytest.approx(17 * (1 - 1 / 3.5))
    assert api.required_margin(5.0, False) == pytest.approx(10 + 17 * (1 - 1 / 3.5))
    assert api.required_margin(50.0, True) == 16.0 and api.required_margin(50.0, False) == 26.0
    assert api.required_margin(None, True) == 16.0 and api.required_margin(None, False) == 26.0


@pytest.mark.parametrize("n_min, passed", [(3800.0, True), (3500.0, False)])
def test_linear_check_on_the_case_worked_by_hand(tmp_path, n_min, passed):
    h = hand_numbers()
    ctx = AnalysisContext(single_dof_rotor(), tmp_path, lambda m: None, False, ("disk",))
    s = api684.run(ctx, api684.Options((n_min, 4200.0), (1500.0, 5000.0), n_speeds=301))
    assert s["load_kg"] == pytest.approx(10.0, rel=1e-6)
    assert s["journal_loads_kg"] == pytest.approx({"a": 5.0, "b": 5.0}, rel=1e-6)
    assert s["test_unbalance_kg_m"] == pytest.approx(h["U"], rel=1e-6)
    (c,) = s["criticals"]
    # a peak is flat: rounding ε in the solve moves its location by ~√ε (1e-4 on the speed, as in
    # tests/test_frequency_response.py); the half-power points sit on steep flanks: exact
    assert c["rpm"] == pytest.approx(h["Nc"], rel=1e-4)
    assert c["amplitude_pp_m"] == pytest.approx(2 * h["A"], rel=1e-6)
    assert (c["n1_rpm"], c["n2_rpm"]) == pytest.approx((h["N1"], h["N2"]), rel=1e-6)
    assert c["af"] == pytest.approx(h["AF"], rel=1e-4)
    assert c["position"] == "below"
    assert c["margin_pct"] == pytest.approx(100 * (n_min - h["Nc"]) / n_min, rel=1e-4)
    assert c["required_pct"] == pytest.approx(17 * (1 - 1 / (h["AF"] - 1.5)), rel=1e-5)
    assert c["passed"] is passed and s["passed"] is passed
    # the verdict reaches the study table and its printed line (study/summary.py)
    from rotordesign.study.summary import case_row, format_rows

    row = case_row("c", {}, {"status": "done", "summary": json.loads(json.dumps(s))})
    assert row["verdict"] == ("PASS" if passed else "FAIL")
    assert format_rows([row])[0].startswith(f"c: done; {row['verdict']}")
    (a,) = s["amplitudes"]
    w = n_min / RPM
    X = h["U"] * w**2 / abs(1e6 - 10 * w**2 + 300j * w)
    assert a["max_pp_m"] == pytest.approx(2 * X, rel=1e-5) and a["rpm"] == n_min
    assert a["limit_pp_m"] == pytest.approx(25.4e-6) and a["passed"]


# A sharp resonance: the single-DOF rotor with ζ = 0.002 (c = 2ζ√(km) = 12.65 N s/m) has a
# half-power band of 2ζ N_c = 12.08 rpm, narrower than a grid of 13.16 rpm; with the peak half
# way between two samples (offset 0.5), both are below peak/√2 already (a new user's rotor: ζ ≈
# 0.001, 601 speeds over 1000–9000 rpm; the half-power search crashed, "f(a) and f(b) must have
# different signs"). Exact AF = 250.0 ≈ 1/(2ζ) = 250.
SHARP_C = 2 * 0.002 * math.sqrt(1e6 * 10.0)


def sdof_amplitude(rpm: float, U: float, c: float = SHARP_C) -> float:
    w = rpm / RPM
    return U * w**2 / abs(1e6 - 10.0 * w**2 + 1j * c * w)


@pytest.mark.parametrize("offset", [0.0, 0.25, 0.5, 0.75])
def test_half_power_points_of_a_resonance_sharper_than_the_grid(offset):
    """The half-power search on the closed-form response, the peak ``offset`` grid spacings
    past a sample: the exact half-power points and AF (the roots of the quadratic of
    :func:`hand_numbers`) wherever the grid falls, whether or not a sample is above peak/√2."""
    h = hand_numbers(c=SHARP_C)
    assert h["AF"] == pytest.approx(1 / (2 * 0.002), rel=2 * 0.002)  # first order in ζ
    step = 13.16
    rpm = h["Nc"] + step * (np.arange(-150, 151) - offset)
    amp = np.array([sdof_amplitude(r, h["U"]) for r in rpm])
    assert np.sum(amp > h["A"] / math.sqrt(2)) <= 1  # at most one sample inside the band
    hp = api.half_power(rpm, amp, h["Nc"], h["A"], refine=lambda r: sdof_amplitude(r, h["U"]))
    # the root search stops at 1e-9 N: AF = N_c / (N₂ − N₁) to 2e-9 AF ≈ 5e-7
    assert (hp.n1, hp.n2) == pytest.approx((h["N1"], h["N2"]), rel=1e-9)
    assert hp.af == pytest.approx(h["AF"], rel=1e-6) and hp.note == ""


def test_linear_check_of_a_resonance_sharper_than_the_grid(tmp_path):
    """The API check of the ζ = 0.002 single-DOF rotor on 267 speeds over 1500–5000 rpm (13.16
    rpm apart, the peak half way between two): the peak and its half-power points located
    between the samples, the exact AF (reference: :func:`hand_numbers`)."""
    h = hand_numbers(c=SHARP_C)
    ctx = AnalysisContext(single_dof_rotor(c_b=SHARP_C / 2), tmp_path, lambda m: None, False,
                          ("disk",))  # fmt: skip
    opts = api684.Options((3800.0, 4200.0), (1500.0, 5000.0), n_speeds=267)
    rpm = np.linspace(1500.0, 5000.0, 267)
    i = np.searchsorted(rpm, h["Nc"])
    assert (h["Nc"] - rpm[i - 1]) / (rpm[i] - rpm[i - 1]) == pytest.approx(0.5, abs=0.01)
    (c,) = api684.run(ctx, opts)["criticals"]
    assert c["rpm"] == pytest.approx(h["Nc"], rel=1e-4)
    assert c["amplitude_pp_m"] == pytest.approx(2 * h["A"], rel=1e-6)
    # the rotor's half-power points are the hand numbers' to 3e-7 (it is not quite the 1-DOF
    # system: 1e-6 kg of shaft, a finite E), on 267 speeds as on 2667; AF = N_c / (N₂ − N₁)
    # multiplies that by N_c / (N₂ − N₁) = 250: 3e-5
    assert (c["n1_rpm"], c["n2_rpm"]) == pytest.approx((h["N1"], h["N2"]), rel=1e-6)
    assert c["af"] == pytest.approx(h["AF"], rel=1e-4)
    assert c["position"] == "below" and c["required_pct"] == 16.0 and c["passed"]


def test_half_power_point_in_a_valley_between_two_grid_samples():
    """Two sharp resonances 20 rpm apart on an 18 rpm grid: the samples 3002 and 3020 rpm, next
    to each top, stay above peak/√2 (and rise: a second peak, on the grid), the valley between
    them dips below it. With the response to refine on, the valley is searched and the crossing
    found; the grid alone sees a second peak (no half-power point). Reference: the moduli of two
    resonances |1 / (1 + i (N − N_k) / w)| added, the crossings of peak/√2 bracketed on a 0.01
    rpm grid and found by brentq."""
    from scipy.optimize import brentq, minimize_scalar

    def f(r):
        return abs(1 / (1 + 1j * (r - 3000.0) / 3.0)) + 0.95 * abs(
            1 / (1 + 1j * (r - 3020.0) / 3.0)
        )

    rpm = 3002.0 + 18.0 * np.arange(-10, 11)
    amp = np.array([f(r) for r in rpm])
    top = minimize_scalar(lambda r: -f(r), bounds=(2995.0, 3005.0), method="bounded",
                          options={"xatol": 1e-9})  # fmt: skip
    peak_rpm, peak = float(top.x), float(-top.fun)
    level = peak / math.sqrt(2)
    fine = np.arange(2980.0, 3015.0, 0.01)
    crossings = np.flatnonzero(np.diff(np.sign(np.array([f(r) for r in fine]) - level)))
    assert len(crossings) == 2
    n1, n2 = (brentq(lambda r: f(r) - level, fine[k], fine[k + 1], xtol=1e-12)
              for k in crossings)  # fmt: skip
    assert f(3002.0) > level and f(3020.0) > f(3002.0) and 3002.0 < n2 < 3020.0
    hp = api.half_power(rpm, amp, peak_rpm, peak, refine=f)
    assert (hp.n1, hp.n2) == pytest.approx((n1, n2), rel=1e-9) and hp.note == ""
    grid_only = api.half_power(rpm, amp, peak_rpm, peak)
    assert grid_only.n2 is None and "rises into another peak" in grid_only.note


def test_a_critical_above_the_range_and_one_inside_it(tmp_path):
    h = hand_numbers(2500.0)
    ctx = AnalysisContext(single_dof_rotor(), tmp_path, lambda m: None, False, ("disk",))
    opts = api684.Options((2000.0, 2500.0), (1000.0, 4500.0), n_speeds=201)
    (c,) = api684.run(ctx, opts)["criticals"]
    assert c["position"] == "above"
    assert c["margin_pct"] == pytest.approx(100 * (h["Nc"] - 2500) / 2500, rel=1e-4)
    assert c["required_pct"] == pytest.approx(10 + 17 * (1 - 1 / (h["AF"] - 1.5)), rel=1e-4)
    assert c["passed"] is (c["margin_pct"] >= c["required_pct"])
    opts = api684.Options((2900.0, 3200.0), (1000.0, 4500.0), n_speeds=201)
    (c,) = api684.run(ctx, opts)["criticals"]
    assert c["position"] == "inside" and not c["passed"]  # AF 10.4 ≥ 2.5


def jeffcott_with(**support_a) -> RotorModel:
    return jeffcott(0.1, **support_a)


def test_hb_check_equals_the_linear_one_for_a_negligible_nonlinearity(tmp_path):
    """A cubic support of 1 N/m³ changes nothing at µm orbits: the HB check (on the traced
    branch) gives the linear check's critical, AF and verdict (reference: the linear solve)."""
    model = jeffcott_with(k_bnl=1.0, c_b=200.0)
    ctx = AnalysisContext(model, tmp_path, lambda m: None, False, ("a", "b"))
    s = api684.run(ctx, api684.Options((4000.0, 4400.0), (2000.0, 5500.0), n_speeds=351,
                                       max_step_rpm=10.0))  # fmt: skip
    lin, hb = (next(c for c in s["criticals"] if c["response"] == r) for r in ("linear", "hb"))
    assert hb["rpm"] == pytest.approx(lin["rpm"], rel=2e-4)
    assert hb["af"] == pytest.approx(lin["af"], rel=2e-3)
    assert hb["passed"] == lin["passed"] and hb["position"] == lin["position"] == "below"
    assert not s["jumps_in_range"] and not s["bistable_in_range"]


def test_hb_check_fails_on_a_jump_inside_the_operating_range(tmp_path):
    """The SFD rotor of tests/test_design_outputs.py is bistable between the folds at 3676 and
    3824 rpm: with the operating range over them the HB check fails (jumps, bistable band, the
    peak at the jump has no half-power AF), and the figure is drawn."""
    model = jeffcott_with(sfd=SFD(0.03, 0.025, 0.005, 1e-4))
    ctx = AnalysisContext(model, tmp_path, lambda m: None, True, ("a", "b"))
    opts = api684.Options((3600.0, 4000.0), (3000.0, 4600.0), response="hb", unbalance="model",
                          n_speeds=161, max_step_rpm=20.0)  # fmt: skip
    s = api684.run(ctx, opts)
    assert not s["passed"] and s["jumps_in_range"] and s["bistable_in_range"]
    ((lo, hi),) = s["bistable_in_range_rpm"]
    assert 3600 < lo < hi < 4000
    assert all(3600 <= x <= 4000 for x in s["jumps_in_range_rpm"])
    (c,) = [c for c in s["criticals"] if c["position"] == "inside"]
    assert c["af"] is None and "jumps" in c["note"] and not c["passed"]
    assert (tmp_path / "api684.png").exists() and (tmp_path / "api684_criticals.csv").exists()


def test_linear_check_with_the_sfd_linearised(tmp_path):
    """``linearise``: the centred π-film SFD is the damper c = π μ R L³ / (2 C³) (h2's
    rotordesign/linearise.py). Reference: the same rotor without SFD and that damper added to
    the support's c_b — the same critical, AF and verdict."""
    mu, R, L, C = 0.03, 0.025, 0.005, 1e-4
    c_sfd = math.pi * mu * R * L**3 / (2 * C**3)
    opts = api684.Options((4000.0, 4400.0), (2000.0, 5500.0), response="linear", linearise=True,
                          n_speeds=201)  # fmt: skip
    run = lambda model, o: api684.run(  # noqa: E731
        AnalysisContext(model, tmp_path, lambda m: None, False, ("a", "b")), o
    )
    with_sfd = run(jeffcott_with(sfd=SFD(mu, R, L, C)), opts)
    damper = run(jeffcott_with(c_b=c_sfd), dataclasses.replace(opts, linearise=False))
    (a,), (b,) = with_sfd["criticals"], damper["criticals"]
    assert a["af"] == pytest.approx(b["af"], rel=1e-9) and a["rpm"] == pytest.approx(b["rpm"])
    assert a["passed"] == b["passed"]
    bare = run(jeffcott_with(sfd=SFD(mu, R, L, C)), dataclasses.replace(opts, linearise=False))
    assert bare["criticals"][0]["af"] > 1.5 * a["af"]  # without the film the peak is sharper


def test_amplitude_check_without_a_stable_response_in_the_operating_range():
    """An HB response whose branch is unstable over the whole operating range (NaN in the
    stable envelope) fails with a note, not 'nan µm at 3000 rpm' and numpy's All-NaN warning
    (a new user's self-excited compressor); stable over part of the range: checked there, the
    note says so. Reference: the envelope written by hand."""
    import warnings

    rpm = np.linspace(3000.0, 12000.0, 10)
    none = np.where(rpm < 7500, 10e-6, np.nan)  # stable up to 7000 rpm only
    part = np.where(rpm < 9500, 20e-6, np.nan)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no RuntimeWarning leaks
        rows = api684._amplitude_checks({"hb": {"a": none, "b": part}}, rpm, (8000, 11000), 50e-6)
    a, b = rows
    assert not a["passed"] and a["note"] == "no stable response in the operating range"
    assert np.isnan(a["max_pp_m"]) and np.isnan(a["rpm"])
    assert b["passed"] and b["max_pp_m"] == pytest.approx(40e-6) and b["rpm"] == 8000.0
    assert b["note"] == "no stable response at part of the operating range"


def test_a_seal_is_no_journal_in_the_test_unbalance_weight(tmp_path):
    """W is the journals' static load: a seal with stiffness takes a share of the weight but is
    no journal (a new user's log read 'W = 161.1 kg (brg_de, brg_nde, balance_piston)').
    Reference: the 10 kg disk on two equal springs with a seal at mid-span carrying part of it:
    the journals carry the rest, 10 kg minus the seal's share, split evenly."""
    from rotordesign.model.config import Seal

    model = dataclasses.replace(single_dof_rotor(), seals=(Seal("g", 0.3, k_b=5e5),))
    ctx = AnalysisContext(model, tmp_path, lambda m: None, False, ("disk",))
    s = api684.run(ctx, api684.Options((3800.0, 4200.0), (1500.0, 5000.0), n_speeds=101))
    assert set(s["journal_loads_kg"]) == {"a", "b"}
    # three equal springs under a rigid shaft: each carries a third of the 10 kg
    assert s["journal_loads_kg"]["a"] == pytest.approx(10.0 / 3, rel=1e-6)
    assert s["load_kg"] == pytest.approx(20.0 / 3, rel=1e-6)


def test_a_self_excited_linear_rotor_fails_the_check(tmp_path):
    """A cross-coupled seal that makes the linear rotor unstable in the operating range: its
    unbalance response is no steady state, the check fails and says which mode (a new user's
    unstable compressor passed every linear criterion). Reference: the eigenvalues of the
    rigid-disk 2-DOF model M s² + C s + K with K's cross-coupled seal term, numpy."""
    from rotordesign.model.config import Seal

    Q = 5e5  # N/m, cross-coupled (k_vw = Q, k_wv = −Q) at the disk
    # a stiff shaft (E = 2.1e14: compliance 2e-5 of the supports'), not the 2.1e18 of the other
    # tests, whose K is singular to working precision beside the supports (rigid-body path)
    rotor = single_dof_rotor(E=2.1e14)
    model = dataclasses.replace(rotor, seals=(Seal("g", 0.3, k_vw=Q, k_wv=-Q),))
    ctx = AnalysisContext(model, tmp_path, lambda m: None, False, ("disk",))
    s = api684.run(ctx, api684.Options((3000.0, 4200.0), (1500.0, 5000.0), n_speeds=101))
    assert not s["passed"] and s["linear_unstable_modes"]
    held = api684.run(AnalysisContext(rotor, tmp_path / "held", lambda m: None, False, ("disk",)),
                      api684.Options((3000.0, 4200.0), (1500.0, 5000.0), n_speeds=101))  # fmt: skip
    assert held["linear_unstable_modes"] == []  # the same rotor without the seal: stable
    m, c, k = 10.0, 300.0, 1e6
    A = np.block([[np.zeros((2, 2)), np.eye(2)],
                  [-np.array([[k, Q], [-Q, k]]) / m, -c / m * np.eye(2)]])  # fmt: skip
    lam = np.linalg.eigvals(A)
    lam = lam[lam.imag > 0]
    worst = min(-2 * np.pi * lam.real / lam.imag)
    assert worst < 0
    for mode in s["linear_unstable_modes"]:  # the rigid disk: no speed dependence (no J_p Ω)
        assert mode["log_dec"] == pytest.approx(worst, rel=2e-3)


def test_a_broad_hump_takes_its_af_from_the_log_decrement(tmp_path):
    """A heavily damped critical (the single-DOF rotor at ζ = 0.45: its response peaks at
    1.244 U/m and tends to U/m, so the upper flank never falls to peak/√2) has no half-power AF;
    it was judged at AF → ∞ and failed a 16 % margin (a new user's SFD rotor, ζ ≈ 0.4). Now AF =
    π/δ of the mode (reference: the closed form √(1 − ζ²)/(2ζ) = 0.992): critically damped, no
    margin required."""
    zeta = 0.45
    c = 2 * zeta * math.sqrt(1e6 * 10.0)
    # a stiff shaft, not the near-rigid one: modal analysis takes 2.1e18 for a rigid body
    model = single_dof_rotor(E=2.1e15, c_b=c / 2)
    ctx = AnalysisContext(model, tmp_path, lambda m: None, False, ("disk",))
    s = api684.run(ctx, api684.Options((4500.0, 6000.0), (1500.0, 9000.0), n_speeds=301))
    (crit,) = s["criticals"]
    assert crit["rpm"] == pytest.approx(math.sqrt(1e5 / (1 - 2 * zeta**2)) * RPM, rel=1e-3)
    assert crit["position"] == "below" and crit["margin_pct"] < 16.0
    assert crit["af"] == pytest.approx(math.sqrt(1 - zeta**2) / (2 * zeta), rel=1e-3)
    assert crit["required_pct"] == 0.0 and crit["passed"] and s["passed"]
    assert "π/δ" in crit["note"]


def test_an_undamped_rotor_is_marginally_stable_not_unstable(tmp_path):
    """The ROSS three-disk rotor as written by hand: bearings without damping, no structural
    damping, so every log decrement is exactly 0 (C = 0: the eigenvalues are imaginary);
    round-off gave them ±1e-13 and api684 failed the rotor as 'unstable' at 12 modes. Now they
    are undamped, said once, and no verdict fails on them."""
    from pathlib import Path

    from rotordesign.model.yaml_io import load_model

    data = Path(__file__).parent / "data" / "ross" / "three_disks_by_hand.yaml"
    model = load_model(data, {"unbalance": {"u1": {"at": "d1", "me": 1e-4}}})
    lines: list[str] = []
    ctx = AnalysisContext(model, tmp_path, progress=lines.append, nodes=(), figures=False)
    opts = api684.Options(operating_range_rpm=(2000.0, 2500.0), response="linear", n_speeds=101)
    summary = api684.run(ctx, opts)
    assert summary["linear_unstable_modes"] == []
    assert not any("unstable at" in line for line in lines)
    assert sum("undamped modes" in line and "marginally stable" in line for line in lines) == 1


def test_the_unbalance_analysis_says_when_the_rotor_is_unstable(tmp_path):
    """A cross-coupled bearing (k_vw = −k_wv = 4e5 N/m, circulatory) destabilises the forward
    mode of the small rotor: its log decrement, from the modal analysis, is < 0. The linear
    unbalance response has no steady state then; the analysis said nothing. Reference: the
    eigenvalues of the first-order form, computed here with numpy."""
    from pathlib import Path

    from rotordesign.analyses import unbalance
    from rotordesign.model.assembly import assemble, rotor_system
    from rotordesign.model.yaml_io import load_model

    small = Path(__file__).parent / "data" / "good" / "small_rotor.yaml"
    model = load_model(small, {"supports.left.k_vw": 4.0e5, "supports.left.k_wv": -4.0e5})
    system = rotor_system(model, assemble(model), nonlinear=False)
    M, C, K = (np.asarray(getattr(system, a).todense() if hasattr(getattr(system, a), "todense")
                          else getattr(system, a)) for a in ("M", "C", "K"))  # fmt: skip
    n = M.shape[0]
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    assert np.linalg.eigvals(A).real.max() > 0  # at rest already (G plays no part at Ω = 0)
    lines: list[str] = []
    ctx = AnalysisContext(model, tmp_path, progress=lines.append, nodes=("disk",), figures=False)
    summary = unbalance.run(ctx, unbalance.Options(speed_range_rpm=(0.0, 3000.0), n_speeds=31))
    assert summary["unstable_modes"] and all(m["log_dec"] < 0 for m in summary["unstable_modes"])
    assert any("WARNING the linear rotor is unstable at 0 rpm" in line for line in lines)


def test_an_hb_branch_that_fails_keeps_the_linear_check(tmp_path, monkeypatch):
    """A ROSS user's api684 case lost everything, its linear results included, when the HB
    branch ended early ('RuntimeError: api684: the HB branch … ended early'). Now the nonlinear
    check fails with that reason and the linear one stands. Reference: the same linear check
    without the HB response (response: linear)."""
    import rotordesign.hb as hb_package

    class Ended:
        status, message = "STEP_TOO_SMALL", "corrector failed near 3000.0 rpm"

    monkeypatch.setattr(hb_package, "frc", lambda *a, **k: Ended())
    lines: list[str] = []
    model = jeffcott_with(k_bnl=1.0)
    ctx = AnalysisContext(model, tmp_path, lines.append, False, ("disk",))
    both = api684.run(ctx, api684.Options((2900.0, 3200.0), (1000.0, 4500.0), n_speeds=201,
                                          response="both"))  # fmt: skip
    ctx = AnalysisContext(model, tmp_path / "lin", lambda m: None, False, ("disk",))
    linear = api684.run(ctx, api684.Options((2900.0, 3200.0), (1000.0, 4500.0), n_speeds=201,
                                            response="linear"))  # fmt: skip
    assert "corrector failed near 3000.0 rpm" in both["hb_error"] and both["passed"] is False
    assert both["criticals"] == linear["criticals"] and both["amplitudes"] == linear["amplitudes"]
    assert any("the nonlinear (HB) check FAILS, the linear one stands" in m for m in lines)
