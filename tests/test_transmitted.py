"""Forces transmitted to the casing (rotordesign/forces/transmitted.py).

References: the force balance of the whole rotor (Σ casing forces = unbalance force − inertia
force of the rotor, from its own equations of motion summed over the translational DOFs), the
closed-form π-film force on a circular centred orbit (SPEC §2), the transmissibility of a
single-DOF isolator, and HB against Newmark on the same rotor.
"""

import casadi as ca
import numpy as np
import pytest
from _rotors import FILM, MU, C, L, R, jeffcott

from rotordesign.forces import cubic_support_law, sfd_law
from rotordesign.forces.transmitted import (
    Support,
    isotropic,
    linear_force_ellipse,
    magnitude,
    periodic_force,
    rotor_supports,
    samples_from_phasors,
)
from rotordesign.hb import HarmonicBalance
from rotordesign.integrate import Newmark, SteadyStateOptions, steady_state
from rotordesign.model.assembly import assemble, rotor_system
from rotordesign.model.config import RotorModel
from rotordesign.model.config import Support as SupportConfig
from rotordesign.system import Excitation, NonlinearElement, SecondOrderSystem


def jeffcott_model(k_bnl: float = 0.0, anisotropic: bool = False) -> RotorModel:
    """tests/_rotors.py's Jeffcott rotor with an SFD (and optionally a cubic spring) at support a
    and, ``anisotropic``, a cross-coupled bearing at b."""
    b = None
    if anisotropic:
        b = SupportConfig("b", 0.58, k_vv=2e6, k_ww=3e6, k_vw=4e5, k_wv=-3e5, c_vv=150.0,
                          c_ww=250.0, c_vw=20.0)  # fmt: skip
    return jeffcott(0.05, b, sfd=FILM, k_bnl=k_bnl)


def translation(n_dof: int) -> np.ndarray:
    """(n, 2): rigid translations in v and w (the v, w DOFs of every node)."""
    r = np.zeros((n_dof, 2))
    r[0::4, 0] = r[1::4, 1] = 1.0
    return r


@pytest.mark.parametrize("k_bnl, anisotropic", [(0.0, False), (3e13, False), (0.0, True)])
def test_force_balance_on_a_jeffcott_rotor_by_hb(k_bnl, anisotropic):
    """At each speed and every harmonic 0..H: Σ_s F_s = F_unb − Σ M q̈ (the rotor's own
    equations summed over its translations: the shaft's internal forces cancel). With the cubic
    spring or the cross-coupled bearing the orbit is not circular and has higher harmonics:
    checked harmonic by harmonic."""
    model = jeffcott_model(k_bnl, anisotropic)
    rotor = assemble(model)
    system = rotor_system(model, rotor)
    supports = rotor_supports(model, system)
    H = 3
    hb = HarmonicBalance(system, H, 64)
    r = translation(system.n_dof)
    Mr = system.M @ r
    for w in (150.0, 420.0, 700.0):
        x = hb.solve(w)
        total = np.zeros((H + 1, 2), dtype=complex)  # phasors of Σ F_s
        n = 512
        for s in supports:
            U = hb.response(x, w, s.placement)
            f = periodic_force(s, U, w, n)
            assert f.max > 0
            u, v = samples_from_phasors(U, w, n)
            F = s.casing_force(u, v, w)
            spec = np.fft.rfft(F, axis=1) / n
            total[0] += spec[:, 0]
            total[1:] += 2 * spec[:, 1 : H + 1].T
        inertia = hb.response(x, w, Mr)  # phasors of rᵀ M q
        h = np.arange(H + 1)[:, None]
        inertia = -((h * w) ** 2) * inertia  # of rᵀ M q̈
        fc, fs = system.excitation.amplitude(w)
        unb = np.zeros((H + 1, 2), dtype=complex)
        unb[1] = r.T @ (fc - 1j * fs)
        scale = np.abs(unb[1]).max()
        np.testing.assert_allclose(total, unb - inertia, rtol=0, atol=1e-8 * scale)


def test_force_balance_on_a_jeffcott_rotor_by_newmark():
    """Every Newmark step satisfies the equations of motion, so at every step Σ_s F_s(q, q̇) =
    F_unb(t) − rᵀ M q̈ (to the Newton tolerance), from rest through the transient."""
    model = jeffcott_model(3e13)
    rotor = assemble(model)
    system = rotor_system(model, rotor)
    supports = rotor_supports(model, system)
    r = translation(system.n_dof)
    w = 420.0
    nm = Newmark()
    state = nm.init(system, w, np.zeros(system.n_dof), np.zeros(system.n_dof))
    dt = 2 * np.pi / w / 64
    fc, fs = system.excitation.amplitude(w)
    worst, scale = 0.0, np.abs(r.T @ fc).max()
    for _ in range(64 * 6):
        state = nm.step(state, dt)
        F = sum(
            s.casing_force(s.placement.T @ state.q, s.placement.T @ state.v, w) for s in supports
        )
        f_unb = r.T @ (fc * np.cos(w * state.t) + fs * np.sin(w * state.t))
        worst = max(worst, np.abs(F.ravel() - (f_unb - r.T @ (system.M @ state.a))).max())
    assert worst < 1e-7 * scale


