"""The ETD monodromy without multiplying the step maps (stability._etd_products) against the
plain step-by-step rule: one m × m implicit solve per step, the maps multiplied in order."""

import casadi as ca
import numpy as np
import pytest
import scipy.linalg as sl

import rotordesign.stability as stab
from rotordesign.forces import cubic_support_law
from rotordesign.hb import HarmonicBalance
from rotordesign.system import Excitation, ForceLaw, NonlinearElement, SecondOrderSystem


def _rotor_like(n=20):
    """A spring–mass chain, skew (gyroscopic-like) coupling, a cubic spring on the last two
    DOFs and a damper-like law (force ∝ v (1 + u²/u₀²)) on the last one: du and dv both vary."""
    K = (
        np.diag(np.full(n, 2e4))
        - np.diag(np.full(n - 1, 1e4), 1)
        - np.diag(np.full(n - 1, 1e4), -1)
    )
    K[-1, -1] = 1e4
    M = np.diag(np.linspace(1.0, 2.0, n))
    G = np.zeros((n, n))
    for i in range(0, n - 1, 2):
        G[i, i + 1], G[i + 1, i] = 0.01, -0.01
    B = np.zeros((n, 2))
    B[n - 2, 0] = B[n - 1, 1] = 1.0
    u, v, p = ca.SX.sym("u", 1), ca.SX.sym("v", 1), ca.SX.sym("p", 1)
    damper = ForceLaw("damper", ca.Function("f", [u, v, p], [-p * v * (1 + 1e8 * u**2)]), ("c",))
    Bd = np.zeros((n, 1))
    Bd[n - 1, 0] = 1.0
    f = np.zeros(n)
    f[n - 1] = 1.0
    elements = (
        NonlinearElement("cubic", cubic_support_law(), [1e12], B),
        NonlinearElement("damper", damper, [0.5], Bd),
    )
    return SecondOrderSystem(M, 0.02 * K / 1e4 + 0.1 * M, G, K, Excitation(f, 0 * f, 0), elements)


def _duffing():
    u, v, p = ca.SX.sym("u", 1), ca.SX.sym("v", 1), ca.SX.sym("p", 1)
    law = ForceLaw("cubic1", ca.Function("f", [u, v, p], [-p * u**3]), ("k3",))
    return SecondOrderSystem(
        np.eye(1), 0.05 * np.eye(1), np.zeros((1, 1)), np.eye(1),
        Excitation(np.array([0.18]), np.array([0.0]), power=0),
        (NonlinearElement("duffing", law, [0.1], np.eye(1)),),
    )  # fmt: skip


def _plain_steps(system, B, dfdu, dfdv, speed, h, stride=1):
    """The ETD step maps from the formula itself: z₊ = E z + W₁ q + W₂ q₊ with q = Q(t) Rᵀ z,
    solved for z₊ as one dense m × m system per step (no low-rank algebra), on every
    ``stride``-th node; A₀ from the mean over all nodes (as every level shares it)."""
    n, k = system.n_dof, B.shape[1]
    m = 2 * n
    M, K, C = system.M, system.stiffness(speed), system.damping(speed)
    du_bar, dv_bar = dfdu[:-1].mean(axis=0), dfdv[:-1].mean(axis=0)
    dfdu, dfdv = dfdu[::stride], dfdv[::stride]
    Mi = np.linalg.inv(M)
    A0 = np.block([[np.zeros((n, n)), np.eye(n)],
                   [-Mi @ (K - B @ du_bar @ B.T), -Mi @ (C - B @ dv_bar @ B.T)]])  # fmt: skip
    P = np.vstack([np.zeros((n, k)), Mi @ B])
    X = np.zeros((m + 2 * k, m + 2 * k))  # e^X = [[E, φ₁P, φ₂P], …] (h scaled)
    X[:m, :m], X[:m, m : m + k], X[m : m + k, m + k :] = h * A0, h * P, np.eye(k)
    Ex = sl.expm(X)
    E, F1, W2 = Ex[:m, :m], Ex[:m, m : m + k], Ex[:m, m + k :]
    W1 = F1 - W2
    R = np.zeros((2 * k, m))
    R[:k, :n], R[k:, n:] = B.T, B.T
    Q = np.concatenate([dfdu - du_bar, dfdv - dv_bar], axis=2)
    return np.array([
        np.linalg.solve(np.eye(m) - W2 @ Q[j + 1] @ R, E + W1 @ Q[j] @ R)
        for j in range(Q.shape[0] - 1)
    ])  # fmt: skip


def _plain_product(steps):
    phi = np.eye(steps.shape[1])
    for S in steps:
        phi = S @ phi
    return phi


def _orbit(system, H, w):
    hb = HarmonicBalance(system, H)
    return hb, hb.solve(w)


# (LIFT_RATIO, LIFT_STEPS): the triangular system (no step maps multiplied) in chunks of 16 steps
# and of 5 steps (a shorter last one), and the maps' product
PATHS = [(0, 16), (0, 5), (1000, 16)]


