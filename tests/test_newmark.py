"""Newmark reference integrator (SPEC §4): linear accuracy, order, Newton, failures.

The small systems built here (`jeffcott`, `short_fe_rotor`) are reused by the CasADi-integrator
and sweep tests.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from rotordesign.forces import cubic_support_law, sfd_law
from rotordesign.hb.residual import HarmonicBalance, orbit_amplitude
from rotordesign.integrate import (
    CasadiIntegrator,
    CasadiOptions,
    Newmark,
    NewmarkDivergence,
    NewmarkOptions,
    SteadyStateOptions,
    linearised_start,
    orbit_amplitudes,
    steady_state,
)
from rotordesign.model.assembly import assemble, rotor_system
from rotordesign.model.config import (
    SFD,
    Damping,
    MeshControl,
    PointMass,
    RotorModel,
    ShaftSection,
    Support,
    Unbalance,
)
from rotordesign.system import (
    Excitation,
    ModelValidityError,
    NonlinearElement,
    SecondOrderSystem,
)

SFD_C = 5.45e-5


def jeffcott(sfd_C=None, k_bnl=0.0, me=1e-4, c=100.0, cj=100.0) -> SecondOrderSystem:
    """Disk (10 kg) on a shaft spring (2e6 N/m) to a journal (1 kg) on a centring spring
    (5e5 N/m) with an SFD (paper Table 2 geometry) and/or a cubic spring. DOFs
    [v_disk, w_disk, v_journal, w_journal]; first critical ≈ 30.8 Hz."""
    md, mj, ks, kb = 10.0, 1.0, 2e6, 5e5
    M = np.diag([md, md, mj, mj])
    K = np.array(
        [[ks, 0, -ks, 0], [0, ks, 0, -ks], [-ks, 0, ks + kb, 0], [0, -ks, 0, ks + kb]], float
    )
    B = np.zeros((4, 2))
    B[2, 0] = B[3, 1] = 1.0
    elements = []
    if sfd_C:
        elements.append(NonlinearElement("brg.sfd", sfd_law(), [0.02976, 0.025, 0.005, sfd_C], B))
    if k_bnl:
        elements.append(NonlinearElement("brg.cubic", cubic_support_law(), [k_bnl], B))
    csc = sp.csc_matrix
    return SecondOrderSystem(
        csc(M),
        csc(np.diag([c, c, cj, cj])),
        csc((4, 4)),
        csc(K),
        Excitation(np.array([me, 0, 0, 0.0]), np.array([0, me, 0, 0.0]), power=2),
        tuple(elements),
    )


def short_fe_rotor() -> RotorModel:
    """0.6 m steel shaft, overhung disk with strong gyroscopics, two supports, Rayleigh damping."""
    return RotorModel(
        name="short",
        sections=(ShaftSection(0.6, 0.02),),
        supports=(Support("s1", 0.0, 2e6), Support("s2", 0.4, 2e6, c_b=1000.0)),
        masses=(PointMass("disk", 0.6, 8.0, J_d=0.05, J_p=0.09),),
        unbalances=(Unbalance("u", 0.6, 1e-4, 0.3),),
        damping=Damping("rayleigh", alpha=10.0, beta=2e-5),
    )


def frequency_response(system: SecondOrderSystem, speed: float) -> np.ndarray:
    """Complex Q of (K − Ω²M + iΩ(C + ΩG)) Q = Ω²(f_cos − i f_sin), solved directly."""
    A = system.K - speed**2 * system.M + 1j * speed * (system.C + speed * system.G)
    fc, fs = system.excitation.amplitude(speed)
    return np.linalg.solve(np.asarray(sp.csc_matrix(A).todense()), fc - 1j * fs)


def orbit_max_radius(Qv: complex, Qw: complex, n: int = 20000) -> float:
    wt = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return float(np.hypot((Qv * np.exp(1j * wt)).real, (Qw * np.exp(1j * wt)).real).max())


@pytest.mark.parametrize("hz", [12.0, 45.0])
def test_linear_fe_rotor_matches_frequency_domain(hz):
    """Reference: the frequency-domain unbalance response, solved directly; amplitude (max
    orbit radius) at the disk and at both supports within 0.2 % (gyroscopic rotor)."""
    model = short_fe_rotor()
    rotor = assemble(model)
    system = rotor_system(model, rotor)
    speed = 2 * np.pi * hz
    outs = [rotor.placement(x) for x in (0.0, 0.4, 0.6)]
    ss = steady_state(
        system,
        speed,
        np.hstack(outs),
        Newmark(),
        SteadyStateOptions(steps_per_revolution=256, tol=1e-6),
    )
    assert ss.converged and ss.period == 1
    Q = frequency_response(system, speed)
    ref = [orbit_max_radius(b[:, 0] @ Q, b[:, 1] @ Q) for b in outs]
    np.testing.assert_allclose(ss.amplitudes, ref, rtol=2e-3)


def test_linear_jeffcott_near_resonance_matches_frequency_domain():
    """Reference: frequency-domain response at 30 Hz (≈ 0.97 × first critical), 0.2 %."""
    system = jeffcott()
    speed = 2 * np.pi * 30.0
    ss = steady_state(
        system, speed, np.eye(4), options=SteadyStateOptions(steps_per_revolution=256, tol=1e-6)
    )
    Q = frequency_response(system, speed)
    ref = [orbit_max_radius(Q[0], Q[1]), orbit_max_radius(Q[2], Q[3])]
    np.testing.assert_allclose(ss.amplitudes, ref, rtol=2e-3)


INTEGRATORS = {
    "newmark-full": Newmark(NewmarkOptions(newton="full")),
    "newmark-modified": Newmark(NewmarkOptions(newton="modified")),
}


@pytest.mark.parametrize("name", sorted(INTEGRATORS))
def test_convergence_order_matches_declared_order(name):
    """Reference: a tight-tolerance CVODES solution of the same SFD + cubic Jeffcott transient;
    the fitted slope of log(error) vs log(Δt) must equal the integrator's order() (± 0.15)."""
    integ = INTEGRATORS[name]
    system = jeffcott(sfd_C=SFD_C, k_bnl=1e14)
    speed = 2 * np.pi * 30.0
    period = 2 * np.pi / speed
    q0, v0 = np.zeros(4), np.zeros(4)
    ref_int = CasadiIntegrator(CasadiOptions(plugin="cvodes", reltol=1e-12, abstol=1e-12))
    ref = ref_int.march(ref_int.init(system, speed, q0, v0), 2 * period, 1)[0].q
    errors, dts = [], []
    for n in (32, 64, 128, 256):
        dt = period / n
        state = integ.march(integ.init(system, speed, q0, v0), dt, 2 * n)[0]
        errors.append(np.abs(state.q - ref).max())
        dts.append(dt)
    slope = np.polyfit(np.log(dts), np.log(errors), 1)[0]
    assert slope == pytest.approx(integ.order(), abs=0.15)


