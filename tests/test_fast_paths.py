"""The fast paths of issue 15 against the slower reference paths they replace (no timing).

Each test names its reference: the symbolic AFT expression (CasADi AD of the unrolled AFT),
LAPACK's dense eigensolvers, a fresh ARPACK solve per Campbell speed, numpy's determinant.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
import scipy.linalg as la
import scipy.sparse as sp

from rotordesign import stability as st
from rotordesign.analyses import modal, tracking
from rotordesign.continuation.arclength import Scaled, orientation
from rotordesign.hb.residual import HarmonicBalance
from rotordesign.model.assembly import assemble, rotor_system
from rotordesign.model.yaml_io import load_model
from rotordesign.system import Excitation, ForceLaw, NonlinearElement, SecondOrderSystem

SFD = {"mu": 0.02976, "R": 0.025, "L": 0.005, "C": 5.45e-5}
RPM = 30 / np.pi


@pytest.fixture(scope="module")
def paper():
    model = load_model("studies/paper_rotor.yaml", {"supports.support1.sfd": SFD,
                                                    "supports.support2.k_bnl": 1e14})  # fmt: skip
    rotor = assemble(model)
    return rotor, rotor_system(model, rotor)


def test_sampled_aft_equals_the_symbolic_aft(paper):
    """Reference: CasADi AD of the unrolled symbolic AFT (hb.aft_expression), SFD + cubic, H = 3."""
    _, system = paper
    hb = HarmonicBalance(system, 3)
    n = hb.n_unknowns
    X, w, P = ca.SX.sym("X", n), ca.SX.sym("w"), ca.SX.sym("P", hb.params.size)
    F = hb.aft_expression(X, w, P)
    ref = ca.Function("ref", [X, w, P], [F, ca.jacobian(F, X), ca.jacobian(F, w),
                                         ca.jacobian(F, P)])  # fmt: skip
    x = np.random.default_rng(0).normal(size=n) * 1e-5
    Fr, Jr, Jwr, Jpr = (np.asarray(a) for a in ref(x, 400.0, hb.params))
    F1, J1, Jw1 = hb.nonlinear_coefficients(x, 400.0)
    Jp1 = hb._aft.param_jacobian(x, 400.0, hb.params)
    for a, b in ((Fr.ravel(), F1), (Jr, J1), (Jwr.ravel(), Jw1), (Jpr, Jp1)):
        assert np.max(np.abs(a - b)) <= 1e-12 * np.max(np.abs(a))
    assert np.allclose(
        hb.nonlinear_forces(x, 400.0), Fr.ravel(), rtol=0, atol=1e-12 * abs(Fr).max()
    )


def test_batched_dense_receptances_equal_the_per_harmonic_solves():
    """Reference: LinearStructure.harmonic, one dense solve per harmonic (2-DOF system, H = 5)."""
    u, v, p = ca.SX.sym("u", 1), ca.SX.sym("v", 1), ca.SX.sym("p", 1)
    law = ForceLaw("cubic1", ca.Function("f", [u, v, p], [-p * u**3]), ("k3",))
    K = np.array([[2.0, -1.0], [-1.0, 1.5]])
    G = np.array([[0, 0.1], [-0.1, 0]])
    exc = Excitation(np.array([0.1, 0.0]), np.array([0.0, 0.05]), power=2)
    cubic = NonlinearElement("c", law, [0.3], np.array([[1.0], [0.0]]))
    system = SecondOrderSystem(np.diag([1.0, 0.7]), 0.03 * K, G, K, exc, (cubic,))
    hb = HarmonicBalance(system, 5)
    Hh, Uh, dHh, dUh = hb._lin.harmonics(5, 1.3, hb.B, True)
    for h in range(1, 6):
        ref = hb._lin.harmonic(h, 1.3, hb.B, True)
        for got, want in zip((Hh[h - 1], Uh[h - 1], dHh[h - 1], dUh[h - 1]), ref, strict=True):
            assert np.allclose(got, want, rtol=1e-13, atol=1e-15)


def test_sparse_reduced_system_spans_the_dense_modes(paper, monkeypatch):
    """Reference: the dense eigh of the reduction (DENSE_MODES raised above the model size)."""
    _, system = paper
    monkeypatch.setattr(st, "DENSE_MODES", 0)  # ARPACK on the 88-DOF half plane
    sparse = st.reduced_system(system, 5000 / RPM, 1)
    monkeypatch.setattr(st, "DENSE_MODES", 10**6)
    dense = st.reduced_system(system, 5000 / RPM, 1)

    def freqs(s):
        return np.sqrt(la.eigh(sp.csc_matrix(s.K).toarray(), sp.csc_matrix(s.M).toarray(),
                               eigvals_only=True))  # fmt: skip

    assert sparse.n_dof == dense.n_dof
    assert np.allclose(freqs(sparse), freqs(dense), rtol=1e-9)


def test_orientation_is_the_sign_of_the_determinant():
    """Reference: numpy's det of the bordered matrix [J; tᵀ]."""
    rng = np.random.default_rng(3)
    for n in range(1, 9):
        for _ in range(50):
            J, t = rng.normal(size=(n, n + 1)), rng.normal(size=n + 1)
            assert orientation(J, t) == np.sign(np.linalg.det(np.vstack([J, t])))


