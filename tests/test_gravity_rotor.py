"""Gravity on FE rotors through the model files: the hb analysis' outputs for a loaded rotor,
HB against Newmark on the paper rotor with its weight, superposition for a centred damper, and
the model-file checks of the new keys (docs/sfd.md, docs/yaml.md)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from rotordesign.errors import InputError
from rotordesign.hb import HarmonicBalance, orbit_amplitude
from rotordesign.model.assembly import assemble, rotor_system
from rotordesign.model.yaml_io import load_model, model_from_mapping

DATA = Path(__file__).parent / "data" / "good" / "small_rotor.yaml"
PAPER = Path(__file__).parents[1] / "studies" / "paper_rotor.yaml"
SFD1 = {"mu": 0.02976, "R": 0.025, "L": 0.005, "C": 5.45e-5}
GRAVITY = {"g": 9.81, "direction_deg": -90}


def test_hb_analysis_of_a_loaded_rotor(tmp_path):
    """hb on the small rotor under gravity, its left SFD resting at ε₀ = 0.3: the CSV has the
    mean position and mean-ε columns, the summary ε at rest (0.3) and the lift range, the
    mean-position figure is drawn, and H = 1 is reported too small (a non-circular orbit: H = 3
    moves the amplitude by ~1 % there)."""
    from rotordesign.analyses import get_analysis
    from rotordesign.analyses.base import AnalysisContext

    sfd = {"mu": 0.03, "R": 0.025, "L": 0.005, "C": 5.0e-5, "rest": {"eccentricity": 0.3}}
    model = load_model(DATA, {"gravity": GRAVITY, "supports.left.sfd": sfd})
    mod = get_analysis("hb")
    lines = []
    for H in (1,):
        out = tmp_path / f"H{H}"
        ctx = AnalysisContext(model, out, progress=lines.append, nodes=("left", "disk"))
        opts = mod.Options(speed_range_rpm=(2500.0, 3500.0), n_harmonics=H, stability="none")
        summary = mod.run(ctx, opts)
        json.dumps(summary)
        head = (out / "hb_frc.csv").read_text().splitlines()[0].split(",")
        assert head[4:] == ["eps_left.sfd", "mean_v_left_m", "mean_w_left_m", "mean_v_disk_m",
                            "mean_w_disk_m", "eps_mean_left.sfd", "stable", "fold",
                            "floquet_max_abs", "floquet_unstable"]  # fmt: skip
        assert (out / "hb_mean_position.png").stat().st_size > 10_000
        assert summary["eps_rest"]["left.sfd"] == pytest.approx(0.3, rel=1e-9)
        lo, hi = summary["eps_mean_range"]["left.sfd"]
        assert 0 < lo <= hi < 0.3 + 1e-6  # the film lifts the journal at speed
        assert any("H = 1 is too small" in w for w in summary["warnings"]), summary["warnings"]
        assert summary["harmonic_truncation"]["check"]["n_harmonics"] == 3
    assert any("neglected harmonics" in line for line in lines)


@pytest.mark.skipif(not PAPER.exists(), reason="paper rotor model not present")
def test_paper_rotor_with_gravity_hb_matches_newmark():
    """Reference: Newmark steady states of the paper rotor with gravity, support-1 SFD resting
    at ε₀ = 0.4 (housing placed by the model), started from the response linearised about the
    static equilibrium: amplitudes about the mean at the three supports within 1 % and the mean
    journal position within 0.5 % of C of HB at H = 4, at the 1st and 3rd peaks."""
    from rotordesign.integrate import SteadyStateOptions, steady_state

    sfd = {**SFD1, "rest": {"eccentricity": 0.4}}
    model = load_model(PAPER, {"gravity": GRAVITY, "supports.support1.sfd": sfd})
    rotor = assemble(model)
    system = rotor_system(model, rotor)
    names = ("support1", "support2", "support3")
    outputs = np.hstack([rotor.support_placement(n) for n in names])
    hb = HarmonicBalance(system, 4)
    assert hb.about_mean
    for rpm in (2180.0, 4860.0):
        w = rpm * np.pi / 30
        x = hb.solve(w)
        ss = steady_state(system, w, outputs, options=SteadyStateOptions(tol=1e-6))
        assert ss.converged and ss.period == 1
        phasors = [hb.response(x, w, rotor.support_placement(m)) for m in names]
        amp_hb = [orbit_amplitude(p, about_mean=True) for p in phasors]
        np.testing.assert_allclose(ss.amplitudes, amp_hb, rtol=1e-2, err_msg=str(rpm))
        np.testing.assert_allclose(ss.means[0], phasors[0][0].real, atol=5e-3 * SFD1["C"])


@pytest.mark.skipif(not PAPER.exists(), reason="paper rotor model not present")
def test_centred_damper_under_gravity_is_the_weightless_rotor():
    """Superposition: with the journal centred at rest (a preloaded retainer spring) and a rotor
    linear apart from the film, the orbit about the static position is the weightless one — so
    the paper's weightless results hold for centred dampers (same amplitudes to 1e-8)."""
    light = rotor_system(load_model(PAPER, {"supports.support1.sfd": SFD1}))
    sfd = {**SFD1, "rest": "centred"}
    heavy_model = load_model(PAPER, {"gravity": GRAVITY, "supports.support1.sfd": sfd})
    rotor = assemble(heavy_model)
    heavy = rotor_system(heavy_model, rotor)
    place = rotor.support_placement("support1")
    hb_l, hb_h = HarmonicBalance(light, 3), HarmonicBalance(heavy, 3)
    for rpm in (2200.0, 4800.0):
        w = rpm * np.pi / 30
        a_l = orbit_amplitude(hb_l.response(hb_l.solve(w), w, place))
        a_h = orbit_amplitude(hb_h.response(hb_h.solve(w), w, place), about_mean=True)
        assert a_h == pytest.approx(a_l, rel=1e-8)
        assert hb_h.max_measures(hb_h.solve(w))["support1.sfd"] == pytest.approx(
            hb_l.max_measures(hb_l.solve(w))["support1.sfd"], rel=1e-8
        )


