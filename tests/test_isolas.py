"""The isola search on the SFD Jeffcott rotor of test_hb_jeffcott, below the clearance where its
fold curve turns as an isola (C = 5.414e-5 m, that test): the circular-orbit equation

    [(k − mΩ² + k_r(ε))² + (c_t(ε) Ω)²] (εC)² = (me Ω²)²

then has three roots above ≈ 750 rad/s while the branch traced from 200 rad/s carries one. The
search must find a branch carrying the other two (closed-form reference, to 1e-9) that the
continuation from the start never sees, and the all-branch peak summary must include it.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq
from test_hb_jeffcott import L, R, jeffcott, k, m, me, mu

from rotordesign.continuation import Settings
from rotordesign.hb import HarmonicBalance, frc
from rotordesign.hb.isolas import find_isolated_branches, solutions_at, stable_peaks
from rotordesign.model.yaml_io import load_model

C_ISOLA = 0.95 * 5.41444865438129e-05  # 5 % below the isola turn of the fold curve in C
RANGE = (200.0, 1500.0)
LOC = {"disk": np.eye(2)}


def g(eps, w, c=C_ISOLA):
    k_s = mu * R * L**3 / c**2
    kr = 2 * k_s * eps * w / (c * (1 - eps**2) ** 2)
    ct = np.pi * k_s * w / (2 * c * (1 - eps**2) ** 1.5)
    return (((k - m * w * w + kr) ** 2 + ct**2) * (eps * c) ** 2) / (me * w * w) ** 2 - 1


def roots(w):
    e = np.linspace(1e-6, 0.999, 20001)
    v = g(e, w)
    idx = np.flatnonzero(np.sign(v[:-1]) != np.sign(v[1:]))
    return sorted(brentq(g, e[i], e[i + 1], args=(w,), xtol=1e-16, rtol=1e-15) for i in idx)


@pytest.fixture(scope="module")
def searched():
    system = jeffcott(C_ISOLA)
    hb = HarmonicBalance(system, 1, 16)
    main = frc(system, RANGE, LOC, hb=hb, stability="segments")
    found, report = find_isolated_branches(hb, main, RANGE, LOC, Settings(), "segments", 0.95)
    return hb, main, found, report


def test_the_search_finds_the_branch_continuation_misses(searched):
    hb, main, found, report = searched
    w = 1000.0
    ref = roots(w)
    assert len(ref) == 3
    on_main = [np.hypot(*hb.local_orbit(x)[0]) / C_ISOLA for x in solutions_at(hb, main, w)]
    assert len(on_main) == 1
    j = int(np.argmin(np.abs(np.array(ref) - on_main[0])))
    assert abs(on_main[0] - ref[j]) < 1e-9  # one of the three roots only
    assert report.new_branches == len(found) == 1
    isola = found[0]
    eps = sorted(np.hypot(*hb.local_orbit(x)[0]) / C_ISOLA for x in solutions_at(hb, isola, w))
    assert np.allclose(eps, ref[:j] + ref[j + 1 :], atol=1e-9)  # the other two
    assert isola.speeds.min() > 700 and [b.kind for b in isola.bifurcations] == ["fold"]
    assert isola.stable.any() and not isola.stable.all()  # the large orbit stable, the middle not


def test_peak_over_all_branches_takes_the_isolated_branch_into_account(searched):
    _, main, found, _ = searched
    both = dataclasses.replace(main, isolas=found)
    peak = stable_peaks(both)["disk"]
    isola = found[0]
    top = float(np.max(np.where(isola.stable, isola.amplitudes[:, 0], -np.inf)))
    on_main = float(np.max(np.where(main.stable, main.amplitudes[:, 0], -np.inf)))
    assert peak["amplitude_m"] == max(top, on_main)
    assert peak["branch"] == ("isola1" if top > on_main else "main")
    assert stable_peaks(main)["disk"]["branch"] == "main"


def test_fold_map_isola_turn_starts_find_the_detached_branch():
    """Just past the clearance where the fold curve in C turns as an isola (1 % below it),
    the branch through the turn's neighbourhood that the FRC from 200 rad/s misses is traced;
    at 1000 rad/s it carries the two circular-orbit roots the main branch does not."""
    from rotordesign.analyses.fold_map import Options, isolas_from_turns
    from rotordesign.analyses.hb_response import fold_boundary
    from rotordesign.units import RPM

    system = jeffcott()
    hb = HarmonicBalance(system, 1, 16)
    start = frc(system, (200.0, 700.0), LOC, hb=hb, stability="segments")
    curve = fold_boundary(hb, start, "sfd", "C", (1e-4, 5e-5),
                          settings=Settings(max_steps=40, step_max=0.1))  # fmt: skip
    ((c_turn, _, kind),) = curve.turns
    assert kind == "isola"
    c = 0.99 * c_turn
    hb_c = HarmonicBalance(jeffcott(c), 1, 16)
    check = frc(hb_c.system, RANGE, LOC, hb=hb_c, stability="segments")
    opts = Options(element="sfd", speed_range_rpm=tuple(w * RPM for w in RANGE),
                   max_step_rpm=100.0)  # fmt: skip
    found = isolas_from_turns(hb_c, check, curve, c, opts, LOC)
    assert len(found) == 1 and len(found[0].folds) == 1
    w = 1000.0
    ref = sorted(brentq(g, a, b, args=(w, c), xtol=1e-16, rtol=1e-15)
                 for a, b in _brackets(lambda e: g(e, w, c)))  # fmt: skip
    eps_main = [np.hypot(*hb_c.local_orbit(x)[0]) / c for x in solutions_at(hb_c, check, w)]
    eps_new = [np.hypot(*hb_c.local_orbit(x)[0]) / c for x in solutions_at(hb_c, found[0], w)]
    assert len(ref) == 3 and np.allclose(sorted(eps_main + eps_new), ref, atol=1e-9)


def _brackets(f, n=20001):
    e = np.linspace(1e-6, 0.999, n)
    v = f(e)
    return [(e[i], e[i + 1]) for i in np.flatnonzero(np.sign(v[:-1]) != np.sign(v[1:]))]


def test_true_peaks_is_the_search_and_the_all_branch_peak_in_one_call(searched):
    from rotordesign.hb.isolas import true_peaks

    hb, main, found, _ = searched
    peaks, both = true_peaks(hb, main, RANGE, LOC, Settings())
    assert len(both.isolas) == 1 and peaks == stable_peaks(dataclasses.replace(main, isolas=found))


SMALL_ROTOR = Path(__file__).parent / "data" / "good" / "small_rotor.yaml"


def test_peak_over_all_branches_is_the_refined_peak_of_the_summary(tmp_path):
    """``peak_all_branches`` took the largest sampled point (4865.7 rpm on sfd_support1_hb)
    where ``peak_stable`` refines the same peak (4862.5 rpm). With one branch both name the same
    peak, so they must agree: the reference is the summary's own refined peak."""
    from rotordesign.analyses import get_analysis
    from rotordesign.analyses.base import AnalysisContext

    sfd = {"mu": 0.03, "R": 0.025, "L": 0.005, "C": 5.0e-5}
    model = load_model(SMALL_ROTOR, {"supports.left.sfd": sfd})
    mod = get_analysis("hb")
    ctx = AnalysisContext(model, tmp_path, progress=lambda m: None, nodes=("left", "disk"))
    opts = mod.Options(speed_range_rpm=(1000.0, 6000.0), n_harmonics=1, stability="none",
                       max_step_rpm=200.0)  # fmt: skip
    summary = mod.run(ctx, opts)
    for name in ("left", "disk"):
        refined, every = summary["peak_stable"][name], summary["peak_all_branches"][name]
        assert every["branch"] == "main"
        assert every["rpm"] == pytest.approx(refined["rpm"], rel=1e-12)
        assert every["amplitude_m"] == pytest.approx(refined["amplitude_m"], rel=1e-12)