@pytest.mark.parametrize("eps", [0.1, 0.5, 0.9])
def test_film_force_on_a_circular_centred_orbit_matches_closed_form(eps):
    """CCO (SPEC §2): F_r = −k_s 2ε²Ω/(1−ε²)², F_t = −k_s πεΩ/(2(1−ε²)^1.5), constant along the
    orbit: the film force on the housing, its max over the period and its first harmonic."""
    w = 500.0
    sfd = NonlinearElement("a.sfd", sfd_law(), [MU, R, L, C], np.eye(2))
    s = Support("a", np.eye(2), (), (sfd,))
    ks = MU * R * L**3 / C**2
    Fr = -ks * 2 * eps**2 * w / (1 - eps**2) ** 2
    Ft = -ks * np.pi * eps * w / (2 * (1 - eps**2) ** 1.5)
    phasors = np.array([[0, 0], [eps * C, -1j * eps * C]])  # v = eC cos τ, w = eC sin τ
    f = periodic_force(s, phasors, w)
    assert f.max == pytest.approx(np.hypot(Fr, Ft), rel=1e-12)
    assert f.elements["a.sfd"] == pytest.approx(np.hypot(Fr, Ft), rel=1e-12)
    assert f.harmonics[1] == pytest.approx(np.hypot(Fr, Ft), rel=1e-10)
    assert f.harmonics[0] < 1e-9 * f.max
    # direction: on the housing, −(F_r e_r + F_t e_t) at τ = 0 (journal at (eC, 0))
    F0 = s.casing_force(np.array([eps * C, 0.0]), np.array([0.0, eps * C * w]), w)
    np.testing.assert_allclose(F0.ravel(), [-Fr, -Ft], rtol=1e-12)


def test_casing_force_is_the_same_expression_in_casadi():
    """The one definition evaluates on CasADi symbols (SX and MX, parameters symbolic too, as
    an optimiser needs) to the numbers it gives on numpy samples; and it differentiates."""
    sfd = NonlinearElement("a.sfd", sfd_law(), [MU, R, L, C], np.eye(2))
    cubic = NonlinearElement("a.cubic", cubic_support_law(), [2e13], np.eye(2))
    s = Support("a", np.eye(2), (isotropic(1e6, 80.0),), (sfd, cubic))
    rng = np.random.default_rng(3)
    u, v, w = 2e-5 * rng.standard_normal((2, 7)), 1e-2 * rng.standard_normal((2, 7)), 400.0
    want = s.casing_force(u, v, w)
    for sym in (ca.SX, ca.MX):
        U, V, P = sym.sym("u", 2, 7), sym.sym("v", 2, 7), sym.sym("p", 4)
        F = s.casing_force(U, V, w, params=[P, ca.DM([2e13])])
        f = ca.Function("F", [U, V, P], [F, ca.jacobian(ca.vec(magnitude(F)), P)])
        got, dF = f(u, v, [MU, R, L, C])
        np.testing.assert_allclose(np.asarray(got), want, rtol=1e-12)
        assert np.all(np.isfinite(np.asarray(dF))) and np.abs(np.asarray(dF)).max() > 0


def test_element_forces_by_the_buffered_map_equal_the_law_called_per_sample():
    """Reference: the force law called on one sample at a time (plain CasADi calls). The
    buffered map reuses one input buffer per (law, sample count): a second orbit with other
    parameters through the same buffers must not see the first one's."""
    rng = np.random.default_rng(5)
    law = sfd_law()  # one law object: both orbits go through the same buffers
    f = law.function
    for params in ([MU, R, L, C], [2 * MU, R, L, 1.5 * C]):
        s = Support("a", np.eye(2), (), (NonlinearElement("a.sfd", law, params, np.eye(2)),))
        u, v = 2e-5 * rng.standard_normal((2, 9)), 1e-2 * rng.standard_normal((2, 9))
        got = s.element_forces(u, v)["a.sfd"]
        want = np.column_stack([-np.asarray(f(u[:, j], v[:, j], params)).ravel() for j in range(9)])
        np.testing.assert_allclose(got, want, rtol=1e-14, atol=0)


