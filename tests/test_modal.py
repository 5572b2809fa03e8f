"""Modal analysis against independent references: beam theory, closed forms, other solvers."""

from __future__ import annotations

import numpy as np
import pytest

from rotordesign.analyses import eigen, modal
from rotordesign.model.assembly import assemble
from rotordesign.model.config import (
    Damping,
    Material,
    MeshControl,
    PointMass,
    RotorModel,
    ShaftSection,
    Support,
)

E, RHO, L = 2.1e11, 7850.0, 1.0
STEEL = Material(E, RHO)
TWO_PI = 2 * np.pi
NO_DAMPING = Damping()


def beam(radius: float, n_el: int, supports=(), masses=(), material=STEEL, **kw) -> RotorModel:
    return RotorModel(
        "beam",
        (ShaftSection(L, radius, material=material),),
        tuple(supports),
        tuple(masses),
        mesh=MeshControl(L / n_el, 1e-9),
        **kw,
    )


def euler_bernoulli_hz(radius: float, beta_l) -> np.ndarray:
    A, I = np.pi * radius**2, np.pi * radius**4 / 4
    return np.asarray(beta_l) ** 2 * np.sqrt(E * I / (RHO * A * L**4)) / TWO_PI


def distinct_hz(modes) -> np.ndarray:
    """Frequencies of a non-spinning isotropic rotor, each pair taken once."""
    hz = np.array([m.hz for m in modes])
    assert np.allclose(hz[0::2], hz[1::2], rtol=1e-9)
    return hz[0::2]


# roots of the Euler–Bernoulli characteristic equations (Blevins, Table 8-1)
FREE_FREE = [4.730040745, 7.853204624, 10.99560784, 14.13716549]  # cos βL cosh βL = 1
CANTILEVER = [1.875104069, 4.694091133, 7.854757438, 10.99554073]  # cos βL cosh βL = −1
# slender beam: rotary inertia (in the assembly) shifts mode 4 by ≈ (β₄ r)²/2 ≈ 6e-6, r = R/2
SLENDER = 0.0005


@pytest.mark.parametrize(("case", "beta_l"), [("free-free", FREE_FREE), ("cantilever", CANTILEVER)])
def test_beam_frequencies_converge_to_euler_bernoulli(case, beta_l):
    """Reference: analytic Euler–Bernoulli frequencies; error shrinks with h, < 0.1 % at 16."""
    reference = euler_bernoulli_hz(SLENDER, beta_l)
    errors = []
    for n_el in (4, 8, 16):
        rotor = assemble(beam(SLENDER, n_el))
        clamped = [0, 1, 2, 3] if case == "cantilever" else []
        modes = modal.natural_frequencies(rotor, 0.0, 8, constrained=clamped)
        errors.append(np.abs(distinct_hz(modes) / reference - 1))
    errors = np.array(errors)
    floor = 1e-6  # rotary-inertia + rounding floor: below it "shrinking" is not measurable
    assert np.all((errors[1:] < errors[:-1]) | (errors[1:] < floor)), errors
    assert errors[-1].max() < 1e-3, errors


def test_pinned_beam_matches_rayleigh_beam_with_fourth_order_convergence():
    """Reference: the exact pinned–pinned Rayleigh-beam frequencies (sin modes),
    ω² = (EI/ρA) β⁴ / (1 + r²β²), β = kπ/L — a thick beam, so rotary inertia matters (> 0.3 %
    from Euler–Bernoulli) and the Hermite element's h⁴ eigenvalue convergence is visible."""
    R = 0.05
    A, I = np.pi * R**2, np.pi * R**4 / 4
    beta = np.arange(1, 5) * np.pi / L
    rayleigh = np.sqrt(E * I / (RHO * A) * beta**4 / (1 + I / A * beta**2)) / TWO_PI
    errs = []
    for n_el in (8, 16):
        rotor = assemble(beam(R, n_el))
        end = 4 * n_el
        modes = modal.natural_frequencies(rotor, 0.0, 8, constrained=[0, 1, end, end + 1])
        hz = distinct_hz(modes)
        errs.append(np.abs(hz / rayleigh - 1))
    assert errs[-1].max() < 1e-3
    rate = np.log2(errs[0] / errs[1])
    assert np.all((rate > 3.8) & (rate < 4.2)), rate
    assert np.all(np.abs(hz / euler_bernoulli_hz(R, beta * L) - 1) > 3e-3)  # rotary inertia on


