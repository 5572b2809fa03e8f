"""Steady-state detection (integrate/steady_state.py): a period-m motion is recognised as period m
when the watched displacements (outputs, nonlinear coordinates) repeat; a decaying transient
and a quasi-periodic motion are not called periodic.

References: an isotropic linear rotor whose free whirl Newmark turns at exactly Ω/m (its
discrete frequency, 2/Δt · arctan(ω_n Δt/2), set to Ω/m), so its motion repeats every m
revolutions to round-off by construction, and with damping decays at the closed-form rate; a new
user's rotor (SFD on a centring spring, cubic bearing, gravity, β = 0) whose Newmark motion at
5800 rpm is period 2 — the reference is the continued motion itself, which repeats every 2
revolutions — and at 7500 rpm quasi-periodic, with a whirl line at a frequency no period-m
motion (m ≤ 4) can have.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from rotordesign.integrate import Newmark, SteadyStateOptions, linearised_start, steady_state
from rotordesign.integrate.spectrum import lines, whirl_spectrum
from rotordesign.system import Excitation, SecondOrderSystem

SPEED, STEPS, ME, B0 = 2 * np.pi * 20.0, 64, 1e-3, 2e-4


def free_whirl_at(m: int, zeta: float = 0.0) -> tuple[SecondOrderSystem, float]:
    """An isotropic point rotor (unit mass) with unbalance ME [kg m / kg] whose Newmark free
    vibration at SPEED, STEPS steps per revolution, has the frequency SPEED/m exactly; with
    ``zeta`` its free vibration decays. Returns the system and ω_n."""
    dt = 2 * np.pi / SPEED / STEPS
    wn = 2 / dt * np.tan(SPEED / m * dt / 2)  # average acceleration: ω̃ = 2/Δt · arctan(ω Δt/2)
    eye = sp.identity(2, format="csc")
    exc = Excitation(np.array([ME, 0.0]), np.zeros(2), power=2)  # planar: along v only
    system = SecondOrderSystem(
        eye, 2 * zeta * wn * eye, sp.csc_matrix((2, 2)), wn**2 * eye, exc, ()
    )
    return system, wn


def revolutions_after(system, ss, n: int) -> np.ndarray:
    """(n, STEPS, 2): the samples of n more revolutions from the run's final (phase-0) state."""
    nm = Newmark()
    state, out = nm.init(system, ss.speed, ss.q, ss.v), []
    dt = 2 * np.pi / ss.speed / STEPS
    for _ in range(n):
        state, y = nm.march(state, dt, STEPS, np.eye(2))
        out.append(y[:-1])
    return np.array(out)


@pytest.mark.parametrize("m", [2, 3, 4])
def test_a_period_m_motion_is_period_m(m):
    """Regression: a planar motion, revolution r = X cos Ωt + b cos(Ωt/m + 2πr/m), is exactly
    m-periodic, but its revolutions differ in size, so the one-revolution change d₁ is
    m-periodic too, not constant; the old test for a subharmonic asked three consecutive d₁ to
    agree within 5 % and never looked at period m (not settled, error ~1e3 after 300 rev)."""
    system, _ = free_whirl_at(m)
    opts = SteadyStateOptions(steps_per_revolution=STEPS, max_revolutions=300)
    ss = steady_state(system, SPEED, np.eye(2), Newmark(), opts, np.array([B0, 0.0]), np.zeros(2))
    assert ss.converged and ss.period == m and ss.revolutions < 20
    after = revolutions_after(system, ss, 2 * m)
    size = np.abs(after).max()
    assert np.abs(after[m:] - after[:m]).max() < 1e-9 * size  # it repeats after m revolutions
    for k in range(1, m):  # ... and after no fewer
        assert np.abs(after[k : k + m] - after[:m]).max() > 0.05 * size
    r = np.hypot(after[:m, :, 0], after[:m, :, 1]).max()
    assert r * (1 - 1e-12) <= ss.amplitudes[0] <= r * (1 + 1e-3)  # interpolant ≥ the samples
    assert ss.y.shape == (m * STEPS, 2)


