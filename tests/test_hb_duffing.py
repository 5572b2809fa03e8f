"""HB of the Duffing oscillator m v'' + c v' + k v + k3 v³ = F cos ωt against independent results.

References: the single-harmonic closed form [(k + ¾k3A² − mω²)² + (cω)²]A² = F² (exact for
H = 1), its analytic cusp, a high-accuracy DOP853 time integration, and the Newmark integrator
of rotordesign.integrate (perturbed runs for the stability labels).
"""

import casadi as ca
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from rotordesign.continuation import trace_fold_curve
from rotordesign.hb import HarmonicBalance, frc
from rotordesign.hb.frc import harmonic_convergence, refine_peak
from rotordesign.integrate.newmark import Newmark
from rotordesign.system import Excitation, ForceLaw, NonlinearElement, SecondOrderSystem

m, c, k, k3, F = 1.0, 0.05, 1.0, 0.5, 0.1
b = 0.75 * k3


def duffing(k3_value=k3) -> SecondOrderSystem:
    u, v, p = ca.SX.sym("u", 1), ca.SX.sym("v", 1), ca.SX.sym("p", 1)
    law = ForceLaw("cubic1", ca.Function("f", [u, v, p], [-p * u**3]), ("k3",))
    return SecondOrderSystem(
        M=np.eye(1) * m, C=np.eye(1) * c, G=np.zeros((1, 1)), K=np.eye(1) * k,
        excitation=Excitation(np.array([F]), np.array([0.0]), power=0),
        nonlinear=(NonlinearElement("duffing", law, [k3_value], np.eye(1)),),
    )  # fmt: skip


def closed_form_folds():
    """Fold speeds: the discriminant of the cubic in Z = A² vanishes; Z from ∂G/∂Z = 0."""

    def disc(w):
        a, d = k - m * w * w, c * w
        al, be, ga, de = b * b, 2 * a * b, a * a + d * d, -(F**2)
        return (
            18 * al * be * ga * de
            - 4 * be**3 * de
            + be**2 * ga**2
            - 4 * al * ga**3
            - 27 * (al * de) ** 2
        )

    grid = np.linspace(0.5, 2.0, 3001)
    vals = disc(grid)
    out = []
    for i in np.nonzero(np.sign(vals[:-1]) != np.sign(vals[1:]))[0]:
        w = brentq(disc, grid[i], grid[i + 1], xtol=1e-15)
        a, d = k - m * w * w, c * w
        Zs = np.roots([3 * b * b, 4 * a * b, a * a + d * d]).real
        G = ((a + b * Zs) ** 2 + d * d) * Zs - F**2
        out.append((w, np.sqrt(Zs[np.argmin(np.abs(G))])))
    return sorted(out)


@pytest.fixture(scope="module")
def branch_h1():
    system = duffing()
    hb = HarmonicBalance(system, 1)
    return hb, frc(system, (0.5, 2.0), {"mass": np.eye(1)}, hb=hb, stability="none")


def test_folds_match_closed_form(branch_h1):
    _, r = branch_h1
    ref = closed_form_folds()
    got = sorted((f.speed, f.amplitude) for f in r.folds)
    assert len(got) == len(ref) == 2
    for (w, a), (w_ref, a_ref) in zip(got, ref, strict=True):
        assert abs(w / w_ref - 1) < 1e-6 and abs(a / a_ref - 1) < 1e-6
    kinds = {f.sweep: f.kind for f in r.folds}
    assert kinds == {"up": "jump-down", "down": "jump-up"}  # hardening: the classic pair


def test_peak_matches_closed_form(branch_h1):
    """Peak: ∂G/∂ω = 0 on G = 0 gives k − mω² + bZ = c²/2m with Z = F²/(c⁴/4m² + c²ω²)."""
    hb, r = branch_h1

    def eq(w):
        return k - m * w * w + b * F**2 / (c**4 / (4 * m * m) + c * c * w * w) - c * c / (2 * m)

    w_ref = brentq(eq, 1.0, 2.0, xtol=1e-15)
    a_ref = F / np.sqrt(c**4 / (4 * m * m) + c * c * w_ref**2)
    w, a = refine_peak(hb, r, np.eye(1))
    assert abs(w / w_ref - 1) < 1e-6 and abs(a / a_ref - 1) < 1e-6


def test_cusp_of_fold_curve_in_k3(branch_h1):
    """Continuing a fold in k3 ends at the analytic cusp ω_c = (√3c + √(3c² + 4mk))/2m,
    k3_c = 32√3 (cω_c)³ / (27 F²) (where ∂G/∂Z = ∂²G/∂Z² = 0)."""
    hb, r = branch_h1
    f = r.folds[0]
    curve = trace_fold_curve(
        hb.with_parameter("duffing", "k3"), r.states[f.index], f.speed, (k3, 0.0),
        x_scale=0.5, lam_scale=1.0, p_scale=0.5,
    )  # fmt: skip
    w_c = (np.sqrt(3) * c + np.sqrt(3 * c * c + 4 * m * k)) / (2 * m)
    k3_c = 32 * np.sqrt(3) * (c * w_c) ** 3 / (27 * F**2)
    assert len(curve.folds) == 1 and curve.extra["turn_kinds"] == ["cusp"]
    cusp = curve.folds[0]
    assert abs(cusp.lam / k3_c - 1) < 1e-6 and abs(cusp.x[-1] / w_c - 1) < 1e-6
    # both fold speeds lie on the traced curve: it passes the other fold at k3 = 0.5 again
    assert abs(curve.lam[-1] - k3) < 1e-12 and abs(curve.x[-1, -1] - r.folds[1].speed) < 1e-6