def small_rotor(damping: Damping = NO_DAMPING, J_d: float = 0.05, J_p: float = 0.08):
    return RotorModel(
        "small",
        (ShaftSection(0.4, 0.012, material=STEEL), ShaftSection(0.4, 0.015, material=STEEL)),
        (Support("a", 0.02, 2e6), Support("b", 0.78, 5e6)),
        (PointMass("d1", 0.3, 8.0, J_d, J_p), PointMass("d2", 0.65, 3.0, 0.01, 0.015)),
        damping=damping,
        mesh=MeshControl(0.05),
    )


def test_isotropic_rotor_frequencies_double_at_rest():
    """Reference: the full first-order eigenproblem of the 2n system, solved without the
    v/w plane split — every frequency of an isotropic rotor at Ω = 0 appears twice."""
    rotor = assemble(small_rotor(Damping("rayleigh", 1.0, 1e-5)))
    lam, _ = eigen.dense_modes(rotor.M, rotor.C, rotor.K)
    lam = np.sort(lam[lam.imag > 1e-6 * abs(lam)].imag)[:12] / TWO_PI  # not the overdamped
    np.testing.assert_allclose(lam[0::2], lam[1::2], rtol=1e-8)
    modes = modal.natural_frequencies(rotor, 0.0, 12)
    np.testing.assert_allclose([m.hz for m in modes], lam, rtol=1e-8)
    # the pair is returned as its forward and backward circular combinations
    pairs = zip(modes[0::2], modes[1::2], strict=True)
    assert all({a.whirl, b.whirl} == {"forward", "backward"} for a, b in pairs)


def test_sparse_and_dense_solvers_agree_on_a_spinning_damped_rotor():
    """Reference: LAPACK on the dense 2n problem vs ARPACK shift-invert (two algorithms)."""
    rotor = assemble(small_rotor(Damping("rayleigh", 2.0, 2e-5)))
    dense = modal.natural_frequencies(rotor, 900.0, 8, method="dense")
    sparse = modal.natural_frequencies(rotor, 900.0, 8, method="sparse")
    for a, b in zip(dense, sparse, strict=True):
        assert a.eigenvalue == pytest.approx(b.eigenvalue, rel=1e-9)
        assert a.whirl == b.whirl
        assert eigen.mac(a.shape, b.shape) > 1 - 1e-9


# --- gyroscopics: a rigid disk at mid-span of a massless pinned–pinned shaft ---------------------
R_SHAFT, M_DISK, JD, JP = 0.01, 5.0, 0.05, 0.03
I_SHAFT = np.pi * R_SHAFT**4 / 4
K_TRANS, K_TILT = 48 * E * I_SHAFT / L**3, 12 * E * I_SHAFT / L  # at mid-span of the span L
NEAR_MASSLESS = Material(E, 1e-3)  # shaft mass 3e-7 kg against a 5 kg disk


def disk_rotor(damping: Damping = NO_DAMPING):
    model = beam(
        R_SHAFT, 2, masses=[PointMass("disk", L / 2, M_DISK, JD, JP)], material=NEAR_MASSLESS,
        damping=damping,
    )  # fmt: skip
    return assemble(model), [0, 1, 8, 9]  # pinned ends (v, w of nodes 0 and 2)


def tilt_hz(speed: float, sign: int) -> float:
    """Roots of J_d ω² ∓ J_p Ω ω − k_θ = 0: forward (+) and backward (−) tilt whirl."""
    return (sign * JP * speed + np.sqrt((JP * speed) ** 2 + 4 * JD * K_TILT)) / (2 * JD) / TWO_PI