def test_oriented_tangent_gives_the_tangent_and_the_sign_of_its_determinant():
    """Reference: numpy's null space (SVD) of J for the tangent and numpy's det of [J; tᵀ]
    for the sign that continuation reads off the tangent solve's LU."""
    rng = np.random.default_rng(5)
    S = Scaled(None, 1.0, 1.0, 1.0)
    for n in range(1, 9):
        for _ in range(50):
            J, p = rng.normal(size=(n, n + 1)), rng.normal(size=n + 1)
            t, sign = S.oriented_tangent(J, p)
            null = np.linalg.svd(J)[2][-1]
            assert np.allclose(t, null * np.sign(null @ p), atol=1e-9) and t @ p > 0
            assert sign == np.sign(np.linalg.det(np.vstack([J, t])))


def test_tracked_campbell_equals_a_fresh_solve_per_speed(paper, monkeypatch):
    """Reference: a fresh ARPACK solve and mode-shape assignment at every speed; and the dense
    solver at the last speed. Isotropic paper rotor: tracked one bending plane at a time."""
    rotor, _ = paper
    speeds = np.linspace(0, 6000, 12) / RPM
    tracked = modal.campbell(rotor, speeds, 8)
    monkeypatch.setattr(tracking.Tracker, "step", lambda *a: None)
    fresh = modal.campbell(rotor, speeds, 8)
    assert np.allclose(tracked.hz, fresh.hz, rtol=1e-9)
    assert np.allclose(tracked.damping_ratio, fresh.damping_ratio, rtol=0, atol=1e-9)
    assert (tracked.whirl == fresh.whirl).all() and tracked.branch_whirl == fresh.branch_whirl
    dense = modal.natural_frequencies(rotor, speeds[-1], 12, method="dense")
    for hz in tracked.hz[-1]:
        assert min(abs(m.hz - hz) for m in dense) <= 1e-9 * hz


def test_sparse_modes_at_rest_equal_the_dense_modes(paper):
    """Reference: the dense solver at Ω = 0 (every frequency of the isotropic rotor twice)."""
    rotor, _ = paper
    sparse = modal.natural_frequencies(rotor, 0.0, 12)
    dense = modal.natural_frequencies(rotor, 0.0, 12, method="dense")
    assert np.allclose([m.hz for m in sparse], [m.hz for m in dense], rtol=1e-9)
    assert [m.whirl for m in sparse] == [m.whirl for m in dense]


def test_sparse_synchronous_roots_equal_the_dense_ones(paper):
    """Reference: LAPACK's dense Hermitian solve of K φ = Ω² (M − iG) φ."""
    rotor, _ = paper
    system = modal.modal_system(rotor)
    M, G, K = (sp.csc_matrix(A) for A in (system.M, system.G, system.K))
    speeds, _ = modal._synchronous_sparse(M, G, K, 1100.0)
    mu = la.eigh((M - 1j * G).toarray(), K.toarray(), eigvals_only=True,
                 subset_by_value=(1 / 1100.0**2, np.inf))  # fmt: skip
    assert np.allclose(speeds, np.sort(1 / np.sqrt(mu)), rtol=1e-9)