@pytest.mark.parametrize("m", [2, 3])
def test_a_slowly_decaying_nearly_periodic_transient_is_not_periodic(m):
    """The same rotor with its free whirl damped (ζ = 3e-4): a transient that is nearly
    m-periodic and decays by exp(−ζ ω_n 2π/Ω) per revolution. After 300 revolutions it is
    still ≫ tol of the orbit (closed form), so the only honest answer is "not settled"."""
    zeta = 3e-4
    system, wn = free_whirl_at(m, zeta)
    opts = SteadyStateOptions(steps_per_revolution=STEPS, max_revolutions=300)
    ss = steady_state(system, SPEED, np.eye(2), Newmark(), opts, np.array([B0, 0.0]), np.zeros(2))
    left = B0 * np.exp(-zeta * wn * 300 * 2 * np.pi / SPEED)  # the free whirl's amplitude
    assert left > 100 * opts.tol * ss.amplitudes[0]
    assert not ss.converged and ss.period == 0 and ss.error > opts.tol


TRIAL_ROTOR = """\
name: trial_rotor
material: {name: steel, E: 2.05e11, rho: 7850}
shaft:
  - {length: 0.10, outer_radius: 0.020}
  - {length: 0.90, outer_radius: 0.025}
  - {length: 0.20, outer_radius: 0.020}
mesh: {max_element_length: 0.05}
masses:
  disk1: {position: 0.35, m: 8.0, J_d: 0.045, J_p: 0.09}
  disk2: {position: 0.70, m: 12.0, J_d: 0.085, J_p: 0.17}
  disk3: {position: 1.15, m: 5.0, J_d: 0.020, J_p: 0.040}
supports:
  brgA: {position: 0.05, k_b: 1.0e6, sfd: {mu: 0.02, R: 0.04, L: 0.012, C: 3.0e-4}}
  brgB: {position: 0.95, k_b: 5.0e7, c_b: 500.0, k_bnl: 1.0e13}
unbalance:
  u2: {at: disk2, me: 1.2e-3, phase_deg: 0}
  u3: {at: disk3, me: 1.0e-4, phase_deg: 90}
damping: {rayleigh: {alpha: 0.1, beta: 0.0}}
gravity: {g: 9.81, direction_deg: -90}
"""


@pytest.fixture(scope="module")
def trial_rotor(tmp_path_factory):
    """A new user's rotor (their time3.yaml): SFD on a 1e6 N/m centring spring at brgA, cubic
    ball bearing at brgB, gravity, mass-proportional damping only (β = 0, so the shaft's highest
    modes ring undamped). Outputs brgA, disk1, disk3."""
    from rotordesign.model.assembly import assemble, rotor_system
    from rotordesign.model.yaml_io import load_model

    path = tmp_path_factory.mktemp("trial") / "rotor.yaml"
    path.write_text(TRIAL_ROTOR)
    model = load_model(path)
    rotor = assemble(model)
    system = rotor_system(model, rotor)
    B = np.hstack([rotor.placement(rotor.location(n)) for n in ("brgA", "disk1", "disk3")])
    return system, B


def test_an_asymmetric_period_two_orbit_of_a_rotor_is_period_two(trial_rotor):
    """Regression (a new user's 5800 rpm run: "not settled (error 1.3e+02) after 1500 rev"
    while the per-revolution radius at brgA repeated every 2 revolutions to 8 digits, 343.24 /
    314.31 µm): the revolutions of the period-2 orbit differ in size (gravity), so d₁
    alternated (1.66 / 1.53) and period 2 was never tried; and the state compared included the
    velocities of undamped shaft modes near 1e5 Hz, whose change stayed at 3e-4 … 3e-3 while
    the outputs repeated to 5e-9. Reference: the motion continued from the detected state
    repeats every 2 revolutions (to tol of the orbit) and not every one."""
    system, B = trial_rotor
    w = 5800 * np.pi / 30
    q0, v0 = linearised_start(system, w)
    opts = SteadyStateOptions(steps_per_revolution=128, max_revolutions=400)
    ss = steady_state(system, w, B, Newmark(), opts, q0, v0)
    assert ss.converged and ss.period == 2 and ss.error < opts.tol
    nm, dt = Newmark(), 2 * np.pi / w / 128
    state, revs = nm.init(system, w, ss.q, ss.v), []
    for _ in range(4):
        state, y = nm.march(state, dt, 128, B)
        revs.append(y[:-1])
    revs = np.array(revs)
    size = np.abs(revs - revs.mean(axis=(0, 1))).max()  # about the mean: gravity
    assert np.abs(revs[2:] - revs[:2]).max() < opts.tol * size  # measured: 1.5e-6
    assert np.abs(revs[1] - revs[0]).max() > 0.1 * size
    radius = np.hypot(revs[..., 0::2], revs[..., 1::2])  # (rev, sample, location)
    mean = revs[:2].reshape(-1, revs.shape[2]).mean(axis=0)  # the orbit's mean position
    about = np.hypot(revs[..., 0::2] - mean[0::2], revs[..., 1::2] - mean[1::2])
    top = about[:2].max(axis=(0, 1))
    assert np.all(top * (1 - opts.tol) <= ss.amplitudes)
    assert np.all(ss.amplitudes <= top * (1 + 1e-3))  # the interpolant between samples
    peaks = radius[:2, :, 0].max(axis=1)  # brgA's largest radius from the axis, revolution by rev
    assert abs(peaks[0] - peaks[1]) > 0.05 * peaks.max()  # two different revolutions