def test_disk_tilt_whirl_matches_closed_form_and_gyroscopic_sign():
    """Reference: closed-form whirl of a rigid disk on a massless shaft (SPEC §1 sign check):
    the forward (v → w) tilt branch rises with Ω, the backward one falls, bounce stays put."""
    rotor, pinned = disk_rotor()
    for speed in (0.0, 400.0, 1500.0):
        modes = modal.natural_frequencies(rotor, speed, 4, method="sparse", constrained=pinned)
        by = {}
        for m in modes:
            by.setdefault(m.whirl, []).append(m.hz)
        bounce = np.sqrt(K_TRANS / M_DISK) / TWO_PI
        assert sorted([modes[0].hz, modes[1].hz]) == pytest.approx([bounce] * 2, rel=1e-6)
        tilt = modes[2:]
        fwd = [m.hz for m in tilt if m.whirl == "forward"]
        bwd = [m.hz for m in tilt if m.whirl == "backward"]
        assert fwd == pytest.approx([tilt_hz(speed, +1)], rel=1e-6)
        assert bwd == pytest.approx([tilt_hz(speed, -1)], rel=1e-6)
    assert tilt_hz(1500.0, +1) > tilt_hz(0.0, +1) > tilt_hz(1500.0, -1)


def test_critical_speeds_of_the_disk_rotor_match_closed_form():
    """Reference: forward synchronous whirl, ω = Ω: bounce Ω² = k/m and tilt
    Ω² = k_θ/(J_d − J_p); the backward tilt crossing Ω² = k_θ/(J_d + J_p) must be left out."""
    # pinned by stiff supports (critical_speeds takes a whole rotor, no constraints)
    model = beam(
        R_SHAFT, 2, supports=[Support("l", 0.0, 1e14), Support("r", L, 1e14)],
        masses=[PointMass("disk", L / 2, M_DISK, JD, JP)], material=NEAR_MASSLESS,
    )  # fmt: skip
    expected = sorted([np.sqrt(K_TRANS / M_DISK), np.sqrt(K_TILT / (JD - JP))])
    backward = np.sqrt(K_TILT / (JD + JP))
    for damped in (False, True):
        crit = modal.critical_speeds(model, (0.0, 30000.0), n=5, damped=damped)
        got = [c.hz * TWO_PI for c in crit]
        assert got == pytest.approx(expected, rel=1e-5)  # support compliance ≈ k/1e14
        assert all(c.whirl == "forward" for c in crit)
        assert all(abs(g / backward - 1) > 0.01 for g in got)


def test_damped_critical_speeds_match_a_dense_campbell_grid():
    """Reference: the forward Campbell branches on a fine speed grid, crossing the 1× line
    located by linear interpolation of ω_k(Ω) − Ω (an independent route to the same root)."""
    model = small_rotor(Damping("rayleigh", 5.0, 5e-5), J_d=0.05, J_p=0.02)
    rotor = assemble(model)
    crit = modal.critical_speeds(rotor, (0.0, 20000.0), n=3)
    assert len(crit) == 3
    for c in crit:
        speeds = np.linspace(0.99, 1.01, 11) * c.rpm * TWO_PI / 60
        camp = modal.campbell(rotor, speeds, n_modes=10)
        hits = []
        for b, whirl in enumerate(camp.branch_whirl):
            g = camp.hz[:, b] * TWO_PI - speeds
            i = np.flatnonzero(np.sign(g[:-1]) != np.sign(g[1:]))
            if whirl == "forward" and len(i):
                i = i[0]
                hits.append(speeds[i] - g[i] * (speeds[i + 1] - speeds[i]) / (g[i + 1] - g[i]))
        assert min(abs(h / (c.hz * TWO_PI) - 1) for h in hits) < 1e-6
        assert c.damping_ratio > 0 and c.undamped_rpm != c.rpm


