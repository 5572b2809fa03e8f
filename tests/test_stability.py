"""Floquet multipliers: exact discrete values for linear systems, sparse = dense path, labelling."""

from pathlib import Path

import casadi as ca
import numpy as np
import pytest

import rotordesign.stability as stab
from rotordesign.bifurcations import PERIOD_DOUBLING
from rotordesign.forces import cubic_support_law
from rotordesign.hb import HarmonicBalance
from rotordesign.stability import count_branch, floquet_multipliers, is_stable, label_branch
from rotordesign.system import Excitation, ForceLaw, NonlinearElement, SecondOrderSystem

DATA = Path(__file__).parent / "data"


def _oscillator(m=2.0, c=0.3, k=50.0, nonlinear=()):
    return SecondOrderSystem(
        np.eye(1) * m, np.eye(1) * c, np.zeros((1, 1)), np.eye(1) * k,
        Excitation(np.array([1.0]), np.array([0.0]), power=0), nonlinear,
    )  # fmt: skip


def test_linear_oscillator_multipliers():
    """LTI: μ = e^{λT} with λ the roots of m s² + c s + k (analytic). The exponential rule is
    exact (1e-12); the trapezoidal one is ((1 + hλ/2)/(1 − hλ/2))^N exactly (1e-10)."""
    m, c, k, speed, N = 2.0, 0.3, 50.0, 3.0, 128
    hb = HarmonicBalance(_oscillator(m, c, k), 1)
    lam, T = np.roots([m, c, k]), 2 * np.pi / speed
    mu = np.sort_complex(floquet_multipliers(hb, np.zeros(0), speed, 16, False, "exponential"))
    assert np.max(np.abs(mu - np.sort_complex(np.exp(lam * T)))) < 1e-12
    mu = np.sort_complex(floquet_multipliers(hb, np.zeros(0), speed, N, False, "trapezoid"))
    h = T / N
    cayley = np.sort_complex(((1 + h * lam / 2) / (1 - h * lam / 2)) ** N)
    assert np.max(np.abs(mu - cayley)) < 1e-10
    assert is_stable(mu)


def test_negative_damping_is_unstable():
    hb = HarmonicBalance(_oscillator(c=-0.1), 1)
    assert not is_stable(floquet_multipliers(hb, np.zeros(0), 3.0))