def test_a_quasi_periodic_rotor_motion_is_not_periodic(trial_rotor):
    """The same rotor at 7500 rpm (125 Hz) moves quasi-periodically: its whirl at brgA has a
    strong line at ≈ 54.7 Hz, no multiple of 125/m Hz for any m ≤ max_period (the reference:
    a period-m motion has lines at multiples of Ω/m only). It must not be reported periodic."""
    system, B = trial_rotor
    w = 7500 * np.pi / 30
    q0, v0 = linearised_start(system, w)
    opts = SteadyStateOptions(steps_per_revolution=128, max_revolutions=300, keep_revolutions=200)
    ss = steady_state(system, w, B, Newmark(), opts, q0, v0)
    freq, amp = whirl_spectrum(ss.y[:, :2], 2 * np.pi / w / 128, 4 * 125.0)
    found = lines(freq, amp[:, 0], rel=0.1)
    bin_hz = 125.0 / 200
    off = [f for f, _ in found if all(abs(f - k * 125.0 / m) > 3 * bin_hz
                                      for m in range(1, opts.max_period + 1)
                                      for k in range(-4 * m, 4 * m + 1))]  # fmt: skip
    assert off  # a line no period-m motion has
    assert not ss.converged and ss.period == 0 and ss.error > opts.tol


def test_a_small_support_force_settles_with_the_largest_orbit():
    """Each watched coordinate is judged against its own orbit: on the paper rotor's bistable
    sweep case at 2000 rpm (tol 1e-4) the detection judged everything against the largest
    orbit, at the SFD, and stopped with support 3's casing force (a quarter of support 2's) 6e-4
    off. Reference: the same run continued to tol 1e-9."""
    from pathlib import Path

    from rotordesign.forces.transmitted import rotor_supports
    from rotordesign.model.assembly import assemble, rotor_system
    from rotordesign.model.yaml_io import load_model

    paper = Path(__file__).parents[1] / "studies" / "paper_rotor.yaml"
    model = load_model(paper, {
        "supports.support1.sfd": {"mu": 0.02976, "R": 0.025, "L": 0.005, "C": 5.45e-5},
        "unbalance.u6.me": 7.17363e-4, "damping.rayleigh.beta": 1.0e-4,
    })  # fmt: skip
    rotor = assemble(model)
    system = rotor_system(model, rotor)
    B = np.hstack([rotor.support_placement("support1"), rotor.support_placement("support2")])
    supports = rotor_supports(model, system)
    w = 2000 * np.pi / 30
    q0, v0 = linearised_start(system, w)
    runs = [steady_state(system, w, B, options=SteadyStateOptions(tol=tol, max_revolutions=n),
                         q0=q0, v0=v0, supports=supports)
            for tol, n in ((1e-4, 200), (1e-9, 2000))]  # fmt: skip
    assert all(r.converged for r in runs)
    assert np.max(np.abs(runs[0].forces / runs[1].forces - 1)) < 1e-4
    assert np.max(np.abs(runs[0].amplitudes / runs[1].amplitudes - 1)) < 1e-4