def test_campbell_tracks_branches_through_crossings_and_labels_whirl():
    """Reference: whirl physics — each tracked branch keeps one whirl label at every Ω > 0,
    forward branches of the disk-dominated modes rise and backward ones fall (SPEC §1)."""
    rotor = assemble(small_rotor(J_d=0.02, J_p=0.04))
    speeds = np.linspace(0.0, 3000.0, 31)
    camp = modal.campbell(rotor, speeds, n_modes=8)
    for b, label in enumerate(camp.branch_whirl):
        assert set(camp.whirl[1:, b]) == {label}
        slope = camp.hz[-1, b] - camp.hz[0, b]
        assert slope > 0 if label == "forward" else slope < 0
    assert camp.branch_whirl.count("forward") == 4


def test_campbell_analysis_writes_its_files_and_reports_the_closed_form_criticals(tmp_path):
    """Reference: the disk closed forms again, now through the study analysis `campbell`
    (CSV columns, figures, JSON summary)."""
    import csv
    import json

    from rotordesign.analyses import campbell
    from rotordesign.analyses.base import AnalysisContext

    model = beam(
        R_SHAFT, 2, supports=[Support("l", 0.0, 1e14), Support("r", L, 1e14)],
        masses=[PointMass("disk", L / 2, M_DISK, JD, JP)], material=NEAR_MASSLESS,
    )  # fmt: skip
    ctx = AnalysisContext(model, tmp_path, progress=lambda s: None)
    options = campbell.Options(
        speed_range_rpm=(0.0, 3000.0), n_speeds=7, n_modes=4, critical_range_rpm=(0.0, 12000.0)
    )
    summary = campbell.run(ctx, options)
    json.dumps(summary)  # serialisable
    expected = sorted([np.sqrt(K_TRANS / M_DISK), np.sqrt(K_TILT / (JD - JP))])
    got = [c["hz"] * TWO_PI for c in summary["critical_speeds"]]
    assert got == pytest.approx(expected, rel=1e-5)
    for name in ("campbell.csv", "critical_speeds.csv", "mode_shapes.csv"):
        assert (tmp_path / name).stat().st_size > 0
    assert (tmp_path / "campbell.png").exists() and (tmp_path / "mode_shapes.png").exists()
    with open(tmp_path / "campbell.csv") as f:
        rows = list(csv.reader(f))
    assert len(rows) == 8 and rows[0][0] == "rpm" and len(rows[0]) == 1 + 2 * 4
    assert sorted(summary["branch_whirl"]) == ["backward", "backward", "forward", "forward"]


def test_sparse_modes_are_deterministic():
    """Reference: the same inputs give bit-identical eigenpairs (issue 13 item 1: ARPACK's
    random start vector made results, and now and then success, vary from run to run)."""
    rotor = assemble(small_rotor(Damping("rayleigh", 1.0, 1e-5)))
    D = rotor.C + 300.0 * rotor.G
    first = eigen.sparse_modes(rotor.M, D, rotor.K, n_pairs=6)
    for _ in range(3):
        again = eigen.sparse_modes(rotor.M, D, rotor.K, n_pairs=6)
        np.testing.assert_array_equal(again[0], first[0])
        np.testing.assert_array_equal(again[1], first[1])


@pytest.mark.parametrize("error", [eigen.spla.ArpackError(-8), eigen.spla.ArpackError(-9999)])
def test_any_arpack_error_falls_back_to_the_dense_solver(monkeypatch, error):
    """Reference: the dense LAPACK solution of the same pencil (an ARPACK error other than
    no-convergence, e.g. -8 from its internal LAPACK call, used to escape as an exception)."""
    rotor, pinned = disk_rotor()

    def failing_eigs(*args, **kwargs):
        raise error

    expected = modal.natural_frequencies(rotor, 400.0, 4, method="dense", constrained=pinned)
    monkeypatch.setattr(eigen.spla, "eigs", failing_eigs)
    got = modal.natural_frequencies(rotor, 400.0, 4, method="sparse", constrained=pinned)
    assert [m.hz for m in got] == pytest.approx([m.hz for m in expected], rel=1e-12)
    assert [m.whirl for m in got] == [m.whirl for m in expected]


