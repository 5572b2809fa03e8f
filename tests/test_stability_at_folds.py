"""Where Floquet about a truncated HB orbit puts a real +1 crossing beside the HB's own turn,
the stability changes at the turn (rotordesign.bifurcations: the fold owns the crossing;
rotordesign.hb.frc._moved_to_folds: the points between are labelled as on its far side).

References: the single-harmonic Duffing relation's classical stability result (the branch
between the two vertical tangents, the middle one, is unstable and both others stable: the
stability boundary is the fold), Floquet at H = 3, which puts the change at the folds itself;
and, on a new user's rotor at H = 3, the H = 9 Floquet multipliers of the same orbit (its
crossing lies at the fold, 5472.5 rpm) and a Newmark sweep (it stays on the upper branch up to
5450 rpm, bistable 5050–5450 rpm at 50 rpm steps).
"""

from __future__ import annotations

from pathlib import Path

import casadi as ca
import numpy as np

from rotordesign.bifurcations import FOLD
from rotordesign.hb import frc
from rotordesign.system import Excitation, ForceLaw, NonlinearElement, SecondOrderSystem
from rotordesign.units import RPM

DATA = Path(__file__).parent / "data"


def _duffing(k3: float = 0.5, F: float = 0.1) -> SecondOrderSystem:
    u, v, p = ca.SX.sym("u"), ca.SX.sym("v"), ca.SX.sym("p")
    law = ForceLaw("cubic", ca.Function("f", [u, v, p], [-p * u**3]), ("k3",))
    return SecondOrderSystem(
        np.eye(1), 0.05 * np.eye(1), np.zeros((1, 1)), np.eye(1),
        Excitation(np.array([F]), np.array([0.0]), power=0),
        (NonlinearElement("duffing", law, [k3], np.eye(1)),),
    )  # fmt: skip


def _changes(result) -> list[int]:
    st = np.asarray(result.stable, dtype=int)
    return [int(i) for i in np.flatnonzero(np.diff(st))]


def test_duffing_single_harmonic_middle_branch_is_unstable_between_its_folds():
    """H = 1: Floquet of the one-harmonic orbits crossed +1 at Ω = 1.3045, 0.046 below the
    upper fold (1.3505), so 50 points of the middle branch were labelled stable."""
    result = frc(_duffing(), (0.5, 2.0), {"x": np.eye(1)}, n_harmonics=1, stability="all")
    upper, lower = sorted(result.folds, key=lambda f: -f.speed)
    assert abs(upper.speed - 1.35049) < 1e-4 and abs(lower.speed - 1.13365) < 1e-4
    # stable up to the upper fold, unstable from it to the lower fold, stable after
    assert _changes(result) == [upper.index - 1, lower.index]
    (owner,) = [b for b in result.bifurcations if b.kind == FOLD and b.crossing >= 0]
    assert abs(owner.speed - upper.speed) < 1e-9 and owner.crossing > owner.index
    assert (upper.kind, lower.kind) == ("jump-down", "jump-up")
    # H = 3 Floquet puts both changes at the folds by itself: the same picture
    three = frc(_duffing(), (0.5, 2.0), {"x": np.eye(1)}, n_harmonics=3, stability="all")
    u3, l3 = sorted(three.folds, key=lambda f: -f.speed)
    assert _changes(three) == [u3.index - 1, l3.index]


def test_rotor_upper_branch_stays_stable_up_to_its_fold_at_h3():
    """The user's rotor with a hardening right support (k_bnl 1e16), me = 1.5e-4, H = 3: Floquet
    crossed +1 at 5342.5 rpm, 133 rpm below the upper branch's fold (5475.3 rpm): no jump up
    and no bistable band were reported. The upper branch is stable up to the fold (H = 9
    Floquet of the orbit at 5400 rpm, below), and the sweep up falls off it there."""
    from rotordesign.hb import HarmonicBalance
    from rotordesign.model.assembly import assemble, rotor_system
    from rotordesign.model.yaml_io import load_model
    from rotordesign.stability import floquet_model, point_stability

    over = {"supports.right.k_bnl": 1.0e16, "unbalance.u1.me": 1.5e-4}
    model = load_model(DATA / "good/jeffcott_sfd_cubic_rotor.yaml", over)
    rotor = assemble(model)
    system = rotor_system(model, rotor)
    P = rotor.support_placement("left")
    result = frc(system, (4900 / RPM, 5600 / RPM), {"left": P}, n_harmonics=3)
    up = [f for f in result.folds if f.sweep == "up"]  # where the sweep up falls off
    assert len(up) == 1 and abs(up[0].speed * RPM - 5475.3) < 1.0 and up[0].kind == "jump-down"
    assert result.stable[up[0].index - 1]  # stable next to its turn
    # the upper branch between 5342.5 rpm and the fold: all stable
    rpm, amp = result.speeds * RPM, result.amplitude("left")
    upper = [i for i in range(up[0].index) if rpm[i] > 5350 and amp[i] > 85e-6]
    assert upper and all(result.stable[i] for i in upper)
    # independent: H = 9 Floquet of the orbit at the upper-branch point nearest 5400 rpm
    i = min(upper, key=lambda j: abs(rpm[j] - 5400))
    hb9 = HarmonicBalance(system, 9)
    x3 = result.states[i].reshape(7, -1)
    x9 = np.zeros((19, x3.shape[1]))
    x9[:7] = x3
    x9 = hb9.solve(result.speeds[i], x9.ravel())
    assert point_stability(floquet_model(hb9, 5600 / RPM), x9, result.speeds[i]).n_unstable == 0