def test_step_satisfies_full_equation_of_motion():
    """Reference: the undecomposed Newmark step equation M a + (C+ΩG) v + K q = f + B f_nl,
    evaluated directly; the condensed (Woodbury) Newton must satisfy it to round-off."""
    system = jeffcott(sfd_C=SFD_C, k_bnl=1e14)
    speed, nm = 2 * np.pi * 31.0, Newmark()
    state = nm.init(system, speed, np.zeros(4), np.zeros(4))
    state = nm.march(state, 1e-4, 300)[0]
    new = nm.step(state, 1e-4)
    fnl = (
        system.placement
        @ np.asarray(
            system.local_force(system.placement.T @ new.q, system.placement.T @ new.v)[0]
        ).ravel()
    )
    lhs = system.M @ new.a + system.damping(speed) @ new.v + system.K @ new.q
    rhs = system.excitation(new.t, speed) + fnl
    assert np.abs(lhs - rhs).max() < 1e-9 * np.abs(rhs).max()
    # and the trapezoidal relations between the states
    np.testing.assert_allclose(new.v, state.v + 0.5e-4 * (state.a + new.a), rtol=1e-9, atol=1e-15)


def test_full_and_modified_newton_agree():
    """Reference: each other — both solve the same step equation to the residual tolerance."""
    system = jeffcott(sfd_C=SFD_C)
    speed = 2 * np.pi * 28.0
    q0, v0 = linearised_start(system, speed)
    out = []
    for newton in ("full", "modified"):
        nm = Newmark(NewmarkOptions(newton=newton))
        out.append(nm.march(nm.init(system, speed, q0, v0), 2e-4, 500)[0].q)
    np.testing.assert_allclose(out[0], out[1], rtol=1e-8, atol=1e-14)


