"""HB on a Jeffcott rotor with a π-film SFD and centring spring, and on linear systems.

References: the circular-orbit analysis of the SFD (closed-form F_r, F_t on a circular
synchronous orbit give one scalar equation in ε), a direct complex frequency-domain solve of the
full linear model, central finite differences for the Jacobians, and Newmark runs.
"""

import re
from pathlib import Path

import casadi as ca
import numpy as np
import pytest
from scipy.optimize import brentq, fsolve

import rotordesign.hb.receptance as hbres
from rotordesign.forces import sfd_law
from rotordesign.hb import HarmonicBalance, frc, write_csv
from rotordesign.integrate.newmark import Newmark
from rotordesign.system import Excitation, ForceLaw, NonlinearElement, SecondOrderSystem

m, k, me = 10.0, 1.0e6, 2.0e-4
mu, R, L, C = 0.03, 0.025, 0.005, 1.0e-4
ks = mu * R * L**3 / C**2


def jeffcott(eps_c=C) -> SecondOrderSystem:
    sfd = NonlinearElement("sfd", sfd_law(), [mu, R, L, eps_c], np.eye(2))
    return SecondOrderSystem(
        m * np.eye(2), np.zeros((2, 2)), np.zeros((2, 2)), k * np.eye(2),
        Excitation(np.array([me, 0.0]), np.array([0.0, me]), power=2), (sfd,),
    )  # fmt: skip


def circular(eps, w):
    """|k − mΩ² + k_r + i c_t Ω| εC = meΩ², squared, with the circular-orbit SFD coefficients
    k_r = −F_r/e = 2k_s εΩ/(C(1−ε²)²) and c_t Ω = −F_t/e = πk_s Ω/(2C(1−ε²)^1.5)."""
    kr = 2 * ks * eps * w / (C * (1 - eps**2) ** 2)
    ct = np.pi * ks * w / (2 * C * (1 - eps**2) ** 1.5)
    return ((k - m * w * w + kr) ** 2 + ct**2) * (eps * C) ** 2 - (me * w * w) ** 2


def circular_roots(w):
    e = np.linspace(1e-6, 0.999, 20001)
    g = circular(e, w)
    idx = np.nonzero(np.sign(g[:-1]) != np.sign(g[1:]))[0]
    return [brentq(circular, e[i], e[i + 1], args=(w,), xtol=1e-16, rtol=1e-15) for i in idx]


def reference_folds():
    """Folds of the scalar equation: g = ∂g/∂ε = 0, started where the root count changes."""
    ws = np.arange(300.0, 600.0, 1.0)
    counts = [len(circular_roots(w)) for w in ws]
    out = []
    for i in np.nonzero(np.diff(counts))[0]:
        three = ws[i] if counts[i] == 3 else ws[i + 1]
        r = sorted(circular_roots(three))
        e0 = 0.5 * (r[0] + r[1]) if three == ws[i + 1] else 0.5 * (r[1] + r[2])

        def eqs(z):
            d = 1e-7
            return [circular(z[0], z[1]) / (me * z[1] ** 2) ** 2,
                    (circular(z[0] + d, z[1]) - circular(z[0] - d, z[1])) / (2 * d)
                    / (me * z[1] ** 2) ** 2]  # fmt: skip

        out.append(tuple(fsolve(eqs, [e0, 0.5 * (ws[i] + ws[i + 1])], xtol=1e-14)))
    return out


@pytest.fixture(scope="module")
def branch():
    system = jeffcott()
    hb = HarmonicBalance(system, 1, 16)
    return hb, frc(system, (200.0, 700.0), {"disk": np.eye(2)}, hb=hb, stability="segments")


def test_docs_example(tmp_path, monkeypatch):
    """The Jeffcott example in docs/hb.md runs as written."""
    text = (Path(__file__).parents[1] / "docs" / "hb.md").read_text()
    code = re.findall(r"```python\n(.*?)```", text, re.S)[0]
    monkeypatch.chdir(tmp_path)
    exec(compile(code, "docs/hb.md", "exec"), {})
    assert (tmp_path / "jeffcott_frc.csv").read_text().count("\n") > 20


