"""Stepped sweeps: hysteresis of a hardening oscillator, and steady-state detection details."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from test_newmark import SFD_C, jeffcott

from rotordesign.forces import cubic_support_law
from rotordesign.integrate import (
    Newmark,
    SteadyStateOptions,
    orbit_amplitudes,
    steady_state,
    stepped_sweep,
)
from rotordesign.system import Excitation, NonlinearElement, SecondOrderSystem

M, WN, ZETA, K3, F = 1.0, 2 * np.pi * 10.0, 0.03, 1.3e8, 1.0
K, C = WN**2 * M, 2 * ZETA * WN * M


def duffing_pair() -> SecondOrderSystem:
    """Two uncoupled Duffing oscillators m v̈ + c v̇ + k v + k3 v³ = F cos ωt (and sin ωt for w):
    exactly the per-axis cubic support law on a point mass, excitation power 0."""
    eye = sp.identity(2, format="csc")
    law = NonlinearElement("s.cubic", cubic_support_law(), [K3], np.eye(2))
    return SecondOrderSystem(
        M * eye,
        C * eye,
        sp.csc_matrix((2, 2)),
        K * eye,
        Excitation(np.array([F, 0.0]), np.array([0.0, F]), power=0),
        (law,),
    )


def single_harmonic_amplitudes(w: float) -> np.ndarray:
    """Real roots A of [(k + ¾k3A² − mω²)² + (cω)²] A² = F² (NOTES.md), ascending."""
    a, b = 0.75 * K3, K - M * w**2
    r = np.roots([a * a, 2 * a * b, b * b + (C * w) ** 2, -F * F])
    r = r[np.abs(r.imag) < 1e-9 * np.abs(r).max()].real
    return np.sort(np.sqrt(r[r > 0]))


def test_up_and_down_sweeps_show_the_hardening_hysteresis():
    """Reference: the single-harmonic Duffing relation (NOTES.md). Inside its three-root band
    the up sweep must stay on the upper root and the down sweep on the lower root (3 %);
    outside it both sweeps agree with the single root and with each other."""
    hz = np.arange(10.0, 12.26, 0.25)
    system = duffing_pair()
    opts = SteadyStateOptions(steps_per_revolution=64, tol=1e-4)
    up = stepped_sweep(system, 2 * np.pi * hz, np.eye(2), "up", Newmark(), opts, ("mass",))
    down = stepped_sweep(system, 2 * np.pi * hz, np.eye(2), "down", Newmark(), opts, ("mass",))
    assert np.all(np.diff(up.speeds) > 0) and np.all(np.diff(down.speeds) < 0)
    assert up.labels == ("mass",) and down.direction == "down"
    down = down.sorted()
    assert np.all(up.converged) and np.all(down.converged) and np.all(up.periods == 1)
    bistable = 0
    for i, w in enumerate(up.speeds):
        roots = single_harmonic_amplitudes(w)
        a_up, a_down = up.amplitudes[i, 0], down.amplitudes[i, 0]
        if roots.size == 3:
            bistable += 1
            assert a_up == pytest.approx(roots[2], rel=0.03)
            assert a_down == pytest.approx(roots[0], rel=0.03)
        else:
            assert a_up == pytest.approx(roots[0], rel=0.03)
            assert a_up == pytest.approx(a_down, rel=1e-3)
    assert bistable >= 2


def test_sweep_point_equals_independent_steady_state():
    """Reference: a steady state computed on its own (from the linearised start) at the last
    sweep speed; away from any bistability, history must not matter (to the detection tol)."""
    system = jeffcott(sfd_C=SFD_C, me=2e-4)
    speeds = 2 * np.pi * np.array([20.0, 24.0, 28.0])
    opts = SteadyStateOptions(steps_per_revolution=96, tol=1e-6)
    sweep = stepped_sweep(system, speeds, np.eye(4), "up", Newmark(), opts)
    alone = steady_state(system, speeds[-1], np.eye(4), Newmark(), opts)
    np.testing.assert_allclose(sweep.amplitudes[-1], alone.amplitudes, rtol=1e-4)
    assert sweep.revolutions.shape == (3,) and np.all(sweep.revolutions >= opts.min_revolutions)


def test_non_convergence_is_reported_not_hidden():
    """Honesty: with a revolution budget far too small for a lightly damped rotor, the result
    says converged = False, period 0, and reports the revolutions it did."""
    system = jeffcott(c=2.0, cj=2.0)
    opts = SteadyStateOptions(steps_per_revolution=32, tol=1e-8, max_revolutions=6)
    ss = steady_state(system, 2 * np.pi * 29.0, np.eye(4), Newmark(), opts)
    assert not ss.converged and ss.period == 0 and ss.revolutions == 6
    assert ss.error > opts.tol and ss.amplitude_history.shape == (6, 2)


def test_orbit_amplitude_uses_interpolant_not_samples():
    """Reference: an ellipse with semi-axes 2 and 1 rotated by 0.3 rad has max radius 2
    exactly, wherever the 16 samples fall."""
    t = np.arange(16) / 16 * 2 * np.pi + 0.17
    v, w = 2 * np.cos(t), np.sin(t)
    rot = np.array([[np.cos(0.3), -np.sin(0.3)], [np.sin(0.3), np.cos(0.3)]])
    y = (rot @ np.vstack([v, w])).T
    assert orbit_amplitudes(y)[0] == pytest.approx(2.0, rel=1e-3)


def test_unsettled_revolutions_do_not_overshoot_their_samples():
    """Regression (results/bistability.md read "radius between 38.5 and 46.8 µm" off the
    paper rotor's quasi-periodic motion at 4600 rpm, where the samples never exceed 43.0 µm):
    the per-revolution maximum used the periodic interpolant of one revolution, which wraps
    its end onto its start and overshot by up to 20 % here. A linear isotropic rotor whirling
    freely at 10 Hz beside the unbalance response at 27 Hz (two incommensurate circles: no
    revolution closes). Reference: the Newmark samples themselves — an interpolant passes
    through them, and between samples 1/128 revolution apart the radius rises above the larger
    neighbour by less than (Ω Δt)²/8 ≈ 3e-4 of it; 1e-3 is allowed."""
    wn, n = 2 * np.pi * 10.0, 128
    eye = sp.identity(2, format="csc")
    system = SecondOrderSystem(eye, 1e-3 * eye, sp.csc_matrix((2, 2)), wn**2 * eye,
                               Excitation(np.array([1e-3, 0.0]), np.array([0.0, 1e-3]), power=2),
                               ())  # fmt: skip
    opts = SteadyStateOptions(steps_per_revolution=n, max_revolutions=12, keep_revolutions=12)
    q0, v0 = np.array([1e-3, 0.0]), np.array([0.0, wn * 1e-3])  # free forward whirl, 1 mm
    ss = steady_state(system, 2 * np.pi * 27.0, np.eye(2), Newmark(), opts, q0=q0, v0=v0)
    assert not ss.converged and ss.y.shape == (12 * n, 2)
    r = np.hypot(ss.y[:, 0], ss.y[:, 1])
    for k in range(11):  # revolution k + 1: its samples and its end point (the next one's start)
        top = r[k * n : (k + 1) * n + 1].max()
        assert top * (1 - 1e-12) <= ss.amplitude_history[k, 0] <= top * (1 + 1e-3), k
    assert r.max() * (1 - 1e-12) <= ss.amplitudes[0] <= r.max() * (1 + 1e-3)


def test_unsettled_time_run_reports_its_radius_range_and_lines():
    """A run that does not settle says what the motion does (analyses/time_response.py). The
    linear isotropic rotor of the test above, started on its unbalance response Z e^{iΩt}
    (Ω = 27 Hz) plus a free forward whirl B e^{iω_n t} (ω_n = 10 Hz, B = 0.4 mm): two circles
    whose phase drifts, so the radius ranges over [|Z| − B, |Z| + B] (closed form; the free
    whirl decays by < 1e-3 over the run, c/2m = 5e-4 1/s), and the whirl spectrum has lines at
    +27 Hz (|Z|) and +10 Hz (B), within a bin (Newmark's period error (ω Δt)²/12 ≈ 2e-4)."""
    from rotordesign.analyses.time_response import _unsettled_motion

    wn, n, me, w = 2 * np.pi * 10.0, 128, 1e-3, 2 * np.pi * 27.0
    eye = sp.identity(2, format="csc")
    system = SecondOrderSystem(eye, 1e-3 * eye, sp.csc_matrix((2, 2)), wn**2 * eye,
                               Excitation(np.array([me, 0.0]), np.array([0.0, me]), power=2),
                               ())  # fmt: skip
    Z = me * w**2 / (wn**2 - w**2 + 1j * 1e-3 * w)  # z = v + i w of the unbalance response
    B = 4e-4
    z0, dz0 = Z + B, 1j * w * Z + 1j * wn * B
    q0, v0 = np.array([z0.real, z0.imag]), np.array([dz0.real, dz0.imag])
    opts = SteadyStateOptions(steps_per_revolution=n, max_revolutions=60, keep_revolutions=54)
    ss = steady_state(system, w, np.eye(2), Newmark(), opts, q0=q0, v0=v0)
    assert not ss.converged
    got = _unsettled_motion(ss, ("disk",))
    lo, hi = got["radius_range_m"]["disk"]
    assert lo == pytest.approx(abs(Z) - B, rel=2e-3) and hi == pytest.approx(abs(Z) + B, rel=1e-3)
    (f1, a1), (f2, a2) = got["spectral_lines"]["disk"][:2]
    bin_hz = 27.0 / 54
    assert abs(f1 - 27.0) < bin_hz and a1 == pytest.approx(abs(Z), rel=0.02)
    assert abs(f2 - 10.0) < bin_hz and a2 == pytest.approx(B, rel=0.05)
    assert got["kept_revolutions"] == 54
    assert got["line_resolution_hz"] == pytest.approx(bin_hz, rel=1e-9)  # speed / kept revs


def test_time_and_sweep_analyses_write_results(tmp_path):
    """Contract (analyses/base.py): run() writes CSV + figures and returns a JSON-serialisable
    summary; the sweep CSV reads back to the amplitudes it reported (round trip)."""
    import dataclasses
    import json

    from test_newmark import short_fe_rotor

    from rotordesign.analyses import sweep as sweep_analysis
    from rotordesign.analyses import time_response
    from rotordesign.analyses.base import AnalysisContext
    from rotordesign.model.config import SFD

    model = short_fe_rotor()
    s1 = dataclasses.replace(model.supports[0], sfd=SFD(0.02976, 0.025, 0.005, 8e-5))
    model = dataclasses.replace(model, supports=(s1, model.supports[1]))
    lines: list[str] = []
    ctx = AnalysisContext(model, tmp_path / "t", lines.append, True, ("s1", "disk"))
    topts = time_response.Options(speeds_rpm=(2400.0,), steps_per_revolution=64, tol=1e-3)
    summary = time_response.run(ctx, topts)
    json.dumps(summary)
    assert summary["speeds"][0]["converged"] and (tmp_path / "t" / "time_2400rpm.png").exists()
    assert (tmp_path / "t" / "time_2400rpm.csv").read_text().startswith("t_s,s1_v_m,s1_w_m")
    ctx = AnalysisContext(model, tmp_path / "s", lines.append, True, ("s1",))
    opts = sweep_analysis.Options((2000.0, 2800.0), 3, steps_per_revolution=64, tol=1e-3, jit=False)
    summary = sweep_analysis.run(ctx, opts)
    json.dumps(summary)
    back = sweep_analysis.read_csv(tmp_path / "s" / "sweep.csv")
    peak = summary["peaks"]["up"]["s1"]
    assert max(back["up"][1]["s1"]) == pytest.approx(peak["amplitude_m"], rel=1e-6)
    assert (tmp_path / "s" / "sweep_s1.png").exists() and any("sweep" in s for s in lines)


def test_sweep_speeds_read_back_in_rpm_as_given():
    """A grid given in rpm reads back as given (a new user's case.json listed 3419.9999999999995
    for 3420 rpm): reference, the rpm grid itself."""
    from rotordesign.integrate.sweep import SweepResult

    grid = np.linspace(3000.0, 3500.0, 26)
    n = grid.size
    res = SweepResult("up", grid * np.pi / 30, np.zeros((n, 1)), np.ones(n), np.ones(n, bool),
                      np.ones(n))  # fmt: skip
    assert res.rpm.tolist() == grid.tolist()


def test_an_unsettled_time_run_is_flagged_in_the_summary_row(tmp_path):
    """A time run stopped before it settled (max_revolutions 3) says so in summary.csv and the
    printed line (a new user read the peaks of unsettled runs as steady); a settled one does
    not. Reference: the run's own per-speed ``converged`` flags."""
    import json

    from test_newmark import short_fe_rotor

    from rotordesign.analyses import time_response
    from rotordesign.analyses.base import AnalysisContext
    from rotordesign.study.summary import case_row, format_rows

    model = short_fe_rotor()
    for revs, flagged in ((3, True), (400, False)):
        ctx = AnalysisContext(model, tmp_path / str(revs), lambda s: None, False, ("disk",))
        opts = time_response.Options(speeds_rpm=(2400.0,), steps_per_revolution=64, tol=1e-3,
                                     max_revolutions=revs)  # fmt: skip
        summary = json.loads(json.dumps(time_response.run(ctx, opts)))
        assert summary["speeds"][0]["converged"] is not flagged
        row = case_row("base", {}, {"status": "done", "summary": summary})
        assert (row.get("not_settled_rpm") == "2400") is flagged
        assert ("not settled at 2400 rpm" in format_rows([row])[0]) is flagged
    sweep_summary = {"not_settled_rpm": {"up": [3420.0], "down": []}}
    assert case_row("s", {}, {"status": "done", "summary": sweep_summary})["not_settled_rpm"] == (
        "up: 3420"
    )


def test_a_one_speed_bistable_band_reads_as_one_speed():
    """A stepped sweep whose directions differ at one grid speed gives the band [6200, 6200]:
    summary.csv says "6200", not "6200-6200" (a new user's remark); a wider band stays lo-hi."""
    from rotordesign.study.summary import case_row

    summary = {"bistable_rpm": [[6200.0, 6200.0], [3400.0, 3460.0]]}
    row = case_row("s", {}, {"status": "done", "summary": summary})
    assert row["bistable_rpm"] == "6200 3400-3460"