@pytest.mark.parametrize("path", PATHS)
@pytest.mark.parametrize("n_steps", [1, 3, 6, 16, 20])
def test_levels_equal_the_plain_step_by_step_product(n_steps, path, monkeypatch):
    """Every level of monodromy_levels (3 levels, also step counts that are no power of 2) is the
    plain product of the per-step implicit maps on that level's nodes, to round-off."""
    monkeypatch.setattr(stab, "LIFT_RATIO", path[0])
    monkeypatch.setattr(stab, "LIFT_STEPS", path[1])
    system = _rotor_like()
    hb, x = _orbit(system, 3, 20.0)
    w, levels = 20.0, 3
    phis = stab.monodromy_levels(hb, x, w, n_steps, levels, "etd")
    n_fine = n_steps * 2 ** (levels - 1)
    tau = 2 * np.pi * np.arange(n_fine + 1) / n_fine
    dfdu, dfdv = stab._linearisation(hb, x, w, tau)
    assert np.ptp(dfdu[:, 0, 0]) > 0.1 * np.abs(dfdu[:, 0, 0]).max()  # strongly time-varying
    assert np.ptp(dfdv[:, 2, 2]) > 0.1 * np.abs(dfdv[:, 2, 2]).max()
    T = stab.period(hb, w)
    for j, phi in enumerate(phis):  # Φ_N, Φ_2N, Φ_4N
        N = n_steps * 2**j
        d = n_fine // N
        ref = _plain_product(_plain_steps(system, hb.B, dfdu, dfdv, w, T / N, d))
        assert np.max(np.abs(phi - ref)) < 1e-12 * np.max(np.abs(ref))


@pytest.mark.parametrize("path", PATHS)
def test_single_level_and_step_maps_equal_the_plain_rule(path, monkeypatch):
    """monodromy(method="etd") and the step maps floquet_mode follows (chain=False) equal the
    plain rule; the multipliers agree to 1e-12."""
    monkeypatch.setattr(stab, "LIFT_RATIO", path[0])
    monkeypatch.setattr(stab, "LIFT_STEPS", path[1])
    system = _rotor_like()
    hb, x = _orbit(system, 3, 20.0)
    w, N = 20.0, 24
    tau = 2 * np.pi * np.arange(N + 1) / N
    dfdu, dfdv = stab._linearisation(hb, x, w, tau)
    h = stab.period(hb, w) / N
    ref_steps = _plain_steps(system, hb.B, dfdu, dfdv, w, h)
    steps = stab._monodromy_etd(system, hb.B, dfdu, dfdv, w, h, chain=False)
    assert np.max(np.abs(steps - ref_steps)) < 1e-12 * np.max(np.abs(ref_steps))
    ref = _plain_product(ref_steps)
    phi = stab.monodromy(hb, x, w, N, "etd")
    assert np.max(np.abs(phi - ref)) < 1e-12 * np.max(np.abs(ref))
    mu, mu_ref = np.linalg.eigvals(phi), np.linalg.eigvals(ref)
    gap = np.abs(mu[:, None] - mu_ref[None, :]).min(axis=1)
    assert gap.max() < 1e-12 * np.abs(mu_ref).max()


@pytest.mark.parametrize("lift_ratio", [8, 0])
def test_point_stability_matches_the_plain_rule_on_duffing(lift_ratio, monkeypatch):
    """Duffing (1 DOF) on its resonant branch at H = 7: point_stability's multipliers equal the
    Richardson estimate from the plain products at the same N (by the maps' product, m = 2k,
    and forced through the triangular system)."""
    monkeypatch.setattr(stab, "LIFT_RATIO", lift_ratio)
    system = _duffing()
    for w in (0.8, 1.2, 1.45):
        hb, x = _orbit(system, 7, w)
        ps = stab.point_stability(hb, x, w)
        N = ps.n_steps
        n_fine = 4 * N
        tau = 2 * np.pi * np.arange(n_fine + 1) / n_fine
        dfdu, dfdv = stab._linearisation(hb, x, w, tau)
        T = stab.period(hb, w)
        phi = [
            _plain_product(_plain_steps(system, hb.B, dfdu, dfdv, w, T * d / n_fine, d))
            for d in (2, 1)
        ]
        ref = np.linalg.eigvals((4 * phi[1] - phi[0]) / 3)
        gap = np.abs(ps.multipliers[:, None] - ref[None, :]).min(axis=1)
        assert gap.max() < 1e-12 * np.abs(ref).max()


def test_linear_system_is_the_exponential_of_the_period():
    """No nonlinear coordinates (k = 0): every level is e^{T A} (the doubled E^N alone)."""
    n = 4
    K = (
        np.diag(np.full(n, 2e3))
        - np.diag(np.full(n - 1, 1e3), 1)
        - np.diag(np.full(n - 1, 1e3), -1)
    )
    system = SecondOrderSystem(
        np.eye(n), 0.01 * K / 1e3, np.zeros((n, n)), K,
        Excitation(np.ones(n), np.zeros(n), power=0), (),
    )  # fmt: skip
    hb = HarmonicBalance(system, 1)
    w = 7.0
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-K, -0.01 * K / 1e3]])
    ref = sl.expm(stab.period(hb, w) * A)
    for n_steps in (5, 8):
        for phi in stab.monodromy_levels(hb, np.zeros(0), w, n_steps, 3, "etd"):
            assert np.max(np.abs(phi - ref)) < 1e-11 * np.max(np.abs(ref))


def test_low_modes_of_dense_halves_equal_the_sparse_ones():
    """reduced_system hands low_modes a plane's dense sub-blocks up to DENSE_MODES DOFs (no
    sparse fancy indexing): the same entries, so bitwise the same modes."""
    import scipy.sparse as sp

    n = 40
    K = sp.diags([np.full(n - 1, -1e4), np.linspace(2e4, 3e4, n), np.full(n - 1, -1e4)], [-1, 0, 1])
    M = sp.diags([np.full(n - 1, 0.1), np.linspace(1.0, 2.0, n), np.full(n - 1, 0.1)], [-1, 0, 1])
    K, M = sp.csc_matrix(K), sp.csc_matrix(M)
    p = np.arange(0, n, 2)
    a = stab.low_modes(K[p][:, p], M[p][:, p], 2e4, 5)
    b = stab.low_modes(K.toarray()[np.ix_(p, p)], M.toarray()[np.ix_(p, p)], 2e4, 5)
    assert a.shape[1] >= 5 and np.array_equal(a, b)