def test_folds_and_amplitudes_match_circular_orbit_analysis(branch):
    hb, r = branch
    ref = sorted(reference_folds(), key=lambda z: z[1])
    got = sorted(r.folds, key=lambda f: f.speed)
    assert len(ref) == len(got) == 2
    for f, (eps, w) in zip(got, ref, strict=True):
        assert abs(f.speed / w - 1) < 1e-6
        assert abs(f.amplitude / (eps * C) - 1) < 1e-5  # ε at a fold is O(√tol) sensitive
    w = 440.0  # inside the bistable band: three solutions
    roots = sorted(circular_roots(w))
    assert len(roots) == 3
    amps = []
    for j in range(len(r.speeds) - 1):
        if (r.speeds[j] - w) * (r.speeds[j + 1] - w) <= 0:
            x = hb.solve(w, r.states[j])
            amps.append(np.hypot(*hb.local_orbit(x)[0]))
    assert np.allclose(sorted(amps), np.array(roots) * C, rtol=1e-9)
    assert np.allclose(r.eps[:, 0], r.amplitudes[:, 0] / C, rtol=1e-9)  # ε = e/C, circular
    # classified from the Floquet multipliers (independent of the tangent's sign change): a
    # real multiplier at +1, one unstable multiplier on the middle branch only
    bifs = [b for b in r.bifurcations if b.kind == "fold"]
    assert [b.speed for b in bifs] == [f.speed for f in r.folds]
    assert all(abs(b.multiplier - 1) < 1e-4 for b in bifs)
    assert sorted(b.unstable for b in bifs) == [(0, 1), (1, 0)]
    assert len(r.bifurcations) == 2  # nothing else on this branch


def test_fold_between_two_distant_floquet_points_is_located_on_the_branch():
    """Regression (both_support1_hb, k_bnl = 1e14, μ/1000, failed with "corrector failed while
    refining an event"): Floquet results at two points far apart with a fold between them
    (25 points before the first fold: stable; 10 after it, on the middle branch: one
    multiplier outside). The
    crossing used to be refined along hyperplanes normal to the tangent at the first point,
    which cannot follow the branch round the fold. Reference: the closed-form folds of the
    circular-orbit analysis; the bifurcations are the two folds, nothing else."""
    from rotordesign.bifurcations import find_bifurcations
    from rotordesign.continuation import Settings, trace
    from rotordesign.stability import floquet_model, point_stability

    system = jeffcott()
    hb = HarmonicBalance(system, 1, 16)
    branch = trace(hb, hb.solve(200.0), (200.0, 700.0), x_scale=1e-4, settings=Settings())
    first, second = sorted(f.index for f in branch.folds)
    pair = (first - 25, first + 10)  # 25 steps before the fold, 10 after it (middle branch)
    assert second > pair[1]  # this test's premise
    model = floquet_model(hb, 700.0)
    floquet = {i: point_stability(model, branch.x[i], branch.lam[i]) for i in pair}
    assert [floquet[i].n_unstable for i in pair] == [0, 1]
    found = find_bifurcations(hb, model, branch, floquet, 1e-4, Settings())
    assert [b.kind for b in found] == ["fold", "fold"]
    ref = sorted(w for _, w in reference_folds())
    assert np.allclose(sorted(b.speed for b in found), ref, rtol=1e-9)


def test_middle_branch_unstable_and_newmark_agrees(branch):
    hb, r = branch
    lo, hi = sorted(f.index for f in r.folds)
    assert r.stable[:lo].all() and r.stable[hi + 1 :].all() and not r.stable[lo : hi + 1].any()
    w, nm = 440.0, Newmark()
    sols = []
    for j in range(len(r.speeds) - 1):
        if (r.speeds[j] - w) * (r.speeds[j + 1] - w) <= 0:
            sols.append((hb.solve(w, r.states[j]), bool(r.stable[j])))
    stable_amps = [np.hypot(*hb.local_orbit(x)[0]) for x, s in sols if s]
    dt = 2 * np.pi / w / 96
    for x, stable in sols:
        coef = x.reshape(3, 2)
        q0, v0 = 1.01 * (coef[0] + coef[1]), w * coef[2]
        state = nm.init(jeffcott(), w, q0, v0)
        state, _ = nm.march(state, dt, 96 * 60)
        _, y = nm.march(state, dt, 96, np.eye(2))
        a_nm, a_hb = np.hypot(y[:, 0], y[:, 1]).max(), np.hypot(*hb.local_orbit(x)[0])
        if stable:
            assert abs(a_nm / a_hb - 1) < 5e-3
        else:  # it leaves: lands on a stable solution, far from where it started
            nearest = min(stable_amps, key=lambda a: abs(a - a_nm))
            assert abs(a_nm / nearest - 1) < 5e-3
            assert abs(a_nm - a_hb) > 0.5 * abs(nearest - a_hb)