def test_harmonic_convergence_against_time_integration():
    """H = 1, 3, 5, 7 at ω = 1.25 on the resonant branch vs a DOP853 steady state (rtol 1e-12).

    The error falls monotonically and H = 7 is within 1e-6 (the H = 1 error is ~1 %)."""
    w = 1.25
    system = duffing()
    x1 = HarmonicBalance(system, 1).solve(w, np.array([0.0, 1.3, 0.3]))
    res = harmonic_convergence(system, w, np.eye(1), (1, 3, 5, 7), x1)
    x7 = res[-1][2]
    q0, v0 = x7[0] + x7[1::2].sum(), w * sum(h * x7[2 * h] for h in range(1, 8))
    T = 2 * np.pi / w

    def rhs(t, y):
        return [y[1], (F * np.cos(w * t) - c * y[1] - k * y[0] - k3 * y[0] ** 3) / m]

    sol = solve_ivp(rhs, (0, 40 * T), [q0, v0], method="DOP853", rtol=1e-12, atol=1e-14,
                    dense_output=True)  # fmt: skip
    t = np.linspace(39 * T, 40 * T, 20001)
    a_ref = np.abs(sol.sol(t)[0]).max()
    err = [abs(a / a_ref - 1) for _, a, _ in res]
    assert err[0] > 1e-3 and all(e1 > e2 for e1, e2 in zip(err[:-1], err[1:], strict=True))
    assert err[-1] < 1e-6


def _newmark_amplitude(system, w, q0, v0, periods=80, steps=96):
    nm = Newmark()
    state = nm.init(system, w, np.array([q0]), np.array([v0]))
    dt = 2 * np.pi / w / steps
    state, _ = nm.march(state, dt, (periods - 1) * steps)
    _, y = nm.march(state, dt, steps, np.eye(1))
    return np.abs(y).max()


def test_stability_labels_against_newmark():
    """H = 7 FRC with Floquet labels; at ω = 1.25 (three solutions) Newmark runs started 1 %
    off each HB state stay on the stable ones and leave the unstable one for a stable one."""
    system = duffing()
    hb = HarmonicBalance(system, 7)
    r = frc(system, (0.8, 1.6), {"mass": np.eye(1)}, hb=hb, stability="all")
    assert len(r.folds) == 2
    lo, hi = sorted(f.index for f in r.folds)
    assert r.stable[:lo].all() and r.stable[hi + 1 :].all() and not r.stable[lo : hi + 1].any()
    w = 1.25
    sols = []
    for j in range(len(r.speeds) - 1):
        if (r.speeds[j] - w) * (r.speeds[j + 1] - w) <= 0:
            x = hb.solve(w, r.states[j])
            sols.append((x, bool(r.stable[j] and r.stable[j + 1]), r.amplitudes[j, 0]))
    assert len(sols) == 3 and [s for _, s, _ in sols].count(False) == 1
    stable_amps = [max(abs(hb.local_orbit(x)[:, 0])) for x, s, _ in sols if s]
    for x, stable, _ in sols:
        amp = max(abs(hb.local_orbit(x)[:, 0]))
        q0 = 1.01 * (x[0] + x[1::2].sum())
        v0 = w * sum(h * x[2 * h] for h in range(1, 8))
        a_nm = _newmark_amplitude(system, w, q0, v0)
        if stable:
            assert abs(a_nm / amp - 1) < 5e-3
        else:
            assert abs(a_nm / amp - 1) > 0.1
            assert min(abs(a_nm / a - 1) for a in stable_amps) < 5e-2


def test_aft_sampling_check_warns_only_when_the_cubic_aliases():
    """Alias-free sampling of a cubic term with H harmonics needs N ≥ 4H + 1 (theory): at H = 3
    the default N = 32 and N = 13 give a sampling error at round-off and no warning; N = 7 aliases
    the 9th harmonic of u³ onto the retained ones, so doubling N changes the residual and frc
    warns, naming n_time."""
    system = duffing(k3_value=5.0)  # a strong cubic, so the higher harmonics matter
    for n_time, aliased in ((None, False), (13, False), (7, True)):
        res = frc(system, (0.5, 2.0), {"mass": np.eye(1)}, 3, n_time, stability="none")
        assert (res.sampling_error > 1e-4) == aliased, (n_time, res.sampling_error)
        assert bool(res.warnings) == aliased and all("n_time" in w for w in res.warnings)
        if not aliased:
            assert res.sampling_error < 1e-12