def base_model(**extra) -> dict:
    data = {
        "name": "t",
        "material": {"E": 2.1e11, "rho": 7850},
        "shaft": [{"length": 1.0, "outer_radius": 0.02}],
        "masses": {"m1": {"position": 0.5, "m": 2.0}},
        "supports": {"a": {"position": 0.0, "k_b": 1e6}, "b": {"position": 1.0, "k_b": 1e6}},
    }
    data.update(extra)
    return data


SFD = {"mu": 0.03, "R": 0.025, "L": 0.005, "C": 5e-5}


@pytest.mark.parametrize(
    ("extra", "path", "reason"),
    [
        ({"gravity": {"g": -1}}, "gravity.g", "must be ≥ 0"),
        ({"gravity": {"gee": 9.8}}, "gravity.gee", "unknown key"),
        ({"static_loads": {"p": {"at": "nowhere", "F_v": 1}}}, "static_loads.p.at", "no mass"),
        ({"static_loads": {"p": {"position": 3.0}}}, "static_loads.p.position", "outside"),
        ({"static_loads": {"p": {"F_v": 1}}}, "static_loads.p", "exactly one of"),
        ({"supports": {"a": {"position": 0.0, "k_b": 1e6, "sfd": {**SFD, "film": "pie"}}}},
         "supports.a.sfd.film", "unknown film model"),
        ({"supports": {"a": {"position": 0.0, "k_b": 1e6, "sfd": {**SFD, "seal_factor": 0.5}}}},
         "supports.a.sfd.seal_factor", "must be ≥ 1"),
        ({"supports": {"a": {"position": 0.0, "k_b": 1e6, "sfd": {**SFD, "rest": "center"}}}},
         "supports.a.sfd.rest", "expected axis, centred"),
        ({"supports": {"a": {"position": 0.0, "k_b": 1e6,
                             "sfd": {**SFD, "rest": {"eccentricity": 1.0}}}}},
         "supports.a.sfd.rest.eccentricity", "[0, 1)"),
        ({"supports": {"a": {"position": 0.0, "k_b": 1e6,
                             "sfd": {**SFD, "rest": {"eccentricity": 0.2, "offset": [0, 0]}}}}},
         "supports.a.sfd.rest", "exactly one of"),
    ],
)  # fmt: skip
def test_bad_load_and_sfd_keys_name_the_field(extra, path, reason):
    """Bad input is one InputError naming the file, the field and what is wrong."""
    with pytest.raises(InputError) as info:
        model_from_mapping(base_model(**extra), "model.yaml")
    assert info.value.path == path and reason in info.value.reason, str(info.value)


