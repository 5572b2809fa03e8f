"""Design optimisation against the true peak (issue 5), on a small stand-in FE rotor.

tests/data/optimise_rotor.yaml: 1 m shaft, 14 nodes (56 DOFs), SFD at support s2. Its orbits are
circular (isotropic rotor and SFD), so H = 1 is exact here and keeps the tests fast.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from rotordesign.continuation import Settings
from rotordesign.hb import HarmonicBalance, frc, orbit_amplitude
from rotordesign.model.assembly import rotor_system
from rotordesign.model.yaml_io import load_model
from rotordesign.optimise import (
    DesignProblem,
    DesignSpace,
    OptimiseSettings,
    PeakEvaluator,
    PeakSettings,
    Variable,
    grid_search,
    optimise,
    verify,
)

MODEL = Path(__file__).parent / "data" / "optimise_rotor.yaml"
RPM = 30.0 / np.pi
FAST = Settings(step=0.05, step_max=0.2)
VARIABLES = [
    Variable("supports.s2.sfd.C", 1.5e-5, 1.0e-4),
    Variable("supports.s2.position", 0.55, 0.7),
]


def space(overrides=None) -> DesignSpace:
    return DesignSpace(load_model(MODEL, overrides), VARIABLES, ("s2", "d2"))


def evaluator(ds: DesignSpace, rpm=(1500.0, 9000.0)) -> PeakEvaluator:
    ps = PeakSettings((rpm[0] / RPM, rpm[1] / RPM), n_harmonics=1, continuation=FAST)
    return PeakEvaluator(ds, ps, ("d2",))


def test_design_point_equals_numeric_assembly():
    """Reference: the numeric assembly (rotor_system) at the baseline — an independent code path."""
    ds = space()
    s, ref = ds.system(ds.baseline()), rotor_system(ds.model)
    for a in ("K", "M", "C", "G"):
        assert abs(getattr(s, a) - getattr(ref, a)).max() <= 1e-9 * abs(getattr(ref, a)).max()
    assert np.abs(s.placement - ref.placement).max() < 1e-14


def test_peak_gradient_matches_central_differences():
    """Reference: central differences of the re-traced, re-refined peak amplitude (gap C and
    support position; the position 0.63 m is inside an element, away from a node)."""
    ds = space()
    ev = evaluator(ds, (3000.0, 4800.0))
    p = np.array([6.0e-5, 0.63])
    e = ev.evaluate(p)
    peak = e.top("amplitude_d2")
    assert not peak.boundary and peak.stationarity < 1e-6
    assert_peak_gradient(ev, p, peak)
    # the ε peak at the SFD (own location, divided by C) as well, w.r.t. C
    h = 1e-8
    eps = [ev.evaluate(p + [s * h, 0], False).top("eps_s2").value for s in (1, -1)]
    assert e.top("eps_s2").gradient[0] == pytest.approx((eps[0] - eps[1]) / (2 * h), rel=1e-4)


def test_bistable_design_returns_upper_branch_peak():
    """A design with a fold pair (unbalance ×4, C = 1e-4 m). References: (1) the maximum over an
    independent, finer FRC by rotordesign.hb.frc; (2) the naive fixed-grid epigraph — HB solved
    at 60 grid speeds in a down-sweep — which sits on the lower branch in the bistable band and
    under-reports the peak."""
    ds = space({"unbalance.u1.me": 8.0e-4})
    ev = evaluator(ds, (2500.0, 6000.0))
    p = np.array([1.0e-4, 0.6])
    e = ev.evaluate(p, gradient=False)
    assert e.min_tangent < 0  # the branch folds: two stable solutions at some speeds
    true_peak = e.top("amplitude_d2").value
    s = ds.system(p)
    place = ds.placements(p)["d2"]
    ref = frc(s, ev.settings.speed_range, {"d2": place}, n_harmonics=1,
              settings=Settings(step=0.005, step_max=0.02), stability="none")  # fmt: skip
    assert len(ref.folds) >= 2
    assert true_peak >= ref.amplitude("d2").max() * (1 - 1e-9)
    assert true_peak == pytest.approx(ref.amplitude("d2").max(), rel=2e-3)
    hb = HarmonicBalance(s, 1)
    x, naive = None, []
    for w in np.linspace(*ev.settings.speed_range, 60)[::-1]:
        try:
            x = hb.solve(w, x)
        except RuntimeError:  # the lower branch ended at its fold: the sweep jumps
            x = hb.solve(w)
        naive.append(orbit_amplitude(hb.response(x, w, place)))
    assert max(naive) < 0.95 * true_peak


def test_ipopt_optimum_beats_grid_and_is_verified():
    """References: the best point of a 3×3 brute-force grid over the same box (the optimum must
    be at least as good), and an independent finer continuation + Newmark run of the optimum
    (must match the optimiser's peak within 1 %)."""
    ds = space()
    ev = evaluator(ds, (2000.0, 7000.0))
    p0 = np.array([8.0e-5, 0.6])
    ref = {"amplitude_d2": ev.evaluate(p0, False).top("amplitude_d2").value}
    problem = DesignProblem(ev, OptimiseSettings(max_iter=12, tol=1e-4), ref)
    result = optimise(problem, p0, progress=lambda _: None)
    assert result.history and result.history[-1]["inf_pr"] < 1e-6
    grid = grid_search(problem, 3, progress=lambda _: None)
    assert result.objective <= grid.best[1] + 1e-9
    assert all(v <= 0.9 + 1e-6 for v in result.eps.values())
    check = verify(ds, result.p, ev.settings, result.peaks, newmark=True, progress=lambda _: None)
    assert check.ok, check.message
    assert check.rows[0]["rel_error"] < 0.01


def test_analysis_writes_results(tmp_path):
    """The analysis contract (force objective, amplitude limit, a 2-point Pareto front): CSV,
    markdown and figures written, a JSON-serialisable summary that reports the verification and
    the standard case keys of every output node (reference: the same verification as the test
    above)."""
    import json

    from rotordesign.analyses.base import AnalysisContext
    from rotordesign.analyses.optimise import Options, run
    from rotordesign.analyses.optimise import Variable as OptVariable

    ctx = AnalysisContext(load_model(MODEL), tmp_path, progress=lambda _: None, figures=True,
                          nodes=("d1", "d2", "s2"))  # fmt: skip
    opts = Options(
        variables=(OptVariable("supports.s2.sfd.C", 3e-5, 1e-4),),
        objective=("force_s2",),
        limits={"amplitude_d2": 40e-6},
        speed_range_rpm=(3000.0, 4800.0),
        n_harmonics=1,
        max_iter=6,
        pareto_points=2,
        verify_newmark=False,
    )
    summary = run(ctx, opts)
    json.dumps(summary)
    assert summary["verified"], summary["verification"]
    assert summary["evaluations"]["continuation_runs"] == 2  # the start and the closing check
    assert summary["pareto"]["verified_by_continuation"]
    assert set(summary["force_max"]) == {"s1", "s2", "s3"} and "d2" in summary["peak"]
    # every output node is reported, d1 too (in no objective or limit)
    assert "d1" in summary["peak"]
    for f in ("frc_before.csv", "frc_after.csv"):
        assert "amplitude_d1_m" in (tmp_path / f).read_text().splitlines()[0].split(",")
    for f in ("ipopt_history.csv", "designs.csv", "designs.md", "verification.csv",
              "frc_before.csv", "frc_after.csv", "optimise_frc.png", "pareto.csv",
              "pareto.png"):  # fmt: skip
        assert (tmp_path / f).stat().st_size > 0


@pytest.fixture(scope="module")
def peak_case():
    ds = space()
    ev = evaluator(ds, (3000.0, 4800.0))
    p = np.array([6.0e-5, 0.63])
    return ds, ev, p, {"amplitude_d2": ev.evaluate(p, False).top("amplitude_d2").value}


@pytest.mark.parametrize("failure", ["raises", "does not settle"])
def test_newmark_that_cannot_check_is_not_a_pass(peak_case, monkeypatch, failure):
    """Reference: the continuation check alone passes at this design (its peak is the
    optimiser's); a Newmark check that raised or did not settle must not read as verified."""
    import importlib
    from types import SimpleNamespace

    ss = importlib.import_module("rotordesign.integrate.steady_state")  # the module, not the fn

    ds, ev, p, expected = peak_case

    def fake(*_args, **_kw):
        if failure == "raises":
            raise RuntimeError("Newmark diverged (test)")
        return SimpleNamespace(converged=False, amplitudes=np.array([expected["amplitude_d2"]]))

    monkeypatch.setattr(ss, "steady_state", fake)
    check = verify(ds, p, ev.settings, expected, newmark=True, progress=lambda _: None)
    assert check.rows[0]["rel_error"] < 0.01 and check.rows[0]["stable_at_peak"]
    assert not check.ok and check.state == "unverified"
    assert check.message.startswith("NOT VERIFIED BY NEWMARK: continuation peaks within 1%")
    why = (
        "raised RuntimeError: Newmark diverged (test)" if failure == "raises" else "did not settle"
    )
    assert why in check.message and "verified: continuation" not in check.message
    if failure != "raises":
        return
    without = verify(ds, p, ev.settings, expected, newmark=False, progress=lambda _: None)
    assert without.ok and without.state == "verified"
    assert without.message == "verified: continuation (Newmark not run) peaks within 1%"


class _FailingBeyond:
    """A one-variable evaluator in closed form, φ(p) = 1 + (p − 0.8)², that raises (as a branch
    that cannot be traced does) for p > 0.6 and counts its own raises."""

    names = ("amplitude_x",)

    def __init__(self):
        from rotordesign.optimise.peaks import Counter

        self.space = type("Box", (), {"lower": np.array([0.0]), "upper": np.array([1.0])})()
        self.counter, self.raised = Counter(), 0

    def evaluate(self, p, gradient=True):
        from rotordesign.optimise.peaks import Evaluation, Peak

        p = np.asarray(p, dtype=float)
        if p[0] > 0.6:
            self.raised += 1
            raise RuntimeError(f"no branch at {p[0]:.3f}")
        pk = Peak("amplitude_x", 1.0, 1.0 + (p[0] - 0.8) ** 2, np.array([2 * (p[0] - 0.8)]),
                  False, 0.0)  # fmt: skip
        return Evaluation(p, {"amplitude_x": [pk]}, 1.0, np.zeros(0), {})


def test_failed_evaluations_are_counted_in_one_line_without_casadi_warnings(capfd):
    """Ipopt's line search into designs that raise: the evaluations that failed are counted
    (reference: the evaluator's own count of its raises), reported once with the first reason,
    and neither CasADi's per-failure warning nor a traceback is printed; the optimum is the best
    design that can be evaluated, the edge of the failing region (p = 0.6)."""
    ev, lines = _FailingBeyond(), []
    problem = DesignProblem(ev, OptimiseSettings(max_iter=40), {"amplitude_x": 1.0})
    res = optimise(problem, np.array([0.1]), progress=lines.append)
    out = capfd.readouterr()
    assert ev.raised > 0
    assert res.evaluations["failed_evaluations"] == ev.raised
    failed = [s for s in lines if "evaluations failed" in s]
    assert len(failed) == 1 and "\n" not in failed[0]
    assert failed[0].startswith(f"optimise: {ev.raised} evaluations failed")
    assert "no branch at" in failed[0]
    assert "WARNING" not in out.out + out.err and "Traceback" not in out.out + out.err
    assert res.p[0] == pytest.approx(0.6, abs=1e-3)


GRAVITY = {"gravity": {"g": 9.81, "direction_deg": -90}, "supports.s2.sfd.rest": "centred"}


@pytest.fixture(scope="module")
def gravity_case():
    """The stand-in rotor under gravity (static sag ~ the orbit's size), H = 2: the 0th harmonic
    (the orbit's mean, off the axis) is part of the HB solution."""
    ds = space(GRAVITY)
    ps = PeakSettings((3000.0 / RPM, 4800.0 / RPM), n_harmonics=2, continuation=FAST)
    return ds, PeakEvaluator(ds, ps, ("d2",)), np.array([6.0e-5, 0.63])


def test_gravity_amplitude_is_the_orbit_about_its_mean(gravity_case):
    """A trial user's compressor under gravity: the optimiser's amplitude included the static sag
    (46.7 µm where hb reported a 6.74 µm peak). Reference: the hb FRC of the same design by
    rotordesign.hb.frc (finer steps), whose amplitude is the orbit about its mean, and that
    mean's own size (the sag the optimiser must not count)."""
    ds, ev, p = gravity_case
    peak = ev.evaluate(p, gradient=False).top("amplitude_d2").value
    s = ds.system(p)
    hb = HarmonicBalance(s, 2)
    assert hb.about_mean
    ref = frc(s, ev.settings.speed_range, {"d2": ds.placements(p)["d2"]}, hb=hb,
              settings=Settings(step=0.005, step_max=0.02), stability="none")  # fmt: skip
    i = int(np.argmax(ref.amplitude("d2")))
    sag = float(np.hypot(*ref.means[i, 0]))  # the orbit's mean at d2, off the axis
    assert sag > 0.5 * peak  # not small: measured from the axis, the amplitude would include it
    assert peak >= ref.amplitude("d2").max() * (1 - 1e-9)  # the refined peak, between FRC points
    assert peak == pytest.approx(ref.amplitude("d2").max(), rel=1e-3)


def test_gravity_amplitude_gradient_matches_central_differences(gravity_case):
    """The amplitude about the mean, differentiated (the envelope theorem without the 0th
    harmonic). Reference: central differences of the re-traced, re-refined peak."""
    ds, ev, p = gravity_case
    peak = ev.evaluate(p).top("amplitude_d2")
    assert_peak_gradient(ev, p, peak)


def test_gravity_verification_agrees_with_newmark(gravity_case):
    """The verification's three measures of one amplitude agree under gravity: the optimiser's,
    the continuation's and Newmark's (which measured about the mean while the other two measured
    from the axis: 'continuation 4.58e-05 vs Newmark 6.06e-06' in the trial user's message)."""
    ds, ev, p = gravity_case
    expected = {"amplitude_d2": ev.evaluate(p, False).top("amplitude_d2").value}
    check = verify(ds, p, ev.settings, expected, newmark=True, progress=lambda _: None)
    assert check.ok, check.message
    row = check.rows[0]
    assert row["rel_error"] < 0.01 and row["newmark_rel_error"] < 0.01


@pytest.mark.parametrize("command", ["check", "run"])
def test_bearing_tabulated_over_speed_is_an_input_error(tmp_path, capsys, command):
    """A trial user's study: ``check`` accepted an optimisation over a bearing tabulated over
    speed, then ``run`` failed in the case (exit 1, a ValueError). Now both stop at loading: one
    line naming the model file and the field, what is wrong and what to do; exit 2."""
    from rotordesign.cli import main

    text = MODEL.read_text().replace(
        "s1: {position: 0.02, k_b: 1.0e6}",
        "s1: {position: 0.02, speed_rpm: [0, 6000], k_vv: [1.0e6, 2.0e6], k_ww: 1.0e6}",
    )
    assert "speed_rpm" in text
    (tmp_path / "tabulated.yaml").write_text(text)
    study = tmp_path / "opt.yaml"
    study.write_text(
        "study: opt\nmodel: tabulated.yaml\nanalysis:\n  type: optimise\n"
        "  speed_range_rpm: [3000, 4800]\n"
        "  variables:\n    - {name: supports.s2.sfd.C, lower: 3.0e-5, upper: 1.0e-4}\n"
        "  objective: [force_s2]\n"
    )
    args = ["run", str(study), "--out", str(tmp_path / "res")] if command == "run" else []
    assert main(args or ["check", str(study)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    assert err.startswith(f"error: {tmp_path / 'tabulated.yaml'}: supports.s1.speed_rpm: k_vv ")
    assert "constant coefficients" in err and "one value" in err
    assert not (tmp_path / "res").exists()  # found before any case ran


def _run_analysis(tmp_path, limit, max_iter):
    from rotordesign.analyses.base import AnalysisContext
    from rotordesign.analyses.optimise import Options, run
    from rotordesign.analyses.optimise import Variable as OptVariable

    log = []
    ctx = AnalysisContext(load_model(MODEL), tmp_path, progress=log.append, figures=False,
                          nodes=("d2", "s2"))  # fmt: skip
    opts = Options(
        variables=(
            OptVariable("supports.s2.sfd.C", 3e-5, 1e-4),
            OptVariable("supports.s2.position", 0.55, 0.6),
        ),  # fmt: skip
        objective=("force_s2",),
        limits={"amplitude_d2": limit},
        speed_range_rpm=(3000.0, 4800.0),
        n_harmonics=1,
        max_iter=max_iter,
        verify_newmark=False,
    )
    return run(ctx, opts), log


def test_variable_ipopt_left_just_inside_its_bound_is_on_it(tmp_path):
    """Ipopt (an interior point method) stops just inside an active bound: here the position of
    s2 at 1.7e-6 of its range above 0.55 m (a trial user's at 2.3e-6), which the old test
    (1e-6 of the range) did not call a bound. Reference: Ipopt's own multiplier of that bound
    (non-zero: the bound is active) and the variable's slack against Ipopt's tol (1e-5)."""
    summary, log = _run_analysis(tmp_path, 40e-6, 25)
    assert summary["at_bounds"] == ["supports.s2.position"]
    assert summary["ipopt_status"] == "Solve_Succeeded" and summary["passed"]
    (b,) = summary["bounds_active"]
    assert b["bound"] == "lower" and 1e-6 < b["slack_of_range"] < 1e-5 and b["multiplier"] > 1e-3
    assert "the bound is active, the optimum would go further" in b["note"]
    assert any("ended on its lower bound 0.5500 m" in line for line in log)
    # the optimum in engineer units: the clearance in µm, the position in m
    (line,) = [s for s in log if s.startswith("optimise: optimum ")]
    assert re.search(r"supports\.s2\.sfd\.C = \d+\.\d+ µm, supports\.s2\.position = 0\.5500 m",
                     line)  # fmt: skip


def test_infeasible_optimum_is_a_fail_with_its_reason(tmp_path):
    """An unreachable orbit limit (5 µm; the optimum reaches 18 µm): the case stays ``done``
    (a result, as an api684 FAIL), but its summary says FAIL with why, in the study table's
    verdict column and its printed line. Reference: the optimum's own peak against the limit."""
    from rotordesign.study.summary import case_row, format_rows

    summary, log = _run_analysis(tmp_path, 5e-6, 4)
    assert not summary["feasible"] and summary["passed"] is False
    peak = summary["peaks_at_optimum"]["amplitude_d2"]["value"]
    assert peak > 5e-6
    assert summary["verdict"] == f"INFEASIBLE (amplitude_d2 {peak * 1e6:.4g} µm > limit 5 µm)"
    assert log[-1] == f"optimise: FAIL: {summary['verdict']}"
    row = case_row("base", {}, {"status": "done", "summary": summary})
    assert row["verdict"] == f"FAIL ({summary['verdict']})"
    assert format_rows([row])[0].startswith(f"base: done; FAIL ({summary['verdict']}); optimum ")


def test_an_infeasible_optimum_says_so_in_the_study_summary():
    """The study table and its printed line carry the optimiser's verdict with its reason and
    the optimum (a new user's infeasible run read 'done' with neither). Reference: the summary
    fields the optimise analysis writes (``passed``, ``verdict``, ``optimum_text``)."""
    from rotordesign.study.summary import case_row, format_rows

    summary = {"passed": False, "verdict": "INFEASIBLE (amplitude_imp2 5.97 µm > limit 3 µm)",
               "optimum_text": "support2.sfd.C = 94.4 µm"}  # fmt: skip
    row = case_row("base", {}, {"status": "done", "summary": summary})
    assert row["verdict"] == "FAIL (INFEASIBLE (amplitude_imp2 5.97 µm > limit 3 µm))"
    line = format_rows([row])[0]
    assert "FAIL (INFEASIBLE" in line and "optimum support2.sfd.C = 94.4 µm" in line
    ok = case_row("base", {}, {"status": "done", "summary": {**summary, "passed": True}})
    assert ok["verdict"] == "PASS"


def assert_peak_gradient(ev, p, peak, steps=(1e-8, 1e-5)) -> None:
    """The peak's gradient against central differences of the re-traced, re-refined peak
    (step ``steps[i]`` in variable i: C in m, a position in m)."""
    for i, h in enumerate(steps):
        dp = np.zeros(len(p))
        dp[i] = h
        fd = (ev.evaluate(p + dp, False).top("amplitude_d2").value
              - ev.evaluate(p - dp, False).top("amplitude_d2").value) / (2 * h)  # fmt: skip
        assert peak.gradient[i] == pytest.approx(fd, rel=1e-4)
