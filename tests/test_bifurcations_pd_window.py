"""Classification on the period-doubled branch of a new user's rotor, and the torus start at its
Neimark–Sacker point (tests/data/good/pd_window_rotor.yaml, gravity, SFD at brgA).

References: the Floquet multipliers at the points of the branch (how many real multipliers lie
near +1, and where the one nearest +1 crosses it), and the Floquet secondary frequency of the
Neimark–Sacker point (the torus born there starts with it).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from rotordesign.bifurcations import BRANCH_POINT, FOLD, NEIMARK_SACKER, PERIOD_DOUBLING
from rotordesign.continuation import Settings
from rotordesign.hb import HarmonicBalance, frc
from rotordesign.hb.subharmonic import switch_at_period_doubling
from rotordesign.stability import floquet_model, point_stability
from rotordesign.units import RPM

DATA = Path(__file__).parent / "data"


@pytest.fixture(scope="module")
def rotor():
    from rotordesign.model.assembly import assemble, rotor_system
    from rotordesign.model.yaml_io import load_model

    model = load_model(DATA / "good/pd_window_rotor.yaml")
    rotor = assemble(model)
    system = rotor_system(model, rotor)
    return system, {"brgA": rotor.placement(rotor.location("brgA"))}


@pytest.fixture(scope="module")
def period_two(rotor):
    """H = 5, 5300–6300 rpm, ε limit 0.97 (the hb analysis's default steps, 25 rpm at most):
    the period-2 branch from the period doubling at 5390 rpm, a closed curve through both
    period doublings (5390.2 and 6245.2 rpm), with four folds on each of its halves."""
    system, locs = rotor
    rng = (5300 / RPM, 6300 / RPM)
    settings = Settings(step=0.01, step_max=0.05, max_dlam=25 / 1000)
    hb = HarmonicBalance(system, 5)
    one = frc(system, rng, locs, 5, None, settings, "segments", 0.97, hb=hb)
    pd = [b for b in one.bifurcations if b.kind == PERIOD_DOUBLING]
    assert [round(b.speed * RPM) for b in pd] == [5390, 6245]
    i = pd[0].index
    hb2, start = switch_at_period_doubling(
        hb, (one.states[i - 1], one.states[i]), (one.speeds[i - 1], one.speeds[i]),
        one.x_scale, rng[1] - rng[0], settings,
    )  # fmt: skip
    two = frc(system, rng, locs, None, None, settings, "segments", 0.97, x_scale=one.x_scale,
              hb=hb2, start=start)  # fmt: skip
    assert two.period == 2 and two.message.startswith("the branch closed on itself")
    return hb2, floquet_model(hb2, rng[1]), one, two


def _near_one(model, x, speed) -> np.ndarray:
    """The real Floquet multipliers within 0.05 of +1 at (x, speed)."""
    mu = point_stability(model, x, speed).multipliers
    return np.sort(mu[(np.abs(mu.imag) < 1e-9) & (np.abs(mu - 1) < 0.05)].real)


def test_a_pitchfork_turn_is_one_branch_point_not_a_fold_and_a_branch_point(period_two):
    """Where the period-2 branch passes through a period doubling of the period-1 branch it
    turns as it meets it, and the continuation stops there twice (t_λ = 0 and det [J; tᵀ] = 0):
    before the fix a fold and a branch point at the same speed (6244.5 and 5390.2 rpm). Floquet
    there has one real multiplier near +1 (1.0003; the next is 0.66): one bifurcation, the
    branch point, within 1 rpm of the period-1 branch's period doubling."""
    _, model, one, two = period_two
    pd = [b.speed for b in one.bifurcations if b.kind == PERIOD_DOUBLING]
    for w in pd:
        here = [b for b in two.bifurcations if abs(b.speed - w) < 2 / RPM]
        assert [b.kind for b in here] == [BRANCH_POINT], [(b.kind, b.speed * RPM) for b in here]
        b = here[0]
        assert len(_near_one(model, b.state, b.speed)) == 1
        assert abs(abs(b.multiplier) - 1) < 1e-3
    speeds = sorted(b.speed for b in two.bifurcations)
    assert all(np.diff(speeds) > 0), "two bifurcations at one speed"


def test_a_floquet_crossing_beside_an_hb_turn_is_that_fold(period_two):
    """On the period-2 branch the HB turns at 6152.115 rpm, where Floquet's real multiplier
    nearest +1 is 0.9964 (the HB's truncation at H = 5: 0.88 at H = 3, 0.9996 at H = 7); it
    crosses +1 0.006 rpm before the turn, monotonically (1.019, 0.99993 | 0.9964, 0.982 at
    the points either side), with no other multiplier near +1: one fold, with the change of
    the unstable count (1 → 0 or 0 → 1). Before the fix the crossing was reported as a
    second bifurcation, a "branch point" at 6152.1 rpm, and the fold with no change (0, 0)."""
    _, model, _, two = period_two
    bps = [b for b in two.bifurcations if b.kind == BRANCH_POINT]
    assert len(bps) == 2  # the two period doublings of the period-1 branch only
    turns = [b for b in two.bifurcations if b.kind == FOLD and abs(b.speed * RPM - 6152.1) < 0.1]
    assert len(turns) == 2  # one on each half of the closed branch (the orbit shifted by T)
    for f in turns:
        assert sorted(f.unstable) == [0, 1] and f.note
        i = f.index
        near = [_near_one(model, two.states[k], two.speeds[k]) for k in range(i - 3, i + 4)]
        assert all(len(m) == 1 for m in near)  # one real multiplier near +1 throughout
        g = np.array([m[0] for m in near]) - 1
        assert np.sum(np.sign(g[:-1]) != np.sign(g[1:])) == 1  # ... crossing +1 once there
    for b in two.bifurcations:  # every fold or branch point: a multiplier at +1 to < 1 %
        assert abs(abs(b.multiplier) - 1) < 1e-2, b.describe()


def test_a_torus_start_that_the_torus_basis_cannot_hold_says_so(rotor):
    """The Neimark–Sacker point of the H = 7 branch at 6938.8 rpm: with torus_harmonics 3 the
    torus basis leaves out harmonics 4–7 of the orbit (1 % of its coefficients, but the
    orbit's residual in that basis is 80 % of it, the SFD at ε ≈ 0.93): the start's Newton
    diverged to nan, which was reported as "dynamic stiffness is singular (gbtrf info = 2)".
    Now the message says what to change; and with torus_harmonics 7 the torus starts with the
    Floquet secondary frequency of the point (51.97 Hz) to 1e-3."""
    from rotordesign.hb.torus import TorusBalance
    from rotordesign.hb.torus_branch import torus_start, trace_torus

    system, locs = rotor
    rng = (6700 / RPM, 7100 / RPM)
    hb = HarmonicBalance(system, 7)
    one = frc(system, rng, locs, 7, None, Settings(max_dlam=25 / 400), "segments", 0.95, hb=hb)
    ns = [b for b in one.bifurcations if b.kind == NEIMARK_SACKER]
    assert len(ns) == 1 and abs(ns[0].speed * RPM - 6938.8) < 0.5
    b = ns[0]
    model = floquet_model(hb, rng[1])
    tor = trace_torus(system, hb, model, b, rng, locs, 3, Settings(max_dlam=25 / 400), 0.95)
    assert tor.status == "FAILED" and len(tor.speeds) == 0
    assert "singular" not in tor.message and "torus_harmonics ≥ 7" in tor.message, tor.message
    x0, w0, _ = torus_start(TorusBalance(system, 7), hb, model, b.state, b.speed, b.multiplier)
    assert abs(x0[-1] - b.secondary_frequency) < 1e-3 * b.secondary_frequency
    assert abs(w0 - b.speed) < 1e-3 * b.speed


def test_the_nearest_floquet_crossing_goes_to_the_fold():
    """studies/both_support1_hb.yaml, k_bnl = 1e15, μ = 2.976e-5 (H = 3): the main branch
    turns at 2551.095 rpm (Floquet |μ| = 0.9961 there) and Floquet's real multiplier crosses +1
    at 2551.070 rpm, 0.025 rpm before the turn; another crossing, at 2447.8 rpm, lies 103 rpm
    away on the same leg. The first version of the pairing took the first eligible crossing
    (2447.8) and left a "branch point" at 2551.07 next to the fold; the fold takes the nearest
    one, and the other is left as it was reported before (a branch point at 2447.8 rpm)."""
    from rotordesign.model.assembly import assemble, rotor_system
    from rotordesign.model.yaml_io import load_model

    paper = Path(__file__).parents[1] / "studies" / "paper_rotor.yaml"
    sfd = {"mu": 2.976e-5, "R": 0.025, "L": 0.005, "C": 5.52e-5}
    model = load_model(paper, {"supports.support1.sfd": sfd, "supports.support1.k_bnl": 1e15})
    rotor = assemble(model)
    system = rotor_system(model, rotor)
    locs = {"support1": rotor.placement(rotor.location("support1"))}
    settings = Settings(step=0.01, step_max=0.05, max_dlam=25 / 3000)
    res = frc(system, (2000 / RPM, 5000 / RPM), locs, 3, None, settings, "segments", 0.995,
              crossing=False)  # fmt: skip
    near = [b for b in res.bifurcations if abs(b.speed * RPM - 2551.08) < 0.5]
    assert [b.kind for b in near] == [FOLD], [(b.kind, b.speed * RPM) for b in near]
    assert "2551.070 rpm" in near[0].note and abs(near[0].unstable[1] - near[0].unstable[0]) == 1
    assert any(b.kind == BRANCH_POINT and abs(b.speed * RPM - 2447.8) < 0.1
               for b in res.bifurcations)  # fmt: skip


def test_a_torus_basis_smaller_than_the_periodic_one_is_warned_about(rotor):
    """The same Neimark–Sacker point (H = 7): harmonics 6–7 carry 0.75 % of its orbit (the
    L2 share of its dynamic coefficients, computed here independently from the state), which
    torus_harmonics 5 leaves out. That torus differs from the torus_harmonics 7 one (it runs
    down from the point and stops at 6908 rpm; the converged one runs up to 7100 rpm), and
    nothing said so: the analysis now warns, naming the harmonics and the setting; with 7 it
    does not."""
    from rotordesign.analyses.hb_bifurcations import BranchSearch, extend

    system, locs = rotor
    rng = (6700 / RPM, 7100 / RPM)
    settings = Settings(max_dlam=25 / 400)
    hb = HarmonicBalance(system, 7)
    one = frc(system, rng, locs, 7, None, settings, "segments", 0.95, hb=hb)
    (ns,) = [b for b in one.bifurcations if b.kind == NEIMARK_SACKER]
    coef = ns.state.reshape(15, hb.k)  # mean, then cos/sin of harmonics 1…7
    share = np.linalg.norm(coef[11:]) / np.linalg.norm(coef[1:])
    assert 5e-3 < share < 1e-2
    five, _ = extend(hb, one, rng, locs, settings, "segments", 0.95,
                     BranchSearch(False, True, 5, False))  # fmt: skip
    seven, _ = extend(hb, one, rng, locs, settings, "segments", 0.95,
                      BranchSearch(False, True, 7, False))  # fmt: skip
    (warning,) = [w for w in five.warnings if w.startswith("torus from 6938.8 rpm")]
    assert f"harmonics 6–7 carry {100 * share:.2g} %" in warning
    assert "set torus_harmonics ≥ 7" in warning
    assert not [w for w in seven.warnings if "torus_harmonics" in w]
    assert max(five.quasiperiodic[0].speeds) < ns.speed < max(seven.quasiperiodic[0].speeds)
