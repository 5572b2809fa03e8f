"""The banded receptance path of rotordesign.hb.receptance against dense numpy references.

Reference everywhere: the dense dynamic stiffness D_h = K − (hΩ)² M + i hΩ (C + Ω G), solved
with ``np.linalg.solve`` plus two steps of iterative refinement with the residual in long double
(the paper rotor's D_h has condition numbers up to ~2e7, so a plain dense solve is itself only
good to ~1e-10; refined, it is the better reference): H_h = Bᵀ D_h⁻¹ B, U_h = Bᵀ D_h⁻¹ F_h
(F_1 = Ω^p (f_cos − i f_sin), F_h = 0 for h ≥ 2), their Ω-derivatives by the closed form
−Bᵀ D⁻¹ D' D⁻¹ [B F] (+ (p/Ω) U for h = 1; D' = −2h²Ω M + i h (C + 2Ω G)) and, separately, by
a fourth-order central finite difference in Ω.
"""

from pathlib import Path

import numpy as np
import pytest
import scipy.sparse as sp

from rotordesign.hb.receptance import LinearStructure
from rotordesign.model.assembly import assemble, rotor_system
from rotordesign.model.yaml_io import load_model
from rotordesign.system import Excitation, SecondOrderSystem
from rotordesign.units import RPM

MODEL = Path(__file__).resolve().parents[1] / "studies" / "paper_rotor.yaml"
SFD = {"mu": 0.02976, "R": 0.025, "L": 0.005, "C": 5.45e-5}  # as benchmarks/bench_hb.py


@pytest.fixture(scope="module")
def paper():
    model = load_model(str(MODEL), {"supports.support1.sfd": SFD})
    system = rotor_system(model, assemble(model))
    return system, np.asarray(system.placement, dtype=float)


def dense(system):
    return [np.asarray(sp.csr_matrix(getattr(system, m)).toarray()) for m in "KMCG"]


def solve_refined(D, R):
    """np.linalg.solve(D, R) refined twice, the residual R − D X in long double."""
    X, DL = np.linalg.solve(D, R), D.astype(np.clongdouble)
    for _ in range(2):
        X = X + np.linalg.solve(D, (R - DL @ X).astype(complex))
    return X


def reference(system, h, w, B):
    """H_h, U_h and their closed-form Ω-derivatives from refined dense numpy solves."""
    K, M, C, G = dense(system)
    exc = system.excitation
    D = K - (h * w) ** 2 * M + 1j * h * w * (C + w * G)
    dD = -2 * h * h * w * M + 1j * h * (C + 2 * w * G)
    F = w**exc.power * (exc.f_cos - 1j * exc.f_sin) if h == 1 else np.zeros(len(K))
    Y = solve_refined(D, np.column_stack([B, F]).astype(complex))
    Z = solve_refined(D, dD @ Y)
    k = B.shape[1]
    H, U = B.T @ Y[:, :k], B.T @ Y[:, k]
    dU = (exc.power / w if h == 1 else 0.0) * U - B.T @ Z[:, k]
    return H, U, -B.T @ Z[:, :k], dU


def central_difference(system, h, w, B, step):
    """∂(H, U)/∂Ω of the dense reference by the fourth-order central difference
    [8 (f(Ω + δ) − f(Ω − δ)) − (f(Ω + 2δ) − f(Ω − 2δ))] / 12δ (the second-order one is only good
    to ~2e-6 near the random systems' resonances at any δ: truncation vs round-off)."""
    f = {m: reference(system, h, w + m * step, B)[:2] for m in (-2, -1, 1, 2)}
    return [(8 * (f[1][q] - f[-1][q]) - (f[2][q] - f[-2][q])) / (12 * step) for q in (0, 1)]


def relative(a, b):
    return np.abs(a - b).max() / max(np.abs(b).max(), 1e-300)