def test_the_rest_of_a_branch_stopped_at_the_eps_limit_is_not_called_an_isola(searched):
    """Regression (a trial rotor: the main branch stopped at ε = 0.97, and the search reported
    "isola1: isolated branch 3432–6000 rpm … 1 not connected to the traced one"; with
    eps_limit 0.999 the main branch turns at a fold and comes back to that branch's fold at
    exactly 3432.2 rpm). Here the Jeffcott SFD at C = 1e-4 m, traced whole (eps_limit 0.999),
    has two folds; with eps_limit at 0.9 × the ε of its upper fold the traced branch stops before
    it, and the search finds the rest: its one fold is the whole branch's lower fold (to 1e-6),
    so it is the traced branch's own continuation. It is reported as another branch that may
    join the traced one beyond the ε limit, not as an isola; the branch found below the isola
    turn (main branch complete) stays isolated."""
    from rotordesign.analyses.hb_bifurcations import isola_line, progress_lines
    from rotordesign.hb.frc import with_isolas
    from rotordesign.hb.isolas import ISOLATED, MAY_JOIN

    system = jeffcott()
    hb = HarmonicBalance(system, 1, 16)
    whole = frc(system, RANGE, LOC, hb=hb, stability="segments", eps_limit=0.999)
    assert whole.status == "COMPLETED" and len(whole.folds) == 2
    upper, lower = sorted(whole.folds, key=lambda f: -f.speed)
    limit = 0.9 * float(whole.eps[upper.index].max())
    main = frc(system, RANGE, LOC, hb=hb, stability="segments", eps_limit=limit)
    assert main.status == "STOPPED" and not main.folds
    found, report = find_isolated_branches(hb, main, RANGE, LOC, Settings(), "segments", limit)
    assert len(found) == 1 and [f.kind for f in found[0].bifurcations] == ["fold"]
    assert found[0].bifurcations[0].speed == pytest.approx(lower.speed, rel=1e-6)
    assert report.relations == (MAY_JOIN,) and report.stopped == "the ε limit"
    rep = report.as_dict()
    assert rep["relations"] == [MAY_JOIN] and rep["traced_stopped"] == "the ε limit"
    assert "its other end (its first point): sfd: ε = " in found[0].message
    line = isola_line(rep)
    assert line.endswith("1 other branch that may join the traced one beyond the ε limit "
                         "(not an isola)")  # fmt: skip
    lines = progress_lines(with_isolas(main, found), rep)
    assert any(x.startswith("isola1: another branch (may join the traced one beyond the ε "
                            "limit) ") for x in lines)  # fmt: skip
    assert not any("isolated branch" in x for x in lines)
    # below the isola turn the main branch is complete: the found branch is isolated
    _, _, _, below = searched
    assert below.relations == (ISOLATED,)
    assert isola_line(below.as_dict()).endswith("1 not connected to the traced one")