@pytest.mark.parametrize("zeta", [0.02, 0.2])
def test_transmissibility_of_a_single_dof_isolator(zeta):
    """Mass m on a spring k and damper c, force F₀ cos ωt: |F_T|/F₀ = √(1 + (2ζr)²) /
    √((1 − r²)² + (2ζr)²), r = ω/ω_n. By the complex solve and by HB with a (zero) cubic
    element on the support, and by Newmark to steady state."""
    m, k, F0 = 5.0, 2e5, 10.0
    c = 2 * zeta * np.sqrt(k * m)
    wn = np.sqrt(k / m)
    ratios = np.array([0.3, 1.0, np.sqrt(2.0), 3.0])
    want = np.sqrt(1 + (2 * zeta * ratios) ** 2) / np.sqrt(
        (1 - ratios**2) ** 2 + (2 * zeta * ratios) ** 2
    )
    sup = Support("iso", np.eye(2), (isotropic(k, c),))
    speeds = ratios * wn
    U = np.array([[F0 / (k - m * w**2 + 1j * c * w), -1j * F0 / (k - m * w**2 + 1j * c * w)]
                  for w in speeds])  # fmt: skip
    np.testing.assert_allclose(linear_force_ellipse(sup, U, speeds) / F0, want, rtol=1e-12)

    zero_cubic = NonlinearElement("iso.cubic", cubic_support_law(), [0.0], np.eye(2))
    system = SecondOrderSystem(
        m * np.eye(2), c * np.eye(2), np.zeros((2, 2)), k * np.eye(2),
        Excitation(np.array([F0, 0.0]), np.array([0.0, F0]), power=0), (zero_cubic,),
    )  # fmt: skip
    sup_nl = Support("iso", np.eye(2), (isotropic(k, c),), (zero_cubic,))
    hb = HarmonicBalance(system, 1)
    for w, t in zip(speeds, want, strict=True):
        x = hb.solve(w)
        assert periodic_force(sup_nl, hb.response(x, w, np.eye(2)), w).max / F0 == pytest.approx(
            t, rel=1e-9
        )
    w, t = speeds[1], want[1]
    opts = SteadyStateOptions(steps_per_revolution=256, tol=1e-9, max_revolutions=4000)
    ss = steady_state(system, w, np.eye(2), Newmark(), opts, supports=(sup_nl,))
    assert ss.converged
    # Newmark's period error at 256 steps a revolution: (ω Δt)²/12 ≈ 5e-5
    assert ss.forces[0] / F0 == pytest.approx(t, rel=5e-4)
    assert ss.force_history.shape == (ss.revolutions, 1)


def test_newmark_and_hb_agree_on_the_forces_of_the_paper_rotor_with_an_sfd():
    """Issue 10's check: the paper rotor (studies/paper_rotor.yaml) with the Table 2 SFD at
    support 1 (C = 55 µm): at three speeds — below the 1st critical's peak, between the 2nd
    and 3rd, at the 3rd — the force on the casing at every support and the SFD film force by
    Newmark (steady state, 128 steps a revolution) and by HB (H = 1, exact for this isotropic
    rotor) agree within 1 %."""
    from pathlib import Path

    from rotordesign.forces.transmitted import periodic_forces
    from rotordesign.integrate import linearised_start
    from rotordesign.model.yaml_io import load_model

    path = Path(__file__).parents[1] / "studies" / "paper_rotor.yaml"
    sfd = {"mu": 0.02976, "R": 0.025, "L": 0.005, "C": 5.5e-5}
    model = load_model(path, {"supports.support1.sfd": sfd})
    rotor = assemble(model)
    system = rotor_system(model, rotor)
    supports = rotor_supports(model, system)
    hb = HarmonicBalance(system, 1)
    P = np.hstack([s.placement for s in supports])
    opts = SteadyStateOptions(tol=1e-4, max_revolutions=400)  # measured: agree within 0.2 %
    for rpm in (2150.0, 3500.0, 4600.0):
        w = rpm * np.pi / 30
        x = hb.solve(w)
        table = periodic_forces(supports, hb.responses(x[None], np.array([w]), P), [w])
        q0, v0 = linearised_start(system, w)
        ss = steady_state(system, w, P[:, :2], Newmark(), opts, q0, v0, supports=supports)
        assert ss.converged and ss.period == 1
        assert ss.force_names == table.supports
        np.testing.assert_allclose(ss.forces, table.max[0], rtol=1e-2)
        np.testing.assert_allclose(ss.element_forces["support1.sfd"], table.element_max[0, 0],
                                   rtol=1e-2)  # fmt: skip
        assert ss.forces.min() > 1.0  # newtons, not a vanishing comparison


def test_docs_design_example_runs(monkeypatch, capsys):
    """The Python example of docs/design.md runs as written and prints the forces it says."""
    import re
    from pathlib import Path

    root = Path(__file__).parents[1]
    code = re.findall(r"```python\n(.*?)```", (root / "docs" / "design.md").read_text(), re.S)
    monkeypatch.chdir(root)
    exec(compile(code[0], "docs/design.md", "exec"), {})
    out = capsys.readouterr().out
    assert "support1" in out and "support3" in out