def test_campbell_summary_row_and_csv_carry_criticals_and_log_decs(tmp_path):
    """A Campbell study's summary.csv row and its printed line answer the linear design
    question (critical speeds with their log decrements), and critical_speeds.csv has each
    critical's log decrement (reference: δ = 2πζ/√(1 − ζ²) from the same row's ζ)."""
    import csv
    import json

    from rotordesign.analyses import campbell
    from rotordesign.analyses.base import AnalysisContext
    from rotordesign.study.summary import case_row, format_rows

    model = small_rotor(Damping("rayleigh", 1.0, 1e-5))
    ctx = AnalysisContext(model, tmp_path, progress=lambda s: None, figures=False)
    summary = campbell.run(ctx, campbell.Options(speed_range_rpm=(0.0, 30000.0), n_speeds=5))
    crit = summary["critical_speeds"]
    assert crit
    row = case_row("base", {}, {"status": "done", "summary": json.loads(json.dumps(summary))})
    assert row["critical_rpm"].split() == [f"{c['rpm']:.0f}" for c in crit]
    assert row["critical_log_dec"].split() == [f"{c['log_dec']:.3g}" for c in crit]
    assert float(row["min_log_dec"]) == pytest.approx(summary["min_log_dec"], rel=1e-5)
    line = format_rows([row])[0]
    assert f"critical speeds {row['critical_rpm'].split()[0]} rpm (δ " in line
    with open(tmp_path / "critical_speeds.csv") as f:
        table = list(csv.DictReader(f))
    for r in table:
        zeta = float(r["damping_ratio"])
        assert float(r["log_dec"]) == pytest.approx(2 * np.pi * zeta / np.sqrt(1 - zeta**2), 1e-5)


def test_campbell_with_an_operating_range_gives_separation_margins(tmp_path):
    """With ``operating_range_rpm`` each critical gets its API 684 separation margin (reference:
    the definitions by hand — % of the minimum operating speed below it, of the maximum above
    it — and the required margin at AF = π/δ from api_checks.required_margin); the figure
    shades the range; the summary row and line carry the margins."""
    import json
    import math

    from rotordesign.analyses import campbell
    from rotordesign.analyses.api_checks import required_margin
    from rotordesign.analyses.base import AnalysisContext
    from rotordesign.study.summary import case_row, format_rows

    model = small_rotor(Damping("rayleigh", 1.0, 1e-5))
    first = campbell.run(AnalysisContext(model, tmp_path / "a", lambda s: None, figures=False),
                         campbell.Options(speed_range_rpm=(0.0, 30000.0), n_speeds=5))  # fmt: skip
    n1 = first["critical_speeds"][0]["rpm"]
    operating = (1.1 * n1, 1.3 * n1)  # the first critical 1/1.1 below its minimum
    ctx = AnalysisContext(model, tmp_path / "b", lambda s: None)
    opts = campbell.Options(speed_range_rpm=(0.0, 30000.0), n_speeds=5,
                            operating_range_rpm=operating)  # fmt: skip
    summary = json.loads(json.dumps(campbell.run(ctx, opts)))
    m = summary["separation_margins"][0]
    delta = summary["critical_speeds"][0]["log_dec"]
    assert m["position"] == "below"
    assert m["margin_pct"] == pytest.approx(100 * (operating[0] - n1) / operating[0], rel=1e-9)
    assert m["af"] == pytest.approx(math.pi / delta, rel=1e-12)
    assert m["required_pct"] == pytest.approx(required_margin(math.pi / delta, True))
    assert m["passed"] == (m["margin_pct"] >= m["required_pct"])
    row = case_row("base", {}, {"status": "done", "summary": summary})
    assert row["separation_margin_pct"].split()[0] == f"{m['margin_pct']:.1f}"
    assert "SM " in format_rows([row])[0]
    assert (tmp_path / "b" / "campbell.png").exists()
    # the study table's verdict column: every critical's margin met (a ROSS user found the
    # PASS/FAIL lines in the log only)
    passed = all(x["passed"] for x in summary["separation_margins"])
    assert summary["passed"] is passed and row["verdict"] == ("PASS" if passed else "FAIL")
    assert "passed" not in first  # no operating range: nothing judged, no verdict
    with pytest.raises(ValueError):
        campbell.Options(operating_range_rpm=(9000.0, 8000.0))
