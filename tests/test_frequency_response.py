"""Linear unbalance response against independent references (issue 2, item 5)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.integrate import solve_ivp

from rotordesign.analyses import frequency_response as fr
from rotordesign.model.assembly import assemble, unbalance_excitation
from rotordesign.model.config import (
    Damping,
    Material,
    MeshControl,
    PointMass,
    RotorModel,
    ShaftSection,
    Support,
    Unbalance,
)

TWO_PI = 2 * np.pi
STEEL = Material(2.1e11, 7850.0)


def test_orbit_axes_match_a_sampled_orbit():
    """Reference: brute-force max/min of √(v² + w²) over 20 000 samples of one period."""
    rng = np.random.default_rng(3)
    theta = np.linspace(0, 2 * np.pi, 20001)
    for _ in range(20):
        V, W = rng.normal(size=2) + 1j * rng.normal(size=2)
        r = np.hypot(np.real(V * np.exp(1j * theta)), np.real(W * np.exp(1j * theta)))
        a, b = fr.orbit_axes(V, W)
        # r² = b² + (a² − b²) sin²δ near an extreme: sampling misses it by ≤ a² (Δθ/2)²
        tol = a**2 * (theta[1] / 2) ** 2
        assert abs(r.max() ** 2 - a**2) <= tol and abs(r.min() ** 2 - b**2) <= tol
    a, b = fr.orbit_axes(2.0, -2.0j)  # forward circle of radius |V|
    assert (a, b) == pytest.approx((2.0, 2.0))


def rigid_jeffcott(me: float = 1e-4, c_b: float = 0.0, E: float = 2.1e18) -> RotorModel:
    """A disk at mid-span of a near-rigid, near-massless shaft on two equal springs: a single
    DOF per direction, k = 2 k_b, c = 2 c_b, m = disk mass (symmetric: no tilt coupling)."""
    shaft = Material(E, 1e-3)  # shaft compliance 2e-8 of the supports' at 2.1e18, mass 1e-6 kg
    return RotorModel(
        "jeffcott",
        (ShaftSection(0.6, 0.02, material=shaft),),
        (Support("a", 0.0, 5e5, c_b=c_b), Support("b", 0.6, 5e5, c_b=c_b)),
        (PointMass("disk", 0.3, 10.0, 0.05, 0.08),),
        (Unbalance("u", 0.3, me, phase=0.4),),
        mesh=MeshControl(0.1),
    )


@pytest.mark.parametrize("c_b", [0.0, 150.0])
def test_jeffcott_response_matches_single_dof_closed_form(c_b):
    """Reference: SDOF forced response X = me Ω² / (k − mΩ² + icΩ), forward circular orbit,
    v = |X| cos(Ωt + φ + arg X) with the unbalance phase φ (undamped and damped)."""
    model = rigid_jeffcott(c_b=c_b)
    k, c, m, me, phase = 1e6, 2 * c_b, 10.0, 1e-4, 0.4
    speeds = np.array([50.0, 200.0, 330.0, 400.0, 900.0])  # ω_n = 316 rad/s
    resp = fr.unbalance_response(model, speeds)
    X = me * speeds**2 / (k - m * speeds**2 + 1j * c * speeds)
    np.testing.assert_allclose(resp.amplitude("disk"), np.abs(X), rtol=1e-6)
    a, b = fr.orbit_axes(*resp.vw("disk"))
    np.testing.assert_allclose(b, a, rtol=1e-6)  # circular
    want = np.degrees(np.angle(X * np.exp(1j * phase)))
    np.testing.assert_allclose(resp.phase_deg("disk"), want, atol=1e-4)


def test_peak_refinement_finds_the_damped_resonance():
    """Reference: |me Ω² / (k − mΩ² + icΩ)| peaks at Ω = ω_n / √(1 − 2ζ²) with the value
    me/(m·2ζ√(1 − ζ²)) (unbalance-type forcing). A peak is flat: rounding ε in the solve moves
    its location by ~√ε, hence 1e-4 on the speed (a softer shaft, less rounding: 1.7e-6 shift)."""
    model = rigid_jeffcott(c_b=300.0, E=2.1e16)
    k, c, m, me = 1e6, 600.0, 10.0, 1e-4
    wn, zeta = np.sqrt(k / m), c / (2 * np.sqrt(k * m))
    resp = fr.unbalance_response(model, np.linspace(200.0, 500.0, 31))
    (peak,) = fr.peaks(resp, "disk")
    assert peak.hz * TWO_PI == pytest.approx(wn / np.sqrt(1 - 2 * zeta**2), rel=1e-4)
    assert peak.amplitude == pytest.approx(me / (m * 2 * zeta * np.sqrt(1 - zeta**2)), rel=1e-5)
    assert peak.amplitude >= resp.amplitude("disk").max()


def flexible_rotor() -> RotorModel:
    return RotorModel(
        "flex",
        (ShaftSection(0.8, 0.015, material=STEEL),),
        (Support("a", 0.05, 2e6, c_b=100.0), Support("b", 0.75, 8e6)),
        (PointMass("d1", 0.3, 6.0, 0.03, 0.05), PointMass("d2", 0.6, 4.0, 0.02, 0.03)),
        (Unbalance("u1", 0.3, 2e-4), Unbalance("u2", 0.47, 1e-4, phase=2.0)),
        damping=Damping("rayleigh", 1.0, 2e-5),
        mesh=MeshControl(0.1),
    )


def _with_bearing_b(model: RotorModel, **coefficients) -> RotorModel:
    a, b = model.supports
    return replace(model, supports=(a, replace(b, **coefficients)))


# every path of fr.LinearSolves: dense (36 DOFs), banded with the bending planes split
# (isotropic, 324 DOFs), banded unsplit (a cross-coupled bearing couples the planes), sparse LU
# per speed (a bearing tabulated over speed)
SOLVER_PATHS = {
    "dense": lambda m: m,
    "banded, planes split": lambda m: replace(m, mesh=MeshControl(0.01)),
    "banded, planes coupled": lambda m: _with_bearing_b(
        replace(m, mesh=MeshControl(0.01)), k_vv=8e6, k_ww=5e6, k_vw=1e6, c_wv=40.0
    ),
    "sparse, tabulated": lambda m: _with_bearing_b(
        m, k_vv=(6e6, 9e6), k_ww=(5e6, 8e6), c_vv=(30.0, 60.0), speeds=(0.0, 1000.0)
    ),
}


@pytest.mark.parametrize("path", SOLVER_PATHS)
def test_response_equals_a_direct_dense_solve(path):
    """Reference: numpy's dense solve of the same equations, assembled by hand from M, C, G, K
    (K(Ω), C(Ω) of a tabulated bearing from the system at that speed) and the unbalance written
    out from its definition F_v = me Ω² cos(Ωt + φ), F_w = sin."""
    from rotordesign.model.assembly import rotor_system

    model = SOLVER_PATHS[path](flexible_rotor())
    rotor = assemble(model)
    system = rotor_system(model, rotor, nonlinear=False)
    speeds = np.array([100.0, 420.0, 777.0])
    resp = fr.unbalance_response(rotor, speeds)
    M, G = (A.toarray() for A in (rotor.M, rotor.G))
    for speed, Q in zip(speeds, resp.Q, strict=True):
        F = np.zeros(rotor.n_dof, dtype=complex)
        for u in model.unbalances:
            b = rotor.placement(
                u.position
            )  # me Ω² (cos, sin)(Ωt + φ) = Re(me Ω² e^{iφ}(1, −i) e^{iΩt})
            F += u.me * speed**2 * np.exp(1j * u.phase) * (b[:, 0] - 1j * b[:, 1])
        K = np.asarray(sp.csr_matrix(system.stiffness(speed)).toarray())
        C = np.asarray(sp.csr_matrix(system.damping(speed)).toarray()) - speed * G  # C(Ω)
        Z = K - speed**2 * M + 1j * speed * (C + speed * G)
        if path == "dense":
            np.testing.assert_allclose(Q, np.linalg.solve(Z, F), rtol=1e-10, atol=1e-14)
            continue
        # the fine meshes are ill-conditioned (κ(Z) ≈ 3e8): two backward-stable solvers then
        # agree only to ~κ ε. Checked: the normwise backward error (round-off: ≤ 1e-16 seen) and
        # the agreement with the dense solve within κ ε
        backward = np.abs(Z @ Q - F).max() / (np.abs(Z).max() * np.abs(Q).max())
        assert backward < 1e-14
        dense = np.linalg.solve(Z, F)
        kappa = np.linalg.cond(Z)
        assert np.abs(Q - dense).max() <= kappa * np.finfo(float).eps * np.abs(dense).max()


def test_response_is_the_steady_state_of_the_time_domain_equations():
    """Reference: explicit time integration (scipy DOP853) of M q'' + (C + ΩG) q' + K q =
    f(t) from the predicted state at t = 0: it must follow q(t) = Re(Q e^{iΩt}) for a period —
    this checks the sign of the load, of G and of the phase convention end to end."""
    # coarse mesh and no βK damping keep the ODE non-stiff for the explicit integrator
    model = RotorModel(
        "coarse",
        (ShaftSection(0.8, 0.015, material=STEEL),),
        (Support("a", 0.0, 2e6, c_b=100.0), Support("b", 0.8, 8e6)),
        (PointMass("d1", 0.3, 6.0, 0.03, 0.05), PointMass("d2", 0.6, 4.0, 0.02, 0.03)),
        (Unbalance("u1", 0.3, 2e-4), Unbalance("u2", 0.6, 1e-4, phase=2.0)),
        damping=Damping("rayleigh", 3.0, 0.0),
        mesh=MeshControl(0.3),
    )
    rotor = assemble(model)
    speed = 420.0
    exc = unbalance_excitation(rotor)
    (Q,) = fr.unbalance_response(rotor, [speed]).Q
    M, D, K = (A.toarray() for A in (rotor.M, rotor.C + speed * rotor.G, rotor.K))
    Minv = np.linalg.inv(M)
    n = rotor.n_dof
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ D]])

    def rhs(t, y):
        return A @ y + np.concatenate([np.zeros(n), Minv @ exc(t, speed)])

    period = TWO_PI / speed
    y0 = np.concatenate([Q.real, (1j * speed * Q).real])
    t = np.linspace(0, period, 9)
    sol = solve_ivp(rhs, (0, period), y0, method="DOP853", t_eval=t, rtol=1e-11, atol=1e-16)
    predicted = np.real(Q[:, None] * np.exp(1j * speed * t))
    scale = np.abs(Q).max()
    assert np.abs(sol.y[:n] - predicted).max() < 1e-5 * scale


def test_orbit_helper_traces_the_semi_major_axis():
    """Reference: the closed-form semi-major axis vs the sampled orbit from ``orbit``."""
    resp = fr.unbalance_response(flexible_rotor(), [300.0, 650.0])
    for i in range(2):
        v, w = resp.orbit("b", i, n_points=4001)
        assert np.hypot(v, w).max() == pytest.approx(resp.amplitude("b")[i], rel=1e-6)


def test_unbalance_analysis_lists_the_closed_form_peak_and_overlays_cases(tmp_path):
    """Reference: the damped SDOF peak (as above) through the study analysis `unbalance`,
    and its CSV read back by `combine` for an overlay of two cases."""
    import json

    from rotordesign.analyses import unbalance
    from rotordesign.analyses.base import AnalysisContext

    k, m, me = 1e6, 10.0, 1e-4
    options = unbalance.Options(speed_range_rpm=(2000.0, 4500.0), n_speeds=51)
    cases = []
    for c_b in (300.0, 600.0):
        out = tmp_path / f"c{c_b:g}"
        ctx = AnalysisContext(rigid_jeffcott(c_b=c_b, E=2.1e16), out, progress=lambda s: None,
                              figures=c_b == 300.0, nodes=("disk", "a"))  # fmt: skip
        summary = unbalance.run(ctx, options)
        json.dumps(summary)
        zeta = 2 * c_b / (2 * np.sqrt(k * m))
        (peak,) = summary["peaks"]["disk"]
        assert peak["amplitude_m"] == pytest.approx(
            me / (m * 2 * zeta * np.sqrt(1 - zeta**2)), rel=1e-5
        )
        cases.append(({"supports.a.c_b": c_b}, summary, out))
    assert (tmp_path / "c300" / "frc_linear.png").exists()
    rpm, amps = unbalance.read_curve(tmp_path / "c300" / "frc_linear.csv")
    assert len(rpm) == 51 and set(amps) == {"disk", "a"}
    assert unbalance.combine(cases, tmp_path) == {"n_curves": 2}
    assert (tmp_path / "frc_linear_overlay_disk.png").exists()


def test_unbalance_analysis_from_rest(tmp_path):
    """A speed range from 0 rpm: the response at rest is zero (no unbalance force), the peak is
    the closed-form damped SDOF one (reference as above), the figure is drawn on a log axis."""
    from rotordesign.analyses import unbalance
    from rotordesign.analyses.base import AnalysisContext

    k, m, me, c_b = 1e6, 10.0, 1e-4, 300.0
    options = unbalance.Options(speed_range_rpm=(0.0, 4500.0), n_speeds=91, log_scale=True)
    ctx = AnalysisContext(rigid_jeffcott(c_b=c_b, E=2.1e16), tmp_path, progress=lambda s: None,
                          figures=True, nodes=("disk",))  # fmt: skip
    summary = unbalance.run(ctx, options)
    zeta = c_b / np.sqrt(k * m)
    (peak,) = summary["peaks"]["disk"]
    assert peak["amplitude_m"] == pytest.approx(me / (m * 2 * zeta * np.sqrt(1 - zeta**2)), 1e-5)
    rpm, amps = unbalance.read_curve(tmp_path / "frc_linear.csv")
    assert rpm[0] == 0.0 and amps["disk"][0] == 0.0
    assert (tmp_path / "frc_linear.png").stat().st_size > 0
