"""Neimark–Sacker points and the quasi-periodic branch on the forced van der Pol oscillator.

    x'' − ε (1 − x²) x' + x = F cos Ωt,   ε = 0.2, F = 1

(written as C = −ε and the law f = −ε u² v). Inside 0.54 < Ω < 1.30 the response locks onto the
forcing; outside, the periodic orbit is unstable through a complex pair of Floquet multipliers
and the motion is quasi-periodic, with the free oscillation near 1 rad/s beside Ω. Reference:
Newmark (average acceleration, 128 steps per forcing period, 500 periods after the transient):
the spectrum's lines (peak of a Hann-windowed FFT, interpolated) and the range of x(t).
Newmark's own period error shifts its lines by −(ω Δt)²/12 ≈ −1e-4 relative here.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from rotordesign.bifurcations import NEIMARK_SACKER
from rotordesign.continuation import Settings
from rotordesign.hb import HarmonicBalance, frc
from rotordesign.hb.torus import TorusBasis, wave_numbers
from rotordesign.hb.torus_branch import trace_torus
from rotordesign.integrate.newmark import Newmark
from rotordesign.system import Excitation, ForceLaw, NonlinearElement, SecondOrderSystem

EPS, F = 0.2, 1.0
LOC = {"x": np.eye(1)}


def van_der_pol() -> SecondOrderSystem:
    u, v, p = ca.SX.sym("u", 1), ca.SX.sym("v", 1), ca.SX.sym("p", 1)
    law = ForceLaw("vdp", ca.Function("f", [u, v, p], [-p * u**2 * v]), ("eps",))
    el = NonlinearElement("vdp", law, [EPS], np.eye(1))
    return SecondOrderSystem(np.eye(1), -EPS * np.eye(1), np.zeros((1, 1)), np.eye(1),
                             Excitation(np.array([F]), np.zeros(1), 0), (el,))  # fmt: skip


def newmark_lines(system, hb, speed, periods=500, transient=150, steps=128):
    """(x(t) after the transient, [(frequency [rad/s], amplitude)] of the spectral peaks)."""
    from scipy.signal import find_peaks

    q0, v0 = hb.initial_state(hb.solve(speed), speed)
    nm = Newmark()
    state = nm.init(system, speed, 1.01 * q0, v0)
    dt = 2 * np.pi / speed / steps
    _, y = nm.march(state, dt, steps * (periods + transient), np.eye(1))
    x = y[steps * transient : -1, 0]
    Y = np.abs(np.fft.rfft(x * np.hanning(x.size))) * 4 / x.size  # Hann: amplitude 2/N · 2
    f = np.fft.rfftfreq(x.size, dt) * 2 * np.pi
    peaks = find_peaks(Y, height=1e-3 * Y.max())[0]
    lines = []
    for i in peaks:
        a, b, c = np.log(Y[i - 1 : i + 2])
        d = 0.5 * (a - c) / (a - 2 * b + c)
        lines.append((f[i] + d * (f[1] - f[0]), Y[i]))
    return x, lines


def line_near(lines, w):
    return min(lines, key=lambda line: abs(line[0] - w))


@pytest.fixture(scope="module")
def periodic():
    system = van_der_pol()
    hb = HarmonicBalance(system, 5)
    res = frc(system, (0.5, 1.6), LOC, 5, None, Settings(step_max=0.05), "segments", 0.95, hb=hb)
    return system, hb, res


def test_wave_numbers_are_a_half_diamond_and_the_torus_dft_inverts_the_idft():
    pairs = wave_numbers(3)
    assert pairs[:4] == [(0, 0), (1, 0), (0, 1), (2, 0)] and len(pairs) == 13
    assert all(abs(j) + l <= 3 and (l > 0 or j > 0) for j, l in pairs[1:])
    bs = TorusBasis(3)
    assert np.allclose(bs.dft @ bs.idft, np.eye(bs.n_coef), atol=1e-12)


def test_neimark_sacker_points_and_their_secondary_frequency_against_newmark(periodic):
    """Two NS points bound the locking band; 2 % past the upper one Newmark's line near the
    Floquet secondary frequency is within 1 % of it (issue 14; measured 0.1 %: ω₂ moves
    with Ω along the torus, see the next test), and 2 % below it Newmark settles on the
    periodic orbit."""
    system, hb, res = periodic
    ns = [b for b in res.bifurcations if b.kind == NEIMARK_SACKER]
    assert [round(b.speed, 2) for b in ns] == [0.54, 1.3]
    assert [b.unstable for b in ns] == [(2, 0), (0, 2)]
    upper = ns[1]
    assert abs(abs(upper.multiplier) - 1) < 1e-6 and 0.9 < upper.secondary_frequency < 1.1
    _, lines = newmark_lines(system, hb, 1.02 * upper.speed)
    w2 = line_near(lines, upper.secondary_frequency)[0]
    assert abs(w2 - upper.secondary_frequency) < 1e-2 * upper.secondary_frequency, w2
    x, _ = newmark_lines(system, hb, 0.98 * upper.speed, periods=100, transient=300)
    a_hb = res.amplitudes[np.argmin(abs(res.speeds - 0.98 * upper.speed)), 0]
    assert abs(np.abs(x).max() - a_hb) < 0.02 * a_hb  # locked: periodic, the HB amplitude


def test_torus_branch_matches_newmark_frequencies_and_envelope(periodic):
    """Torus HB (H = 5) from the upper NS point at Ω = 1.45: ω₂, the combination lines
    2Ω − ω₂ and 2ω₂ − Ω, and the range of x(t) against Newmark."""
    system, hb, res = periodic
    upper = [b for b in res.bifurcations if b.kind == NEIMARK_SACKER][1]
    tor = trace_torus(system, hb, hb, upper, (0.5, 1.6), LOC, 5, Settings(step_max=0.05))
    assert tor.status == "COMPLETED" and tor.speeds[-1] == 1.6
    assert abs(tor.secondary[0] - upper.secondary_frequency) < 1e-3
    w = 1.45
    w2 = float(np.interp(w, tor.speeds, tor.secondary))
    x, lines = newmark_lines(system, hb, w)
    for freq in (w2, 2 * w - w2, 2 * w2 - w):
        assert abs(line_near(lines, freq)[0] - freq) < 3e-4 * w2, freq  # k δω₂: absolute
    top = float(np.interp(w, tor.speeds, tor.radius_max[:, 0]))
    assert abs(np.abs(x).max() - top) < 5e-3 * top


def test_neimark_sacker_between_two_distant_floquet_points(periodic):
    """Regression (the stability sampling may leave a change of the unstable count between two
    of its samples far apart, as on both_support1_hb, k_bnl = 1e14, μ/1000): Floquet results
    only at Ω ≈ 1 (locked) and at the end of the branch (Ω = 1.6, quasi-periodic). Before the
    fix the crossing was refined along hyperplanes normal to the tangent at Ω ≈ 1 and landed
    off the branch ("branch point" at Ω = 1.02, twice). Reference: the upper NS point of the
    fully sampled branch (which the Newmark test above checks), found again to 1e-9."""
    from rotordesign.bifurcations import find_bifurcations
    from rotordesign.continuation import trace
    from rotordesign.stability import point_stability

    system, hb, res = periodic
    settings = Settings(step_max=0.05)
    br = trace(hb, hb.solve(0.5), (0.5, 1.6), x_scale=res.x_scale, settings=settings)
    ends = (int(np.argmin(abs(br.lam - 1.0))), len(br.lam) - 1)
    floquet = {i: point_stability(hb, br.x[i], br.lam[i]) for i in ends}
    assert [floquet[i].n_unstable for i in ends] == [0, 2] and ends[1] - ends[0] > 20
    found = find_bifurcations(hb, hb, br, floquet, res.x_scale, settings)
    upper = [b for b in res.bifurcations if b.kind == NEIMARK_SACKER][1]
    assert [b.kind for b in found] == [NEIMARK_SACKER]
    assert abs(found[0].speed - upper.speed) < 1e-9 * upper.speed
    assert abs(found[0].secondary_frequency - upper.secondary_frequency) < 1e-6


def test_largest_quasiperiodic_radius_is_in_the_summary_and_its_table():
    """The summary's peaks are taken over the stable periodic points, so the quasi-periodic
    motion past a Neimark–Sacker point was left out of every table, although its envelope rises
    above them (44.1 µm at 5000 rpm on the paper rotor's window, against 40.3 µm periodic).
    Reference: two torus branches written by hand — the largest radius_max per location over
    both, at its speed — and the row and line the study table makes of it."""
    from rotordesign.analyses.hb_bifurcations import quasiperiodic_max
    from rotordesign.hb.torus_branch import TorusBranch
    from rotordesign.study.summary import case_row, format_rows

    def torus(speeds_rpm, rmax):
        w = np.asarray(speeds_rpm) * np.pi / 30
        rmax = np.asarray(rmax)
        return TorusBranch(w, w / 3, np.zeros((len(w), 1)), ("a", "b"), 0.5 * rmax, rmax, (),
                           np.zeros((len(w), 0)), "COMPLETED", "", 3, w[0])  # fmt: skip

    t1 = torus([4300, 4600, 5000], [[30e-6, 9e-6], [40e-6, 8e-6], [44e-6, 7e-6]])
    t2 = torus([2000, 2100], [[41e-6, 12e-6], [43e-6, 11e-6]])
    got = quasiperiodic_max([t1, t2])
    assert got["a"] == {"amplitude_m": 44e-6, "rpm": pytest.approx(5000), "branch": "torus1"}
    assert got["b"] == {"amplitude_m": 12e-6, "rpm": pytest.approx(2000), "branch": "torus2"}
    assert quasiperiodic_max([]) == {}
    row = case_row("c", {}, {"status": "done", "summary": {"quasiperiodic_max": got}})
    assert row["quasiperiodic_max_a_m"] == "4.4e-05" and row["quasiperiodic_max_a_rpm"] == "5000"
    assert "quasi-periodic up to a 44 µm @ 5000 rpm, b 12 µm @ 2000 rpm" in format_rows([row])[0]


def test_a_torus_that_shrank_back_ends_at_the_other_neimark_sacker_point():
    """A torus traced from one Neimark–Sacker point that shrinks back onto the periodic orbit
    at another is that point's family too (it was traced twice and listed as torus1 and torus2
    on a new user's rotor). Reference: tori written by hand — one that shrank back at 4764 rpm
    (steps of 2 rpm), one stopped at the ε limit there."""
    from rotordesign.hb.torus_branch import SHRANK, TorusBranch

    def torus(rpm, message):
        w = np.asarray(rpm) * np.pi / 30
        return TorusBranch(w, w / 3, np.zeros((len(w), 1)), ("a",), np.zeros((len(w), 1)),
                           np.ones((len(w), 1)), (), np.zeros((len(w), 0)), "STOPPED", message,
                           3, w[0])  # fmt: skip

    shrank = torus([4608, 4700, 4762, 4764], f"{SHRANK} at 4764.3 rpm (a second NS point)")
    at_limit = torus([4608, 4700, 4762, 4764], "support1.sfd: ε = 0.951 ≥ limit 0.95")
    rad = np.pi / 30
    assert shrank.ends_at(4764.3 * rad) and shrank.ends_at(4767.9 * rad)
    assert not shrank.ends_at(4770 * rad) and not shrank.ends_at(4608 * rad)
    assert not at_limit.ends_at(4764.3 * rad)


def test_a_neimark_sacker_point_with_speed_tables_keeps_the_case():
    """The torus HB has no K(Ω), C(Ω): a new user's compressor on tabulated bearings lost its
    whole finished hb case to "ValueError: torus HB does not support speed-dependent elements"
    at its first Neimark–Sacker point. Now the branch is kept and a warning says why no torus was
    traced. Reference: a Duffing FRC given one NS point by hand, on a system said to have a
    tabulated element."""
    from dataclasses import replace
    from types import SimpleNamespace

    import casadi as ca

    from rotordesign.analyses.hb_bifurcations import NEIMARK_SACKER, BranchSearch, extend
    from rotordesign.continuation import Settings
    from rotordesign.hb import frc
    from rotordesign.system import Excitation, ForceLaw, NonlinearElement, SecondOrderSystem

    u, v, p = ca.SX.sym("u", 1), ca.SX.sym("v", 1), ca.SX.sym("p", 1)
    law = ForceLaw("cubic1", ca.Function("f", [u, v, p], [-p * u**3]), ("k3",))
    system = SecondOrderSystem(np.eye(1), 0.05 * np.eye(1), np.zeros((1, 1)), np.eye(1),
                               Excitation(np.array([0.18]), np.array([0.0]), power=0),
                               (NonlinearElement("duffing", law, [0.1], np.eye(1)),))  # fmt: skip
    res = frc(system, (0.5, 1.6), {"mass": np.eye(1)}, n_harmonics=1, stability="segments")
    res = replace(res, bifurcations=(SimpleNamespace(kind=NEIMARK_SACKER, speed=1.2),))
    hb = SimpleNamespace(system=SimpleNamespace(speed_dependent=(SimpleNamespace(name="brg"),)))
    out, _ = extend(hb, res, (0.5, 1.6), {"mass": np.eye(1)}, Settings(), "segments", 0.95,
                    BranchSearch(subharmonic=False, isolas=False))  # fmt: skip
    assert out.quasiperiodic == () and len(out.speeds) == len(res.speeds)
    (warning,) = [w for w in out.warnings if "no torus traced" in w]
    assert "tabulated over speed: brg" in warning and "11.5 rpm" in warning


def test_bands_without_a_stable_periodic_response_reach_the_summary():
    """A rotor unstable over its whole operating range past a Neimark–Sacker point had no word
    of it in summary.csv or the printed line (a new user's compressor: peaks, a jump, "done").
    Reference: branches written by hand — the main one stable up to 7000 rpm and from 11000,
    a crossing branch stable over 8000–9000 rpm: no stable solution over 7000–8000 and
    9000–11000 rpm; a branch stable throughout has none."""
    from types import SimpleNamespace

    from rotordesign.analyses.hb_response import unstable_bands
    from rotordesign.study.summary import case_row, format_rows

    def branch(rpm, stable, crossing=()):
        return SimpleNamespace(speeds=np.asarray(rpm) * np.pi / 30, stable=np.asarray(stable),
                               stability_evaluated=True, crossing=crossing, isolas=(),
                               subharmonic=())  # fmt: skip

    cross = branch([8000, 8500, 9000], [1, 1, 1])
    main = branch([4000, 5000, 6000, 7000, 8000, 9000, 10000, 11000, 12000],
                  [1, 1, 1, 1, 0, 0, 0, 1, 1], crossing=(cross,))  # fmt: skip
    got = unstable_bands(main)
    np.testing.assert_allclose(got, [[7000, 8000], [9000, 11000]])
    assert unstable_bands(branch([4000, 5000, 6000], [1, 1, 1])) == []
    row = case_row("c", {}, {"status": "done", "summary": {"unstable_rpm": got}})
    assert row["unstable_rpm"] == "7000-8000 9000-11000"
    assert "no stable periodic response 7000-8000 9000-11000 rpm" in format_rows([row])[0]