def assert_matches_reference(system, lin, h, w, B, rtol=1e-10):
    got = lin.harmonic(h, w, B, True)
    ref = reference(system, h, w, B)
    for name, a, b in zip(("H", "U", "dH/dΩ", "dU/dΩ"), got, ref, strict=True):
        if h > 1 and name.startswith(("U", "dU")):
            assert np.all(a == 0), name  # no load at h ≥ 2
        else:
            assert relative(a, b) < rtol, (name, h, w, relative(a, b))
    fd = central_difference(system, h, w, B, 1e-4 * w)
    assert relative(got[2], fd[0]) < 1e-6, (h, w, relative(got[2], fd[0]))
    if h == 1:
        assert relative(got[3], fd[1]) < 1e-6, (h, w, relative(got[3], fd[1]))
    H, U, none1, none2 = lin.harmonic(h, w, B, False)
    assert none1 is None and none2 is None
    np.testing.assert_array_equal(H, got[0])
    np.testing.assert_array_equal(U, got[1])


@pytest.mark.parametrize("h", [1, 2, 3])
def test_paper_rotor_receptances_equal_dense_solve(paper, h):
    """Paper rotor (176 DOFs, half-bandwidth 7, SFD at support 1): H_h, U_h and their
    Ω-derivatives from the banded path equal the dense reference of the module docstring to
    5e-10 (closed form) and 1e-6 (central difference, δ = 1e-4 Ω), from 1000 to 6000 rpm. 5e-10,
    not 1e-10: cond(D_h) reaches 1.8e7 here (2000 rpm, h = 1), so a double-precision LU is only
    good to ~eps·cond; measured ≤ 9e-11 (the scipy.sparse path before it: ≤ 5e-11 on H)."""
    system, B = paper
    lin = LinearStructure(system)
    assert lin.band == 7
    for rpm in (1000.0, 2000.0, 3100.0, 4000.0, 6000.0):
        assert_matches_reference(system, lin, h, rpm / RPM, B, rtol=5e-10)


def random_banded(n=96, band=5, planes=False, seed=0):
    """A random banded K, M, C, G (n DOFs, half-bandwidth ``band``). ``planes``: two decoupled
    "bending planes" (even and odd DOFs) coupled only by a skew G, as an isotropic rotor;
    otherwise C is unsymmetric (cross-coupled bearing) and G couples everything."""
    rng = np.random.default_rng(seed)
    i, j = np.indices((n, n))
    inband = np.abs(i - j) <= band
    same = inband & ((i - j) % 2 == 0) if planes else inband

    def sym(scale, shift):
        A = np.where(same, rng.standard_normal((n, n)), 0.0)
        return scale * (A + A.T + shift * np.eye(n))

    K, M = sym(1e5, 4 * band + 4), sym(1.0, 4 * band + 4)
    C = sym(50.0, 4 * band + 4) if planes else 50.0 * np.where(inband, rng.random((n, n)), 0.0)
    Gm = np.where(inband & ((i - j) % 2 == 1) if planes else inband, rng.random((n, n)), 0.0)
    G = 0.1 * (Gm - Gm.T)
    exc = Excitation(rng.standard_normal(n) * 1e-4, rng.standard_normal(n) * 1e-4, power=2)
    return SecondOrderSystem(sp.csc_matrix(M), sp.csc_matrix(C), sp.csc_matrix(G),
                             sp.csc_matrix(K), exc)  # fmt: skip


def placement(n, cols):
    B = np.zeros((n, len(cols)))
    for c, entries in enumerate(cols):
        for row, value in entries:
            B[row, c] = value
    return B


@pytest.mark.parametrize("planes", [False, True])
@pytest.mark.parametrize("h", [1, 2, 3])
def test_random_banded_receptances_equal_dense_solve(planes, h):
    """Random banded system (96 DOFs, half-bandwidth 5): H_h, U_h and Ω-derivatives equal the
    dense reference of the module docstring (1e-10 closed form, 1e-6 central difference) at four
    speeds; with and without the two-plane structure of an isotropic rotor, placements within one
    plane per column and mixing the planes."""
    system = random_banded(planes=planes)
    lin = LinearStructure(system)
    assert lin.band == 5
    within = placement(96, [[(2, 1.0)], [(5, 0.6), (7, 0.4)]])  # even DOF; odd DOFs
    mixed = placement(96, [[(2, 1.0), (3, 0.5)], [(5, 0.6), (6, 0.4)]])
    for B in (within, mixed):
        for w in (30.0, 170.0, 310.0, 900.0):
            assert_matches_reference(system, lin, h, w, B)