def test_point_stability_of_the_full_model_refines_an_unresolved_multiplier():
    """The same rotor and orbit (upper branch, 5400 rpm, H = 3), Floquet on the full 92-DOF
    model: at 16/32 and 32/64 steps the critical real multiplier is unresolved (0.98, 0.9796)
    and, matched by nearest neighbour to a pair at 0.982, it looked converged: "stable". The
    reference: the Richardson estimate at 256/512 steps, 1.0256 (the reduced model of frc
    gives 1.0262 at 32/64 and 1.0256 at 256/512)."""
    from rotordesign.hb import HarmonicBalance
    from rotordesign.model.assembly import assemble, rotor_system
    from rotordesign.model.yaml_io import load_model
    from rotordesign.stability import floquet_multipliers, point_stability

    over = {"supports.right.k_bnl": 1.0e16, "unbalance.u1.me": 1.5e-4}
    model = load_model(DATA / "good/jeffcott_sfd_cubic_rotor.yaml", over)
    rotor = assemble(model)
    system = rotor_system(model, rotor)
    hb = HarmonicBalance(system, 3)
    P = rotor.support_placement("left")
    result = frc(system, (4900 / RPM, 5500 / RPM), {"left": P}, n_harmonics=3, hb=hb)
    w, amp = 5400 / RPM, result.amplitude("left")
    s = result.speeds
    i = max((j for j in range(len(s) - 1) if (s[j] - w) * (s[j + 1] - w) <= 0), key=amp.__getitem__)
    x = hb.solve(w, result.states[i])
    reference = np.abs(floquet_multipliers(hb, x, w, 256, richardson=True)).max()
    assert 1.02 < reference < 1.03
    ps = point_stability(hb, x, w)
    assert ps.n_unstable == 1
    assert abs(np.abs(ps.multipliers).max() - reference) < 2e-3


def test_hb_frc_csv_carries_the_floquet_multipliers_where_evaluated(tmp_path):
    """hb_frc.csv: the largest |μ| and the count outside the unit circle at every point where
    Floquet was evaluated (a researcher wanted the multipliers, not only the stable flag), empty
    elsewhere. Reference: point_stability evaluated afresh at a row's point, and with
    stability "all" every row's count against its stable flag (H = 3 Duffing: no crossing
    is moved to a fold there)."""
    import csv

    from rotordesign.hb import HarmonicBalance
    from rotordesign.hb.frc import write_csv
    from rotordesign.stability import floquet_model, point_stability

    system = _duffing()
    hb = HarmonicBalance(system, 3)
    result = frc(system, (0.5, 2.0), {"x": np.eye(1)}, 3, stability="all", hb=hb)
    rows = list(csv.DictReader(write_csv(result, tmp_path / "f.csv").open()))
    folds = {f.index for f in result.folds}  # marginal, labelled unstable, not evaluated
    assert len(rows) == len(result.speeds)
    assert [i for i, r in enumerate(rows) if not r["floquet_max_abs"]] == sorted(folds)
    for i, r in enumerate(rows):
        if i not in folds:
            assert (r["stable"] == "1") == (r["floquet_unstable"] == "0")
    i = len(rows) // 3
    mu = point_stability(floquet_model(hb, 2.0), result.states[i], result.speeds[i]).multipliers
    assert abs(float(rows[i]["floquet_max_abs"]) - np.abs(mu).max()) < 1e-8
    seg = frc(system, (0.5, 2.0), {"x": np.eye(1)}, 3, stability="segments", hb=hb)
    rows = list(csv.DictReader(write_csv(seg, tmp_path / "s.csv").open()))
    filled = [r for r in rows if r["floquet_max_abs"]]
    assert 0 < len(filled) == len(seg.floquet) < len(rows)