def test_jit_compiled_kernels_give_the_same_steps():
    """Reference: the interpreted (SX virtual machine) kernels; compiling them to C must not
    change a single step beyond round-off."""
    system = jeffcott(sfd_C=SFD_C, k_bnl=1e14)
    speed, out = 2 * np.pi * 30.0, []
    for jit in (False, True):
        nm = Newmark(NewmarkOptions(jit=jit))
        out.append(nm.march(nm.init(system, speed, np.zeros(4), np.zeros(4)), 1e-4, 300)[0].q)
    np.testing.assert_allclose(out[1], out[0], rtol=1e-12, atol=1e-18)


def test_step_failure_names_time_speed_and_residual():
    """Failure path: an unreachable residual tolerance must raise NewmarkDivergence with the
    time, speed and residual, never return a state."""
    system = jeffcott(sfd_C=SFD_C)
    nm = Newmark(NewmarkOptions(rtol=0.0, atol=-1.0, max_iter=3))
    state = nm.init(system, 200.0, np.zeros(4), np.zeros(4))
    with pytest.raises(NewmarkDivergence) as info:
        nm.step(state, 1e-4)
    assert info.value.t == pytest.approx(1e-4)
    assert "1909.9 rpm" in str(info.value) and np.isfinite(info.value.residual)


def test_state_beyond_clearance_raises_model_validity_error():
    """Model validity (SPEC §2): a state with ε ≥ 1 stops the run with ModelValidityError naming
    the SFD, the time and speed, and ε — not a NaN."""
    system = jeffcott(sfd_C=SFD_C)
    q0 = np.array([0.0, 0.0, 1.02 * SFD_C, 0.0])
    with pytest.raises(ModelValidityError) as info:
        Newmark().init(system, 2 * np.pi * 30.0, q0, np.zeros(4), t0=0.25)
    assert info.value.element == "brg.sfd" and info.value.value == pytest.approx(1.02)
    assert "1800.0 rpm" in info.value.where and "t = 0.25 s" in info.value.where


def test_heavy_unbalance_orbit_saturates_below_clearance():
    """Physics (SPEC §2): the π-film force grows without bound as ε → 1, so a heavy unbalance
    drives the journal close to the housing but every accepted step keeps ε < 1, finite."""
    system = jeffcott(sfd_C=SFD_C, me=2e-2)
    nm, speed = Newmark(), 2 * np.pi * 30.0
    state = nm.init(system, speed, np.zeros(4), np.zeros(4))
    _, y = nm.march(state, 2 * np.pi / speed / 128, 128 * 20, np.eye(4)[:, 2:])
    eps = np.hypot(y[:, 0], y[:, 1]) / SFD_C
    assert np.all(np.isfinite(eps)) and 0.98 < eps.max() < 1.0


def sfd_end_rotor(C: float) -> RotorModel:
    """1 m shaft, 5 kg disk at mid-span (me = 1e-3 kg m), two 1e6 N/m supports, an SFD of
    clearance C at the free end x = 1 m; coarse mesh (20 DOFs) to keep the tests fast."""
    return RotorModel(
        name="sfd_end",
        sections=(ShaftSection(1.0, 0.025),),
        supports=(
            Support("s1", 0.0, 1e6),
            Support("s2", 1.0, 1e6, sfd=SFD(0.02976, 0.025, 0.005, C)),
        ),
        masses=(PointMass("d1", 0.5, 5.0, J_d=0.05, J_p=0.1),),
        unbalances=(Unbalance("u", 0.5, 1e-3),),
        damping=Damping("rayleigh", beta=2e-4),
        mesh=MeshControl(0.25),
    )