def _chain(n):
    """A fixed–free spring–mass chain with a gyroscopic-like skew coupling and a cubic spring."""
    K = (
        np.diag(np.full(n, 2e4))
        - np.diag(np.full(n - 1, 1e4), 1)
        - np.diag(np.full(n - 1, 1e4), -1)
    )
    K[-1, -1] = 1e4
    M = np.eye(n)
    G = np.zeros((n, n))
    G[0::2, 1::2][: n // 2, : n // 2] += 0.0
    for i in range(0, n - 1, 2):
        G[i, i + 1], G[i + 1, i] = 0.01, -0.01
    B = np.zeros((n, 2))
    B[n - 2, 0] = B[n - 1, 1] = 1.0
    f = np.zeros(n)
    f[n - 1] = 1.0
    law = cubic_support_law()
    el = NonlinearElement("cubic", law, [1e12], B)
    return SecondOrderSystem(M, 0.02 * K / 1e4 + 0.1 * M, G, K, Excitation(f, 0 * f, 0), (el,))


def test_sparse_woodbury_path_equals_dense_path(monkeypatch):
    """The rank-k Woodbury stepping for large models gives the same multipliers as dense solves."""
    system = _chain(62)
    hb = HarmonicBalance(system, 3)
    speed = 20.0
    x = hb.solve(speed)
    assert np.abs(x).max() > 1e-6  # the cubic term matters at this load
    mu_sparse = np.sort_complex(floquet_multipliers(hb, x, speed, 32, False, "trapezoid"))
    monkeypatch.setattr(stab, "DENSE_LIMIT", 1000)
    mu_dense = np.sort_complex(floquet_multipliers(hb, x, speed, 32, False, "trapezoid"))
    assert np.max(np.abs(mu_sparse - mu_dense)) < 1e-9


def test_label_branch_segments_bisects_to_a_switch():
    """A stability change inside a fold-free stretch (e.g. Neimark–Sacker) is found exactly."""
    truth = np.array([i < 37 or i > 80 for i in range(120)])
    calls = []

    def evaluate(i):
        calls.append(i)
        return bool(truth[i])

    folds = [60]
    labels = label_branch(evaluate, 120, folds, mode="segments", per_segment=3)
    expected = truth.copy()
    expected[60] = False
    assert np.array_equal(labels, expected)
    assert len(set(calls)) < 30


def test_segments_find_a_window_between_the_first_samples():
    """A period-doubling window of 6 of 141 points between the first three samples (0, 70, 140),
    as on a new user's rotor: the labels alone agree at the samples, so only sampling at most
    MAX_GAP apart finds it (the earlier sampling labelled the window stable)."""
    truth = np.array([1 if 34 <= i <= 39 else 0 for i in range(141)])
    labels = count_branch(lambda i: int(truth[i]), 141, (), mode="segments")
    assert np.array_equal(labels, truth)


def test_segments_use_the_multipliers_to_skip_or_refine():
    """With the multipliers, a branch whose moduli stay well inside the circle is settled by the
    first three samples, and one whose leading modulus rises to the circle and back between them
    is refined until the window is found (reference: the labels of every point)."""
    n = 141
    calls = []

    def evaluate(i):
        calls.append(i)
        return int(np.sum(np.abs(spectrum(i)) >= 1 + 1e-6))

    spectrum = lambda i: np.array([0.6 + 0.001 * i, 0.3j])  # noqa: E731
    assert np.array_equal(count_branch(evaluate, n, (), "segments", spectrum=spectrum), [0] * n)
    assert sorted(set(calls)) == [0, 70, 140]
    lead = 0.92 + 0.12 * np.exp(-(((np.arange(n) - 36.5) / 4.0) ** 2))  # > 1 at 33..40
    spectrum = lambda i: np.array([-lead[i], 0.5 + 0.2j, 0.5 - 0.2j])  # noqa: E731
    truth = (lead >= 1 + 1e-6).astype(int)
    assert 4 <= truth.sum() <= 10
    assert np.array_equal(count_branch(evaluate, n, (), "segments", spectrum=spectrum), truth)


def test_segments_labels_match_every_point_on_a_period_doubling_rotor():
    """End to end on a new user's rotor with gravity (tests/data/good/pd_window_rotor.yaml):
    the default sampled stability gives exactly the labels of Floquet at every point (the
    independent reference), period-doubling window 5400-6300 rpm included."""
    from rotordesign.hb import HarmonicBalance, frc
    from rotordesign.model.assembly import assemble, rotor_system
    from rotordesign.model.yaml_io import load_model

    model = load_model(DATA / "good/pd_window_rotor.yaml")
    rotor = assemble(model)
    system = rotor_system(model, rotor)
    hb = HarmonicBalance(system, 7)
    locs = {"brgA": rotor.support_placement("brgA")}
    rng = (4500 * np.pi / 30, 9000 * np.pi / 30)
    sampled = frc(system, rng, locs, hb=hb, stability="segments")
    every = frc(system, rng, locs, hb=hb, stability="all")
    assert np.array_equal(sampled.speeds, every.speeds)
    assert np.array_equal(sampled.stable, every.stable)
    rpm = sampled.speeds * 30 / np.pi
    window = rpm[(rpm > 5000) & (rpm < 6600) & ~every.stable]
    assert window.size >= 3 and 5300 < window.min() and window.max() < 6400
    assert PERIOD_DOUBLING in {b.kind for b in sampled.bifurcations}


def test_label_branch_rejects_unknown_mode():
    with pytest.raises(ValueError):
        label_branch(lambda i: True, 3, mode="some")


def test_user_law_velocity_dependent():
    """A user CasADi law with ∂f/∂v ≠ 0 enters the variational damping: f = −c_extra v.

    Reference: the linear oscillator with damping c + c_extra, whose discrete monodromy
    multipliers are ((1 + hλ/2)/(1 − hλ/2))^N with λ the roots of m s² + (c + c_extra) s + k.
    """
    u, v, p = ca.SX.sym("u", 1), ca.SX.sym("v", 1), ca.SX.sym("p", 1)
    law = ForceLaw("damper", ca.Function("d", [u, v, p], [-p * v]), ("c",))
    el = NonlinearElement("d", law, [0.5], np.eye(1))
    hb = HarmonicBalance(_oscillator(c=0.3, nonlinear=(el,)), 1)
    mu = np.sort_complex(floquet_multipliers(hb, hb.solve(3.0), 3.0, 128, False, "trapezoid"))
    lam, h = np.roots([2.0, 0.8, 50.0]), 2 * np.pi / 3.0 / 128
    assert (
        np.max(np.abs(mu - np.sort_complex(((1 + h * lam / 2) / (1 - h * lam / 2)) ** 128))) < 1e-10
    )


@pytest.mark.parametrize("method", ["etd", "exponential"])
def test_richardson_is_fourth_order(method):
    """Time-varying case (Duffing-type cubic oscillator about its HB orbit): the plain rule
    converges as h², the extrapolated one as h⁴ (reference: 1024 extrapolated steps)."""
    u, v, p = ca.SX.sym("u", 1), ca.SX.sym("v", 1), ca.SX.sym("p", 1)
    law = ForceLaw("cubic1", ca.Function("f", [u, v, p], [-p * u**3]), ("k3",))
    el = NonlinearElement("cubic", law, [40.0], np.eye(1))
    hb = HarmonicBalance(_oscillator(nonlinear=(el,)), 5)
    x, w = hb.solve(5.5), 5.5
    ref = np.sort_complex(floquet_multipliers(hb, x, w, 1024, method=method))
    mu = lambda n, r: floquet_multipliers(hb, x, w, n, r, method)  # noqa: E731
    err = lambda n, r: np.abs(np.sort_complex(mu(n, r)) - ref).max()  # noqa: E731
    assert 3.5 < err(16, False) / err(32, False) < 4.5
    assert 12 < err(16, True) / err(32, True) < 20


def test_etd_is_exact_for_constant_coefficients():
    """LTI: μ = e^{λT} (analytic roots of m s² + c s + k); the ETD rule integrates A₀ exactly."""
    m, c, k, speed = 2.0, 0.3, 50.0, 3.0
    hb = HarmonicBalance(_oscillator(m, c, k), 1)
    mu = np.sort_complex(floquet_multipliers(hb, np.zeros(0), speed, 8, False, "etd"))
    lam = np.roots([m, c, k])
    assert np.max(np.abs(mu - np.sort_complex(np.exp(lam * 2 * np.pi / speed)))) < 1e-12


def test_etd_agrees_with_the_exponential_midpoint_rule_on_a_gyroscopic_chain():
    """Two independent rules, both extrapolated, on a time-varying 12-DOF system (cubic spring
    about its HB orbit, skew coupling): both converge as h⁴ and agree to 1e-6 at 512 steps
    (the period spans ~14 cycles of the highest mode)."""
    system = _chain(12)
    hb = HarmonicBalance(system, 3)
    w = 20.0
    x = hb.solve(w)
    a = np.sort_complex(floquet_multipliers(hb, x, w, 512, True, "etd"))
    b = np.sort_complex(floquet_multipliers(hb, x, w, 512, True, "exponential"))
    assert np.abs(x).max() > 1e-5 and np.max(np.abs(a - b)) < 1e-6