def test_eps_limit_stops_the_branch_with_a_clear_message():
    r = frc(jeffcott(), (200.0, 700.0), {"disk": np.eye(2)}, n_harmonics=1, n_time=16,
            stability="none", eps_limit=0.5)  # fmt: skip
    assert r.status == "STOPPED"
    assert "sfd" in r.message and "ε" in r.message and "rpm" in r.message
    assert r.eps.max() < 0.5


def test_jacobians_match_finite_differences():
    """∂R/∂x, ∂R/∂Ω, ∂R/∂C (AD) and ∂R/∂k (linear design variable) vs central differences."""
    system = jeffcott()
    hb = HarmonicBalance(system, 3)
    rng = np.random.default_rng(1)
    x, w = 3e-5 * rng.standard_normal(hb.n_unknowns), 420.0
    Rv, J, Jw = hb.residual(x, w)
    d = 1e-10
    Jfd = np.column_stack(
        [(hb.residual(x + d * e, w)[0] - hb.residual(x - d * e, w)[0]) / (2 * d)
         for e in np.eye(x.size)]
    )  # fmt: skip
    assert np.abs(J - Jfd).max() < 1e-6 * np.abs(J).max()
    dw = 1e-4
    Jw_fd = (hb.residual(x, w + dw)[0] - hb.residual(x, w - dw)[0]) / (2 * dw)
    assert np.abs(Jw - Jw_fd).max() < 1e-6 * np.abs(Jw).max()
    i = hb.param_index("sfd", "C")
    P = hb.params.copy()
    dC = 1e-10
    P[i] += dC
    Rp = hb.residual(x, w, P)[0]
    P[i] -= 2 * dC
    Rm = hb.residual(x, w, P)[0]
    Jp = hb.param_jacobian(x, w)[:, i]
    assert np.abs(Jp - (Rp - Rm) / (2 * dC)).max() < 1e-6 * np.abs(Jp).max()
    dk = 1.0
    lin = lambda kk: HarmonicBalance(  # noqa: E731
        SecondOrderSystem(system.M, system.C, system.G, kk * np.eye(2), system.excitation,
                          system.nonlinear), 3)  # fmt: skip
    Jk_fd = (lin(k + dk).residual(x, w)[0] - lin(k - dk).residual(x, w)[0]) / (2 * dk)
    Jk = hb.linear_jacobian(x, w, dK=np.eye(2))
    assert np.abs(Jk - Jk_fd).max() < 1e-6 * np.abs(Jk).max()


def _linear_chain(n=8):
    K = 2e5 * (2 * np.eye(n) - np.eye(n, k=1) - np.eye(n, k=-1))
    G = 0.3 * (np.eye(n, k=1) - np.eye(n, k=-1))
    M, Cd = np.diag(np.linspace(1.0, 2.0, n)), 1e-4 * K + 0.5 * np.eye(n)
    u, v, p = ca.SX.sym("u", 2), ca.SX.sym("v", 2), ca.SX.sym("p", 2)
    law = ForceLaw("spring_damper", ca.Function("f", [u, v, p], [-p[0] * u - p[1] * v]),
                   ("k", "c"))  # fmt: skip
    B = np.zeros((n, 2))
    B[2, 0], B[5, 1], B[6, 1] = 1.0, 0.6, 0.4  # an interpolated placement, like shape functions
    fc, fs = np.zeros(n), np.zeros(n)
    fc[n - 1], fs[n - 2] = 1e-4, 2e-4
    el = NonlinearElement("sd", law, [3e4, 40.0], B)
    return SecondOrderSystem(M, Cd, G, K, Excitation(fc, fs, power=2), (el,)), B