@pytest.mark.parametrize("C", [1e-5, 1e-7])
def test_poor_force_guess_is_not_reported_as_contact(C):
    """Reference: harmonic balance (5 harmonics) of the same rotor at 2900 rpm, ε = 0.43 for
    C = 1e-5 m and 7e-5 for C = 1e-7 m (fine-step Newmark agrees). At the default 128 steps/rev
    from the linearised start, the second step's extrapolated force guess leaves ε < 1: the
    integrator used to report an unconverged trial iterate as contact (ModelValidityError,
    ε = 1.2) or, for the stiff C = 1e-7 damper, stall at the round-off floor of the residual.
    Now it must reach the HB amplitude within 0.5 %."""
    model = sfd_end_rotor(C)
    rotor = assemble(model)
    system = rotor_system(model, rotor)
    speed, B = 2900 * np.pi / 30, rotor.placement(1.0)
    hb = HarmonicBalance(system, 5)
    ref = orbit_amplitude(hb.response(hb.solve(speed), speed, B))
    q0, v0 = linearised_start(system, speed)
    ss = steady_state(system, speed, B, Newmark(), SteadyStateOptions(max_revolutions=30), q0, v0)
    assert ss.amplitudes[0] == pytest.approx(ref, rel=5e-3)
    assert np.all(np.abs(ss.amplitude_history[-5:, 0] / ss.amplitudes[0] - 1) < 1e-4)  # settled


def test_start_beyond_clearance_raises_model_validity_error_in_steady_state():
    """Model validity (SPEC §2): a genuinely invalid state (the start at ε = 1.05) still raises
    ModelValidityError naming the SFD, time, speed and ε — from the steady-state driver too."""
    model = sfd_end_rotor(1e-5)
    rotor = assemble(model)
    system = rotor_system(model, rotor)
    q0 = 1.05e-5 * rotor.placement(1.0)[:, 0]
    with pytest.raises(ModelValidityError) as info:
        steady_state(system, 2900 * np.pi / 30, rotor.placement(1.0), q0=q0)
    assert info.value.element == "s2.sfd" and info.value.value == pytest.approx(1.05)
    assert "2900.0 rpm" in info.value.where and "t = 0 s" in info.value.where


def test_orbit_amplitude_counts_the_nyquist_bin_once():
    """Reference: the band-limited orbit (a cos 4θ, sin θ) itself, 8 samples per period (4 is the
    Nyquist harmonic), its max radius on a fine grid; the interpolant must also pass through the
    samples (zero-padding used to double the Nyquist bin)."""
    n, a = 8, 0.7
    th = 2 * np.pi * np.arange(n) / n
    y = np.stack([a * np.cos(4 * th), np.sin(th)], axis=1)
    fine = np.linspace(0, 2 * np.pi, 100000, endpoint=False)
    ref = np.hypot(a * np.cos(4 * fine), np.sin(fine)).max()
    assert orbit_amplitudes(y)[0] == pytest.approx(ref, rel=1e-9)
    assert orbit_amplitudes(y, oversample=1)[0] == pytest.approx(np.hypot(y[:, 0], y[:, 1]).max())


def test_a_failed_step_near_the_clearance_says_so():
    """A Newmark step that fails with the SFD journal at the clearance was blamed on the step
    length ("reduce Δt") although the orbit had grown into the clearance (a new user's
    self-excited compressor). Reference: ε = |u| / C of a journal displaced by hand."""
    from _rotors import FILM, jeffcott

    from rotordesign.integrate.newmark import _near_limit
    from rotordesign.model.assembly import assemble, rotor_system

    model = jeffcott(0.1, sfd=FILM)
    rotor = assemble(model)
    system = rotor_system(model, rotor)
    B = rotor.support_placement("a")
    for eps, said in ((0.5, False), (0.95, True)):
        q = B @ np.array([eps * FILM.C, 0.0]) / (B.T @ B)[0, 0]  # u = Bᵀ q = (ε C, 0)
        note = _near_limit(system, q)
        assert bool(note) is said, (eps, note)
        if said:
            assert "a.sfd" in note and "0.950" in note and "shorter step does not cure" in note