def test_linear_analyses_linearise_about_the_static_equilibrium():
    """The linear analyses' view of an SFD (rotordesign.linearise, modal_system(linearise=True))
    is taken at the static equilibrium: a journal resting at ε₀ = 0.4 along −w gives the π-film
    damping (k_s/C)[[I1, I2], [I2, I3]](ε₀) in its (radial, tangential) frame (SPEC §2's
    integrals; radial = −w, tangential = +v), not the centred πμRL³/2C³."""
    from rotordesign.analyses.modal import modal_system

    mu, R, L, C = SFD1["mu"], SFD1["R"], SFD1["L"], SFD1["C"]
    data = base_model(gravity=GRAVITY)
    data["supports"]["a"]["sfd"] = {**SFD1, "rest": {"eccentricity": 0.4}}
    system = modal_system(model_from_mapping(data, "t"), linearise=True)
    (element,) = [e for e in system.linear if e.name == "a.sfd.linearised"]
    eps = 0.4
    s = 1 - eps**2
    i1, i2, i3 = np.pi * (1 + 2 * eps**2) / (2 * s**2.5), 2 * eps / s**2, np.pi / (2 * s**1.5)
    er, et = np.array([0.0, -1.0]), np.array([1.0, 0.0])  # ψ = −90°, e_t = (−sin ψ, cos ψ)
    frame = np.column_stack([er, et])
    ref = mu * R * L**3 / C**3 * frame @ np.array([[i1, i2], [i2, i3]]) @ frame.T
    np.testing.assert_allclose(element.damping(0.0), ref, rtol=1e-9)
    np.testing.assert_allclose(element.stiffness(0.0), 0.0, atol=1e-9 * np.abs(ref).max())


def test_orbit_line_of_a_loaded_rotor_measures_about_the_mean(tmp_path):
    """The progress line of an orbit at a chosen speed gave the radius from the axis (118 µm for
    a 3.3 µm orbit 115 µm below it) where hb_frc.csv measures about the mean. Reference: the
    orbit CSV's own samples — the largest distance from their mean is the radius said, and the
    mean's distance from the axis the offset said (the CSV is written from the same phasors, so
    this checks the measure, not the solve)."""
    from rotordesign.analyses import get_analysis
    from rotordesign.analyses.base import AnalysisContext

    sfd = {"mu": 0.03, "R": 0.025, "L": 0.005, "C": 5.0e-5, "rest": {"eccentricity": 0.3}}
    model = load_model(DATA, {"gravity": GRAVITY, "supports.left.sfd": sfd})
    mod = get_analysis("hb")
    lines: list[str] = []
    ctx = AnalysisContext(model, tmp_path, progress=lines.append, nodes=("left",))
    opts = mod.Options(speed_range_rpm=(2500.0, 3500.0), n_harmonics=3, stability="none",
                       orbit_speeds_rpm=(3000.0,))  # fmt: skip
    mod.run(ctx, opts)
    data = np.loadtxt(tmp_path / "hb_orbit_3000rpm.csv", delimiter=",", skiprows=1)
    vw = data[:, 1:3]
    mean = vw.mean(axis=0)
    radius = np.hypot(*(vw - mean).T).max()
    (line,) = [m for m in lines if m.startswith("hb: 3000 rpm")]
    said = line.split("left ")[1]
    assert float(said.split(" µm")[0]) == pytest.approx(radius * 1e6, rel=2e-3)  # 3 digits
    offset = float(said.split("(mean ")[1].split(" µm")[0])
    assert offset == pytest.approx(np.hypot(*mean) * 1e6, rel=2e-3)
    assert np.hypot(*mean) > 5 * radius  # the case this is about: an orbit far off the axis


def test_orbit_figure_draws_the_clearance_about_the_housing_centre():
    """The HB orbit figure drew the clearance circle about the axis, so a loaded journal's orbit
    looked close to the wall (the time figure drew it about the housing centre). Reference: the
    circle's own points — their mean is the centre given, their distance from it C."""
    from rotordesign.plots.branches import plot_orbits

    th = np.linspace(0, 2 * np.pi, 64, endpoint=False)
    orbit = np.column_stack([3e-6 * np.cos(th), -70e-6 + 3e-6 * np.sin(th)])
    fig = plot_orbits([("solution 1", True, {"left": orbit})], {"left": 5e-5}, "",
                      {"left": (0.0, -71.5e-6)})  # fmt: skip
    (circle,) = [ln for ln in fig.axes[0].lines if ln.get_label() == "clearance C"]
    x, y = circle.get_xdata()[:-1], circle.get_ydata()[:-1]  # 181 points, the last repeats
    assert (x.mean(), y.mean()) == pytest.approx((0.0, -71.5), abs=1e-9)
    assert np.hypot(x - 0.0, y + 71.5) == pytest.approx(50.0, rel=1e-12)