def test_last_factorisation_is_reused_by_recovery():
    """``solver_h`` returns the factorisation ``harmonic`` made at the same (h, Ω) (the cache
    recover() and design_derivative() rely on), and it solves D_h x = F like np.linalg.solve;
    a new Ω refactorises. Also the static term h = 0 against the dense K solve."""
    system = random_banded(planes=True)
    lin = LinearStructure(system)
    B = placement(96, [[(2, 1.0)], [(5, 0.6), (7, 0.4)]])
    K, M, C, G = dense(system)
    w = 170.0
    lin.harmonic(2, w, B, True)
    solve = lin.solver_h(2, w)
    assert lin.solver_h(2, w) is solve
    rhs = np.arange(96.0) + 1j
    D = K - (2 * w) ** 2 * M + 2j * w * (C + w * G)
    assert relative(solve(rhs), np.linalg.solve(D, rhs)) < 1e-12
    assert lin.solver_h(2, w + 1.0) is not solve
    H0, U0, dH0, dU0 = lin.harmonic(0, 0.0, B, True)
    assert relative(H0, B.T @ np.linalg.solve(K, B)) < 1e-12
    assert np.all(U0 == 0) and np.all(dH0 == 0) and np.all(dU0 == 0)


def test_singular_dynamic_stiffness_names_the_harmonic_and_speed():
    """An undamped banded chain (80 DOFs) with one decoupled DOF k = 4, m = 1: D_h is exactly
    singular at hΩ = 2 (here h = 2, Ω = 1 rad/s); the error names the harmonic and the rpm."""
    n = 80
    K = sp.diags([-1.0, 3.0, -1.0], [-1, 0, 1], shape=(n, n)).tolil()
    K[n - 2, n - 1] = K[n - 1, n - 2] = 0.0
    K[n - 1, n - 1] = 4.0
    zero = sp.csc_matrix((n, n))
    system = SecondOrderSystem(sp.identity(n, format="csc"), zero, zero, sp.csc_matrix(K),
                               Excitation(np.zeros(n), np.zeros(n)))  # fmt: skip
    lin = LinearStructure(system)
    assert lin.band == 1
    B = placement(n, [[(0, 1.0)]])
    lin.harmonic(1, 1.0, B, True)  # h = 1 at Ω = 1: 4 − 1 ≠ 0
    with pytest.raises(np.linalg.LinAlgError, match=r"harmonic h = 2: at 9\.5493 rpm"):
        lin.harmonic(2, 1.0, B, True)


@pytest.mark.parametrize("H", [1, 3])
def test_recorded_transfers_reproduce_the_solved_recovery(paper, H):
    """Reference: HarmonicBalance.response with nothing recorded (one solve of D_h per harmonic
    and point). Recording Pᵀ D_h⁻¹ [B F] during continuation and recovering from it by products
    (``responses``, what frc does) gives the same phasors to 1e-10 at every branch point."""
    from rotordesign.continuation import trace
    from rotordesign.hb import HarmonicBalance

    system, _ = paper
    hb = HarmonicBalance(system, H)
    P = np.zeros((system.n_dof, 4))
    P[[0, 1, 40, 41], [0, 1, 2, 3]] = 1.0  # two nodes, two directions each
    hb.record_outputs(P)
    branch = trace(hb, hb.solve(250.0), (250.0, 400.0), x_scale=2e-5)
    fast = hb.responses(branch.x, branch.lam, P)
    hb.record_outputs(None)
    ref = np.stack([hb.response(x, w, P) for x, w in zip(branch.x, branch.lam, strict=True)])
    assert len(branch.lam) > 10 and np.abs(fast - ref).max() < 1e-10 * np.abs(ref).max()