@pytest.mark.parametrize("solver", ["dense", "banded", "superlu"])
def test_linear_system_equals_frequency_domain_response(solver, monkeypatch):
    """A linear element treated as 'nonlinear' by HB + condensation + AFT + recovery equals the
    direct complex solve of the full model with that element in K and C (1e-10); the other
    harmonics vanish. Run on each receptance path: dense, LAPACK banded and SuperLU."""
    monkeypatch.setattr(hbres, "DENSE_LIMIT", 60 if solver == "dense" else 0)
    monkeypatch.setattr(hbres, "BAND_LIMIT", 1.0 if solver == "banded" else 0.0)
    system, B = _linear_chain()
    hb = HarmonicBalance(system, 3)
    n = system.n_dof
    Kf = system.K + 3e4 * B @ B.T
    Cf = system.C + 40.0 * B @ B.T
    for w in (50.0, 300.0, 700.0):
        x = hb.solve(w)
        Q = hb.response(x, w, np.eye(n))
        fc, fs = system.excitation.amplitude(w)
        Qref = np.linalg.solve(Kf - w * w * system.M + 1j * w * (Cf + w * system.G), fc - 1j * fs)
        assert np.abs(Q[1] - Qref).max() < 1e-10 * np.abs(Qref).max()
        assert np.abs(Q[[0, 2, 3]]).max() < 1e-12 * np.abs(Qref).max()


def test_csv_has_the_documented_columns(branch, tmp_path):
    _, r = branch
    text = write_csv(r, tmp_path / "frc.csv").read_text().splitlines()
    head = "speed_rpm,speed_hz,amplitude_disk_m,eps_sfd,stable,fold"
    head += ",floquet_max_abs,floquet_unstable"
    assert text[0] == head
    assert len(text) == len(r.speeds) + 1
    assert sum("jump" in line for line in text) == 2


def test_fold_boundary_in_clearance_turns_at_the_circular_orbit_isola_point(branch):
    """Fold continuation in the SFD clearance C. For this Jeffcott rotor the fold curve turns in
    C where the circular-orbit curve g(ε, Ω) = 0 is singular, g = ∂g/∂ε = ∂g/∂Ω = 0 (an isola of
    large orbits detaches below that C; no cusp): solved here by fsolve from a rounded start,
    with k_s = μRL³/C² a function of C."""
    from rotordesign.analyses.hb_response import fold_boundary
    from rotordesign.continuation import Settings

    hb, r = branch
    curve = fold_boundary(
        hb, r, "sfd", "C", (C, 0.5 * C), settings=Settings(max_steps=40, step_max=0.1)
    )
    assert len(curve.turns) == 1
    c_turn, w_turn, kind = curve.turns[0]
    assert kind == "isola"
    X = curve.turn_states[0]  # [c0 (2), a1 (2), b1 (2)]: circular radius √(a1_v² + b1_v²)
    eps_hb = np.hypot(X[2], X[4]) / c_turn

    def g(eps, w, c):
        k_s = mu * R * L**3 / c**2
        kr = 2 * k_s * eps * w / (c * (1 - eps**2) ** 2)
        ct = np.pi * k_s * w / (2 * c * (1 - eps**2) ** 1.5)
        return (((k - m * w * w + kr) ** 2 + ct**2) * (eps * c) ** 2) / (me * w * w) ** 2 - 1

    def eqs(z):
        eps, w, c = z[0], z[1] * 1e3, z[2] * 1e-5
        de, dw = 1e-6, 1e-3
        return [g(eps, w, c), (g(eps + de, w, c) - g(eps - de, w, c)) / (2 * de),
                (g(eps, w + dw, c) - g(eps, w - dw, c)) / (2 * dw)]  # fmt: skip

    start = [round(eps_hb, 2), round(w_turn, -1) / 1e3, round(c_turn, 7) / 1e-5]
    eps_ref, w_ref, c_ref = fsolve(eqs, start, xtol=1e-14)
    assert abs(w_turn / (w_ref * 1e3) - 1) < 1e-6 and abs(c_turn / (c_ref * 1e-5) - 1) < 1e-6
    assert abs(eps_hb / eps_ref - 1) < 1e-5