def test_orbit_figure_says_when_stability_was_not_evaluated():
    """With ``stability: none`` the orbit legend said "(stable)" (the log said "?"): an orbit
    whose stability is unknown is drawn solid and labelled so; stable and unstable keep their
    labels and line styles. Reference: the labels and styles themselves."""
    from rotordesign.plots.branches import plot_orbits

    th = np.linspace(0, 2 * np.pi, 32, endpoint=False)
    orbit = {"left": np.column_stack([np.cos(th), np.sin(th)]) * 1e-6}
    sols = [("a", None, orbit), ("b", True, orbit), ("c", False, orbit)]
    lines = [ln for ln in plot_orbits(sols).axes[0].lines if ln.get_label()[0] in "abc"]
    assert [(ln.get_label(), ln.get_linestyle()) for ln in lines] == [
        ("a (stability not evaluated)", "-"), ("b (stable)", "-"), ("c (unstable)", "--"),
    ]  # fmt: skip


@pytest.mark.skipif(not PAPER.exists(), reason="paper rotor model not present")
def test_casing_force_without_the_static_load(tmp_path):
    """Under gravity the hb analysis' casing force includes each support's share of the load
    (a new user compared 606 N from hb with 137 N from the linear analysis); the new
    force_dynamic_max is the force without its mean. Reference: superposition — a centred
    damper under gravity orbits as the weightless rotor, so the dynamic force equals the
    weightless rotor's casing force (and the total one exceeds it)."""
    from rotordesign.analyses import get_analysis
    from rotordesign.analyses.base import AnalysisContext
    from rotordesign.study.summary import case_row

    mod = get_analysis("hb")
    opts = mod.Options(speed_range_rpm=(2000.0, 2600.0), n_harmonics=3, stability="none")
    models = {
        "light": load_model(PAPER, {"supports.support1.sfd": SFD1}),
        "heavy": load_model(PAPER, {"gravity": GRAVITY,
                                    "supports.support1.sfd": {**SFD1, "rest": "centred"}}),
    }  # fmt: skip
    got = {}
    for name, model in models.items():
        ctx = AnalysisContext(model, tmp_path / name, lambda s: None, False, ("support1",))
        got[name] = json.loads(json.dumps(mod.run(ctx, opts)))
    assert "force_dynamic_max" not in got["light"]
    light = got["light"]["force_max"]["support1"]["force_N"]
    dynamic = got["heavy"]["force_dynamic_max"]["support1"]["force_N"]
    assert dynamic == pytest.approx(light, rel=1e-6)
    assert got["heavy"]["force_max"]["support1"]["force_N"] > 1.5 * light
    row = case_row("c", {}, {"status": "done", "summary": got["heavy"]})
    assert float(row["force_dynamic_max_support1_N"]) == pytest.approx(dynamic, rel=1e-5)
    head = (tmp_path / "heavy" / "hb_forces.csv").read_text().splitlines()[0]
    assert "force_support1_dynamic_max_N" in head


def test_force_csv_reads_back_its_supports_only(tmp_path):
    """hb_forces.csv of a loaded rotor has a dynamic-force column per support; reading the
    total forces back for the study overlays must not take it for a support of its own (the
    overlays drew a 'support1_dynamic'). Reference: the columns written."""
    from types import SimpleNamespace

    from rotordesign.analyses.hb_forces import read_max, write_csv
    from rotordesign.forces.transmitted import ForceTable

    n = 3
    table = ForceTable(("s1", "s2"), np.ones((n, 2)), np.ones((n, 2, 2)), (), np.zeros((n, 0)),
                       0.5 * np.ones((n, 2)))  # fmt: skip
    result = SimpleNamespace(speeds=np.array([100.0, 200.0, 300.0]), folds=(), stable=np.ones(n),
                             stability_evaluated=True, means=np.zeros((n, 1, 2)))  # fmt: skip
    write_csv(result, table, tmp_path / "hb_forces.csv")
    assert "force_s1_dynamic_max_N" in (tmp_path / "hb_forces.csv").read_text()
    back = read_max(tmp_path / "hb_forces.csv")
    assert sorted(back) == ["s1", "s2"] and np.all(back["s1"] == 1.0)
