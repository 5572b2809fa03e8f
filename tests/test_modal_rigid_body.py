"""Modal analysis, Campbell and critical speeds of rotors whose K is only positive semi-definite:
rigid-body modes (a free-free rotor; a rotor held at one bearing only, e.g. an SFD without a
centring spring left out of the linear analyses).

Assembled in floating point, such a K is singular only to rounding: SuperLU factors it and the
shift-invert about λ = 0 returned noise (before: the free-free beam's first "mode" at 0 Hz with
ζ = 0.17, the user's rotor modes at 27–141 Hz with ζ = ±0.98…±0.22, and a traceback from the
critical speeds). References: Euler–Bernoulli beams (free-free: cos βL cosh βL = 1; pinned-free:
tan βL = tanh βL, Blevins Table 8-1), a rigid body's nutation Ω J_p / J_t, and dense LAPACK
solves of the same matrices (the symmetric K φ = ω² M φ; the QZ of the first-order pencil).
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as la
import scipy.sparse as sp
from _rotors import pivot_rotor_yaml
from test_modal import FREE_FREE, beam, euler_bernoulli_hz

from rotordesign.analyses import eigen, modal
from rotordesign.cli import main
from rotordesign.model.assembly import assemble
from rotordesign.model.config import Support
from rotordesign.model.yaml_io import load_model

TWO_PI = 2 * np.pi
PINNED_FREE = [3.926602312, 7.068582745, 10.21017612, 13.35176878]  # tan βL = tanh βL


@pytest.fixture
def user_rotor(tmp_path):
    """The user's rotor (the reported repro, tests/_rotors.py): a stiff ball bearing at brgA,
    an SFD with k_b = 0 at brgB — linear analyses leave the SFD out, so it pivots about brgA."""

    def write(extra: str = ""):
        path = tmp_path / "kb0.yaml"
        path.write_text(pivot_rotor_yaml() + extra)
        return path

    return write


def dense_undamped_hz(rotor, count: int) -> np.ndarray:
    """Reference: LAPACK's symmetric-definite K φ = ω² M φ of the same matrices (positive ω,
    each twice: the two bending planes)."""
    w2 = la.eigh(rotor.K.toarray(), rotor.M.toarray(), eigvals_only=True)
    w = np.sqrt(w2[w2 > 1.0])  # the rigid-body ω² are ±1e-9 (rounding): left out
    return w[:count] / TWO_PI


def backward_errors(system, speed: float, modes) -> np.ndarray:
    M, D, K = system.M, system.damping(speed), system.stiffness(speed)
    lam = np.array([m.eigenvalue for m in modes])
    phi = np.array([m.shape for m in modes]).T
    return eigen.backward_errors(M, D, K, lam, phi)


@pytest.mark.parametrize("method", ["auto", "sparse", "dense"])
def test_free_free_beam_above_the_dense_limit(method):
    """Reference: free-free Euler–Bernoulli beam, 40 elements (164 DOFs: ARPACK's side of the
    dense limit). Before, "auto" and "sparse" returned a 0-Hz mode and 4.599, 13.10 Hz (ζ up to
    0.17) for the analytic 4.604, 12.69 Hz."""
    rotor = assemble(beam(0.0005, 40))
    assert modal.rigid_body_count(rotor) == 4  # translation and tilt in each plane
    modes = modal.natural_frequencies(rotor, 0.0, 8, method=method)
    hz = np.array([m.hz for m in modes])
    np.testing.assert_allclose(hz[0::2], hz[1::2], rtol=1e-9)  # the doubled pairs at rest
    # measured 2.4e-6 (rotary inertia and h⁴ discretisation), no rigid mode among them
    np.testing.assert_allclose(hz[0::2], euler_bernoulli_hz(0.0005, FREE_FREE), rtol=1e-5)
    np.testing.assert_allclose(hz, dense_undamped_hz(rotor, 8), rtol=1e-8)
    assert max(abs(m.damping_ratio) for m in modes) < 1e-12  # undamped: no ζ artefact


@pytest.mark.parametrize("n_el", [16, 40])
def test_pinned_free_beam_pivots_about_its_one_support(n_el):
    """Reference: a uniform beam on one stiff support at an end (1e9 N/m: pinned to ≈ 1e-8),
    free at the other — the "held at one bearing" case: one rigid pivot per plane, then
    tan βL = tanh βL. Before, 40 elements gave 0, 11.76, 18.71 Hz (ζ 0.95) for 15.86, 51.41."""
    rotor = assemble(beam(0.0025, n_el, supports=[Support("pin", 0.0, 1e9)]))
    assert modal._singular(rotor.K) and modal.rigid_body_count(rotor) == 2  # a pivot per plane
    modes = modal.natural_frequencies(rotor, 0.0, 8)
    hz = np.array([m.hz for m in modes])
    # rotary inertia of the r = 2.5 mm beam lowers mode 4 by 1.6e-4 (measured; EB has none)
    np.testing.assert_allclose(hz[0::2], euler_bernoulli_hz(0.0025, PINNED_FREE), rtol=3e-4)
    np.testing.assert_allclose(hz, dense_undamped_hz(rotor, 8), rtol=1e-8)
    assert max(abs(m.damping_ratio) for m in modes) < 1e-12


@pytest.mark.parametrize("damping", ["", "damping: {modal: {zeta: 0.01}}\n"])
def test_user_rotor_on_one_bearing_against_the_dense_first_order_solve(user_rotor, damping):
    """Reference: QZ of the 2n first-order pencil A x = λ B x of the rotor's own matrices (at
    rest and at 300 rad/s). QZ is accurate to ≈ 4e-6 here (ω_max²/ω₁² ≈ 1e10); the modes also
    satisfy their own quadratic problem to a backward error of rounding (the degenerate pairs
    at rest too: before their refinement was kept apart, 7e-10 and 1e-8 with modal ζ)."""
    model = load_model(user_rotor(damping))
    rotor = assemble(model)
    system = modal.modal_system(rotor)
    assert modal._singular(system.K) and modal.rigid_body_count(system) == 2
    for speed in (0.0, 300.0):
        M, D, K = (sp.csc_matrix(A).toarray() for A in
                   (system.M, system.damping(speed), system.stiffness(speed)))  # fmt: skip
        n = M.shape[0]
        A = np.block([[np.zeros((n, n)), np.eye(n)], [-K, -D]])
        B = np.block([[np.eye(n), np.zeros((n, n))], [np.zeros((n, n)), M]])
        ref = la.eigvals(A, B)
        ref = ref[np.isfinite(ref) & (ref.imag > 1.0)]  # the oscillating modes above 0.16 Hz
        ref = ref[np.argsort(ref.imag)]
        modes = modal.natural_frequencies(rotor, speed, 12, system=system)
        lam = np.array([m.eigenvalue for m in modes])
        nearest = np.array([ref[np.argmin(abs(ref - x))] for x in lam])
        np.testing.assert_allclose(lam, nearest, rtol=2e-5)
        assert len(set(nearest)) == len(lam) - (6 if speed == 0.0 else 0)  # pairs at rest
        assert np.all(backward_errors(system, speed, modes) < 1e-13)  # measured ≤ 4.5e-15
        # passive rotor: no ζ < 0 artefact (before: −0.84 at rest), not even at rounding level
        # on the nearly undamped nutation at 300 rad/s (brgA's damper sits at its pivot: ζ is
        # ≈ 1e-10, ±4e-10 before the structure-preserving projection of eigen.refine_modes)
        assert min(m.damping_ratio for m in modes) >= 0
        if speed == 0.0 and not damping:  # the user's beam model: pivot, 75.13, 298.3 Hz
            np.testing.assert_allclose([m.hz for m in modes[:4]], [75.134] * 2 + [298.348] * 2,
                                       rtol=2e-5)  # fmt: skip
            assert {m.whirl for m in modes[:2]} == {"forward", "backward"}


def test_nutation_of_the_pivoting_rotor_is_the_rigid_body_closed_form(user_rotor):
    """Reference: a rigid body spinning on a pivot has, besides its λ = 0 precession, the
    nutation ω = Ω J_p / J_t (J_t about the pivot, brgA). The rotor's shaft bends little at
    that frequency (≤ 4 Hz against 75 Hz): within 1e-3."""
    model = load_model(user_rotor())
    rotor = assemble(model)
    rho, r, L, xa = 7850.0, 0.03, 1.2, 0.10
    A, I = np.pi * r**2, np.pi * r**4 / 4
    J_t = rho * A * ((L - xa) ** 3 + xa**3) / 3 + rho * I * L
    J_t += 25.0 * (0.50 - xa) ** 2 + 0.2025 + 12.0 * (1.15 - xa) ** 2 + 0.0588
    J_p = rho * 2 * I * L + 0.405 + 0.1176
    for speed in (100.0, 400.0):
        modes = modal.natural_frequencies(rotor, speed, 4)
        assert modes[0].whirl == "forward"
        assert modes[0].eigenvalue.imag == pytest.approx(speed * J_p / J_t, rel=1e-3)
        assert modes[1].hz > 70.0  # then the flexible modes; the precession (λ = 0) left out


def test_user_rotor_modal_command_prints_the_flexible_modes(user_rotor, capsys):
    """The reported repro: ``rotordesign modal`` exited 1 with a traceback (empty argmax in the
    critical-speed search, seeded by the rigid roots at Ω ≈ 0)."""
    assert main(["modal", str(user_rotor())]) == 0
    out = capsys.readouterr().out
    rows = [line.split() for line in out.splitlines() if line.strip()[:1].isdigit()]
    table = [r for r in rows if len(r) == 6]
    assert [r[1] for r in table[:4]] == ["75.134", "75.134", "298.348", "298.348"]
    assert all(float(r[4]) >= 0 for r in table)  # no negative-damping artefact
    assert "not found" not in out
    assert "rigid body: 2 motions" in out  # the pivot in each plane, said instead of listed
    crit = table[-1]  # the one forward critical speed below 10000 rpm
    assert crit[3] == "forward" and float(crit[2]) == pytest.approx(4640.7, abs=0.1)
    # with the modal ζ = 0.01 of the report (before: 37.98 Hz, ζ = −0.0043, five rows lost)
    assert main(["modal", str(user_rotor("damping: {modal: {zeta: 0.01}}\n"))]) == 0
    out = capsys.readouterr().out
    table = [line.split() for line in out.splitlines() if line.strip()[:1].isdigit()]
    assert [r[1] for r in table[:2]] == ["75.130", "75.130"] and "not found" not in out
    assert all(0.0099 < float(r[4]) < 0.02 for r in table if len(r) == 6)


def test_no_critical_speed_at_the_rigid_body_roots(user_rotor):
    """A 0-Hz rigid mode is not a critical speed. Reference: each damped critical speed is where
    the forward branch meets the 1× line, so the modes computed at that speed contain one at
    exactly that frequency; the undamped one is a root of det(K − Ω²(M − iG)) (dense QZ)."""
    model = load_model(user_rotor())
    rotor = assemble(model)
    system = modal.modal_system(rotor)
    crit = modal.critical_speeds(rotor, (0.0, 10000.0), n=3, system=system)
    assert len(crit) == 1 and crit[0].whirl == "forward"
    speed = crit[0].rpm * TWO_PI / 60
    at = modal.natural_frequencies(rotor, speed, 6, system=system)
    assert min(abs(m.hz - crit[0].hz) for m in at) <= 1e-8 * crit[0].hz
    (undamped,) = modal.critical_speeds(rotor, (0.0, 10000.0), n=3, damped=False, system=system)
    K, M, G = (A.toarray() for A in (system.K, system.M, system.G))
    w2 = la.eigvals(K, M - 1j * G)
    w = np.sqrt(w2[np.isfinite(w2) & (w2.real > 1.0)].real)
    assert np.min(abs(w - undamped.rpm * TWO_PI / 60)) <= 1e-8 * w.min()
    assert undamped.rpm == pytest.approx(crit[0].rpm, rel=1e-4)  # lightly damped (c_b only)


def test_campbell_of_the_pivoting_rotor(user_rotor):
    """The Campbell study of the report failed with the same ValueError. Its branches at rest are
    the modes at rest, none at 0 Hz; the nutation branch emerges from 0 Hz along Ω J_p / J_t."""
    model = load_model(user_rotor())
    rotor = assemble(model)
    speeds = np.linspace(0.0, 8000.0, 21) * TWO_PI / 60
    camp = modal.campbell(rotor, speeds, n_modes=8)
    rest = modal.natural_frequencies(rotor, 0.0, 8)
    np.testing.assert_allclose(camp.hz[0, :8], [m.hz for m in rest], rtol=1e-10)  # 12 solved
    assert np.nanmin(camp.hz) > 0.1 and np.nanmin(camp.damping_ratio) >= 0  # as above
    nut = [b for b in range(camp.hz.shape[1]) if np.isnan(camp.hz[0, b])]
    assert len(nut) == 1 and camp.branch_whirl[nut[0]] == "forward"
    slope = camp.hz[1:, nut[0]] * TWO_PI / speeds[1:]
    # nearly a line through the origin: ω/Ω = 0.019545 at 400 rpm falls by 2.7e-3 to 8000 rpm
    # (measured; the shaft's bending as the nutation frequency rises to 2.6 Hz)
    assert np.ptp(slope) < 5e-3 * slope.mean()


def test_held_rotors_keep_the_unshifted_path():
    """The paper and compressor rotors are held: K's smallest LU pivot is ≈ 1e-5 of the largest,
    far above n ε (a rotor on 1 N/m at one bearing: 5e-12, still held; k_b = 0: 4e-18)."""
    from pathlib import Path

    studies = Path(__file__).parent.parent / "studies"
    for name in ("paper_rotor.yaml", "compressor_example.yaml"):
        rotor = assemble(load_model(studies / name))
        assert not modal._singular(modal.modal_system(rotor).stiffness(0.0))
        assert modal.rigid_body_count(rotor) == 0


def test_an_indefinite_stiffness_is_not_given_to_arpacks_generalised_mode():
    """A bearing table extrapolated below its first speed gave K(0) an indefinite part, and the
    synchronous seeds' ARPACK (mode 2, K as its inner product) never ended: a new user's
    `modal` hung. Reference: the inertia of small matrices by numpy's eigvalsh; then the seeds
    come from the dense general solver."""
    import scipy.sparse as sp_

    rng = np.random.default_rng(1)
    A = rng.standard_normal((80, 80))
    pd = sp_.csc_matrix(A @ A.T + 80 * np.eye(80))
    indefinite = sp_.csc_matrix(A @ A.T - 5 * np.eye(80))
    assert (
        np.linalg.eigvalsh(indefinite.toarray()).min() < 0 < np.linalg.eigvalsh(pd.toarray()).min()
    )
    assert modal._positive_definite(pd) and not modal._positive_definite(indefinite)
    M, G = sp_.identity(80, format="csc"), sp_.csc_matrix((80, 80))
    assert modal._synchronous_sparse(M, G, indefinite, 1e3) is None  # no ARPACK: returns at once
    speeds, _ = modal._synchronous(M, G, indefinite, 1e3)  # the dense general solver
    w2 = np.linalg.eigvalsh(indefinite.toarray())
    np.testing.assert_allclose(speeds, np.sqrt(np.sort(w2[(w2 > 0) & (w2 <= 1e6)])), rtol=1e-9)