def test_analysis_hb_end_to_end(tmp_path):
    """Analysis `hb` on the small test rotor with an SFD: CSV columns, figure, summary."""
    import json

    from rotordesign.analyses import get_analysis
    from rotordesign.analyses.base import AnalysisContext
    from rotordesign.model.yaml_io import load_model

    data = Path(__file__).parent / "data" / "good" / "small_rotor.yaml"
    sfd = {"mu": 0.03, "R": 0.025, "L": 0.005, "C": 5.0e-5}
    model = load_model(data, {"supports.left.sfd": sfd})
    mod = get_analysis("hb")
    opts = mod.Options(speed_range_rpm=(1500.0, 3500.0), n_harmonics=1)
    ctx = AnalysisContext(model, tmp_path, progress=lambda s: None, nodes=("left", "disk"))
    summary = mod.run(ctx, opts)
    json.dumps(summary)  # JSON-serialisable
    head = (tmp_path / "hb_frc.csv").read_text().splitlines()[0]
    assert head == ("speed_rpm,speed_hz,amplitude_left_m,amplitude_disk_m,eps_left.sfd,stable,fold"
                    ",floquet_max_abs,floquet_unstable")  # fmt: skip
    assert (tmp_path / "hb_frc.png").stat().st_size > 10_000
    assert summary["status"] == "COMPLETED" and summary["n_points"] > 10
    assert 0 < summary["eps_max"]["left.sfd"] < 1
    bif = (tmp_path / "hb_bifurcations.csv").read_text().splitlines()
    assert bif[0] == (
        "branch,kind,speed_rpm,speed_hz,amplitude_left_m,amplitude_disk_m,multiplier_re,"
        "multiplier_im,multiplier_abs,rotation,secondary_hz,unstable_before,unstable_after,index"
    )
    assert len(bif) - 1 == len(summary["bifurcations"])  # none here: every point is stable
    with pytest.raises(ValueError):
        mod.Options(stability="sometimes")


PAPER = Path(__file__).parents[1] / "studies" / "paper_rotor.yaml"


@pytest.mark.skipif(not PAPER.exists(), reason="paper rotor model not present")
def test_paper_rotor_hb_matches_newmark_steady_states():
    """Paper rotor, SFD at support 1 (C = 5.45e-5 m): HB amplitudes at the three supports agree
    with Newmark steady states (rotordesign.integrate, 128 steps/rev) within 1 % at 5 speeds."""
    from _rotors import assert_hb_matches_newmark

    from rotordesign.model.assembly import assemble, rotor_system
    from rotordesign.model.yaml_io import load_model

    sfd = {"mu": 0.02976, "R": 0.025, "L": 0.005, "C": 5.45e-5}
    model = load_model(PAPER, {"supports.support1.sfd": sfd})
    rotor = assemble(model)
    system = rotor_system(model, rotor)
    names = ("support1", "support2", "support3")
    assert_hb_matches_newmark(system, rotor, names, (2100.0, 2700.0, 3300.0, 3900.0, 4600.0), 3)


def _small_rotor_hb(tmp_path, **options):
    from rotordesign.analyses import get_analysis
    from rotordesign.analyses.base import AnalysisContext
    from rotordesign.model.yaml_io import load_model

    data = Path(__file__).parent / "data" / "good" / "small_rotor.yaml"
    sfd = {"mu": 0.03, "R": 0.025, "L": 0.005, "C": 5.0e-5}
    model = load_model(data, {"supports.left.sfd": sfd})
    mod = get_analysis("hb")
    opts = mod.Options(speed_range_rpm=(1500.0, 3500.0), n_harmonics=1, **options)
    ctx = AnalysisContext(model, tmp_path, progress=lambda s: None, nodes=("left",), figures=False)
    return mod, ctx, opts


def test_stability_none_is_not_evaluated_and_peaks_use_all_points(tmp_path):
    """Review defect 3: with ``stability: none`` every point was labelled unstable, so the peaks
    were taken over no points (peaks.csv NaN, summary peak −inf). Now stability is 'not
    evaluated': empty CSV column, peaks over all points (reference: the branch maximum), said so."""
    import json

    from rotordesign.hb.frc import read_csv

    mod, ctx, opts = _small_rotor_hb(tmp_path, stability="none")
    summary = mod.run(ctx, opts)
    back = read_csv(tmp_path / "hb_frc.csv")
    assert not back.stability_evaluated
    rows = (tmp_path / "hb_frc.csv").read_text().splitlines()[1:]
    assert all(r.split(",")[-2] == "" for r in rows)
    peak = summary["peak_stable"]["left"]
    sampled = back.amplitude("left").max()  # the parabola through the top samples refines it
    assert sampled * (1 - 1e-9) <= peak["amplitude_m"] < sampled * (1 + 1e-3)  # CSV: 10 digits
    assert not summary["stability_evaluated"] and "not evaluated" in summary["peaks_over"]
    (p1,) = summary["peaks_vs_linear"]
    assert not p1["stable_only"] and np.isfinite(p1["amplitude_m"])
    # issue 13 item 9: the two said 4499.19 and 4499.09 rpm for one peak (sampled vs refined)
    assert (p1["rpm"], p1["amplitude_m"]) == (peak["rpm"], peak["amplitude_m"])
    assert summary["peak"]["left"] == {"amplitude_m": peak["amplitude_m"], "rpm": peak["rpm"]}
    assert back.speeds.min() * 30 / np.pi < peak["rpm"] < back.speeds.max() * 30 / np.pi
    json.dumps(summary, allow_nan=False)


