"""Bifurcations of a branch (rotordesign/bifurcations.py) on algebraic problems: what is
reported where a branch point cannot be located."""

from dataclasses import replace

import numpy as np
from _crossing import CurvedCrossing, broken_branch

from rotordesign.continuation import Settings, trace
from rotordesign.continuation.arclength import Scaled
from rotordesign.units import RPM


def test_a_branch_point_that_cannot_be_located_is_reported_not_raised():
    """Regression (a trial rotor, C = 0.2 mm: "RuntimeError: corrector failed while locating
    a branch point" failed the whole case, the finished main FRC lost). The search's failure is
    the branch point's, not the branch's: find_bifurcations returns it, on the branch (an end of
    the bracket), with a note naming the speed where the corrector failed and the bracket it
    lies in; its describe() line says so. Before: the RuntimeError."""
    from rotordesign.bifurcations import BRANCH_POINT, find_bifurcations

    problem, br, j = broken_branch()
    found = find_bifurcations(problem, None, br, {}, 1.0, Settings())
    assert [b.kind for b in found] == [BRANCH_POINT]
    b = found[0]
    assert b.speed in (br.lam[j - 1], br.lam[j]) and b.index == j
    assert b.note.startswith("located approximately: the corrector failed at ")
    lo, hi = br.lam[j - 1] * RPM, br.lam[j] * RPM
    assert f"it lies between {lo:.3f} and {hi:.3f} rpm" in b.note
    assert b.describe().endswith(f"({b.note})") and b.as_dict()["note"] == b.note


def test_a_branch_point_search_that_raises_reports_the_traced_point(monkeypatch):
    """If the search itself raises, the branch point is reported at the one of the two traced
    points where J is nearest to losing rank, "not located", with the error and the bracket."""
    import rotordesign.bifurcations as bif

    def fails(*_args):
        raise RuntimeError("no luck")

    monkeypatch.setattr(bif, "locate_branch_point", fails)
    br = trace(CurvedCrossing(), np.array([1.0]), (-1.0, 1.0), 1.0,
               settings=Settings(step=0.1, step_max=0.1))  # fmt: skip
    j = br.branch_points[0]
    (b,) = bif.find_bifurcations(CurvedCrossing(), None, br, {}, 1.0, Settings())
    S = Scaled(CurvedCrossing(), 1.0, float(np.ptp(br.lam)), 1.0)  # find_bifurcations' scaling
    sigma = [np.linalg.svd(S.eval(S.join(br.x[i], br.lam[i]))[1], compute_uv=False)[-1]
             for i in (j - 1, j)]  # fmt: skip
    assert sigma[0] != sigma[1] and b.speed == br.lam[(j - 1, j)[int(np.argmin(sigma))]]
    assert b.note.startswith("not located: no luck; it lies between ")


def test_the_hb_analysis_warns_of_every_branch_point_not_located():
    """hb_bifurcations.extend adds a warning per bifurcation with a note, on any branch (here a
    sub-harmonic one), naming the branch, the kind and the speed: the case's warnings say it,
    everything else is kept."""
    from rotordesign.analyses.hb_bifurcations import BranchSearch, extend
    from rotordesign.bifurcations import find_bifurcations
    from rotordesign.hb.frc import FRC

    problem, br, _ = broken_branch()
    found = find_bifurcations(problem, None, br, {}, 1.0, Settings())
    n = len(br.lam)
    sub = FRC(br.lam, br.x, (), np.zeros((n, 0)), (), np.zeros((n, 0)), np.zeros(n, bool), (),
              1, "COMPLETED", "", bifurcations=found, period=2)  # fmt: skip
    main = replace(sub, bifurcations=(), period=1, subharmonic=(sub,), warnings=("kept",))
    off = BranchSearch(subharmonic=False, quasiperiodic=False, isolas=False)
    result, _ = extend(None, main, (-1.0, 1.0), {}, Settings(), "all", 0.95, off)
    b = found[0]
    assert result.warnings == (
        "kept",
        f"period2_1: branch point at {b.speed * RPM:.1f} rpm: {b.note}",
    )
    assert result.subharmonic == (sub,)