def test_truncated_branch_fails_the_case_with_the_reason(tmp_path, monkeypatch):
    """Review defect 4: a branch cut short by the continuation (here MAX_STEPS) was a 'done' case
    whose peaks came from the cut branch. Now BranchIncomplete (a RuntimeError) says where and
    why; the partial CSV is kept for diagnosis."""
    from functools import partial

    import rotordesign.analyses.hb_response as hbr
    from rotordesign.continuation import Settings

    monkeypatch.setattr(hbr, "Settings", partial(Settings, max_steps=30))
    mod, ctx, opts = _small_rotor_hb(tmp_path, stability="none")
    with pytest.raises(hbr.BranchIncomplete, match=r"stopped at \d+ rpm .*max_steps") as err:
        mod.run(ctx, opts)
    assert isinstance(err.value, RuntimeError)
    assert len((tmp_path / "hb_frc.csv").read_text().splitlines()) == 31


def test_eps_limit_stop_is_a_reported_result_not_a_failure(tmp_path):
    """An ε-limit stop is a legitimate end (review defect 4): the case gives a summary that says
    it is incomplete, where it stopped and why; every point is within the limit (defect 2)."""
    mod, ctx, opts = _small_rotor_hb(tmp_path, stability="none", eps_limit=0.5)
    summary = mod.run(ctx, opts)
    assert summary["status"] == "STOPPED" and not summary["complete"]
    assert "ε" in summary["message"] and summary["eps_max"]["left.sfd"] < 0.5
    assert summary["speed_range_traced_rpm"][1] < 3500.0
    # issue 13 item 3: the message named only the rejected point beyond the branch's end
    # (5137.3 rpm against speed_range_traced_rpm 5114); reference: the CSV's last row
    last = (tmp_path / "hb_frc.csv").read_text().splitlines()[-1].split(",")
    end = summary["speed_range_traced_rpm"][1]
    assert float(last[0]) == pytest.approx(end, abs=1e-6)
    assert f"the branch ends at {end:.1f} rpm" in summary["message"]
    assert summary["validity_limit"] == summary["message"]  # the study records it "stopped"


def test_continuation_failures_speak_rpm(tmp_path, monkeypatch):
    """Issue 13 item 7: an HB failure said `corrector failed near λ = 455.283` (rad/s) inside an
    rpm message. The engine is generic (λ is any parameter), so the problem names it: HB says
    rpm. Reference: the stop speed of the same message, 1500 rpm (a corrector allowed no
    iteration fails at once). Without a name the engine still says λ."""
    from functools import partial

    import rotordesign.analyses.hb_response as hbr
    from rotordesign.continuation import Settings
    from rotordesign.continuation.arclength import newton_fixed

    monkeypatch.setattr(hbr, "Settings", partial(Settings, max_iter=0))
    mod, ctx, opts = _small_rotor_hb(tmp_path, stability="none")
    with pytest.raises(hbr.BranchIncomplete) as err:
        mod.run(ctx, opts)
    message = str(err.value)
    assert "stopped at 1500 rpm" in message and "corrector failed near 1500.0 rpm" in message
    assert "λ" not in message

    class Bare:  # a residual with no root, and no name for its parameter
        def residual(self, x, lam):
            return np.array([x[0] ** 2 + 1.0]), np.array([[2 * x[0] + 1e-3]]), np.zeros(1)

    with pytest.raises(RuntimeError, match=r"Newton at λ = 2 failed"):
        newton_fixed(Bare(), np.zeros(1), 2.0, max_iter=3)
    hb = HarmonicBalance(jeffcott(), 1)
    with pytest.raises(RuntimeError, match=r"Newton at 1000.0 rpm failed"):
        newton_fixed(hb, np.full(hb.n_unknowns, np.nan), 1000.0 / 30 * np.pi, max_iter=2)
