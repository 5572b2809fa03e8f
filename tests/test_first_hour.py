"""What a new user ran into in the first hour with a rotor of their own (issue 13), each a
regression test that failed before its fix.

The user's rotor is tests/data/good/overhung_compressor.yaml (two overhung impellers, an SFD
at the impeller-side bearing, gravity). References are hand computations stated per test: the
static sag of a symmetric shaft on two equal springs (each carries half the weight W = ρ π r² L g,
so it sags W / 2k there), and the modal results of the same rotor without its SFD.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest

from rotordesign.cli import main
from rotordesign.errors import InputError
from rotordesign.model.yaml_io import load_model
from rotordesign.study.schema import load_study

DATA = Path(__file__).parent / "data"
GOOD, BAD = DATA / "good", DATA / "bad"
COMPRESSOR = GOOD / "overhung_compressor.yaml"
WEIGHT = 7850 * math.pi * 0.02**2 * 1.0 * 9.81  # N: the 1 m, r = 20 mm shaft of the test files


def _gravity_rotor(tmp_path: Path, C: float = 2e-4, rest: str = "axis", k_b: float = 5e5) -> Path:
    text = (GOOD / "gravity_sfd_rotor.yaml").read_text()
    text = text.replace("C: 5.0e-5, rest: centred", f"C: {C!r}, rest: {rest}")
    text = text.replace("k_b: 5.0e5, sfd", f"k_b: {k_b!r}, sfd")
    path = tmp_path / "rotor.yaml"
    path.write_text(text)
    return path


# --- ε at rest: computed once in the model layer, printed by check, an input error at ≥ 1 -----


def test_check_prints_each_sfds_eps_at_rest(tmp_path, capsys):
    """Reference: the symmetric shaft sags W / (2 k_b) = 96.77 µm at s1; ε = 96.77 / 200."""
    path = _gravity_rotor(tmp_path)
    assert main(["check", str(path)]) == 0
    out = capsys.readouterr().out
    eps = WEIGHT / (2 * 5e5) / 2e-4
    assert f"SFD rest:  s1 ε = {eps:.3g} (axis; journal {WEIGHT / 1e6 * 1e6:.4g} µm" in out
    assert main(["check", str(GOOD / "gravity_sfd_rotor.yaml")]) == 0  # centred: ε = 0
    assert "SFD rest:  s1 ε = 0 (centred" in capsys.readouterr().out


def test_journal_resting_on_its_housing_is_an_input_error_for_every_command(capsys):
    """Was `check ... OK`, and `modal --linearise` exit 1 with `ModelValidityError: ... reduce
    the unbalance` (advice for a dynamic orbit, not a rest state). Reference: sag W / (2 k_b) =
    96.77 µm against C = 50 µm."""
    file = BAD / "gravity_journal_on_housing.yaml"
    sag = WEIGHT / (2 * 5e5)
    for args in (["check"], ["modal", "--linearise"], ["modal"]):
        assert main([args[0], str(file), *args[1:]]) == 2
        err = capsys.readouterr().err
        assert err.startswith(f"error: {file}: supports.s1.sfd: ε at rest = {sag / 5e-5:.3g} ≥ 1")
        assert f"{sag * 1e6:.4g} µm" in err and "rest: centred" in err
        assert err.count("\n") == 1


def test_rest_error_names_the_override_and_the_grid_case(tmp_path):
    """A valid model file made invalid by a study's setting says which setting (F18)."""
    with pytest.raises(InputError) as err:
        load_study(BAD / "study_override_journal_on_housing.yaml")
    assert err.value.reason.endswith("study_override_journal_on_housing.yaml: overrides)")
    load_model(GOOD / "gravity_sfd_rotor.yaml")  # the model file itself is valid
    _gravity_rotor(tmp_path)  # C = 200 µm: k_b = 5e5 sags 96.8 µm (valid), 2e5 sags 242 µm
    (tmp_path / "s.yaml").write_text(
        "study: s\nmodel: rotor.yaml\ngrid: {product: {supports.s1.k_b: [5.0e5, 2.0e5]}}\n"
        "analysis: {type: unbalance}\n"
    )
    with pytest.raises(InputError) as err:
        load_study(tmp_path / "s.yaml")
    assert err.value.path == "supports.s1.sfd"
    assert f"ε at rest = {WEIGHT / 4e5 / 2e-4:.3g}" in err.value.reason
    assert err.value.reason.endswith(
        "(set by " + str(tmp_path / "s.yaml") + ": grid case k_b=200000)"
    )


def test_overrides_invalid_at_rest_alone_that_every_grid_case_makes_valid(tmp_path, capsys):
    """The overrides are no case: a grid that sets model fields is judged case by case (a new
    user's study, gravity and k_b as overrides and C on the grid, was refused as "ε at rest =
    1.41 ≥ 1 … C = 100 µm (set by …: overrides)", the file's C that no case runs). Reference:
    each support carries W / 2 (two supports: statically determinate), k_b = 2e5 at s1 sags
    W / 4e5 = 241.9 µm there: ε = 1.21 at the file's C = 200 µm, 0.806 and 0.605 at the grid's
    300 and 400 µm (R = 50 µm: C/R plausible, no warning)."""
    from rotordesign.model.rest import rest_states

    _gravity_rotor(tmp_path)
    sag = WEIGHT / 4e5
    study = tmp_path / "s.yaml"

    def write(C: str, overrides: str = "{supports.s1.k_b: 2.0e5, supports.s1.sfd.R: 0.05}"):
        study.write_text(f"study: s\nmodel: rotor.yaml\noverrides: {overrides}\n"
                         f"grid: {{product: {{supports.s1.sfd.C: [{C}]}}}}\n"
                         "analysis: {type: unbalance}\n")  # fmt: skip

    write("3.0e-4, 4.0e-4")
    s = load_study(study)
    eps = [rest_states(c.model)[0].eps for c in s.cases]
    assert eps == pytest.approx([sag / 3e-4, sag / 4e-4], rel=1e-9)
    assert s.model_case == "C=0.0003" and s.model is s.cases[0].model  # no case runs the base
    assert main(["check", str(study)]) == 0
    out = capsys.readouterr().out
    assert out.endswith(f"{study}: OK\n")
    # ε at rest printed per case (was: the model after overrides only, which no case runs)
    assert "\nSFD rest:" not in out
    for C in (3e-4, 4e-4):
        line = (f"SFD rest:  s1 ε = {sag / C:.3g} (axis; journal {sag * 1e6:.4g} µm off the "
                f"undeflected axis, C = {C * 1e6:.4g} µm)")  # fmt: skip
        assert f"  case C={C:g}\n    {line}\n" in out
    # modal analyses the model after overrides, invalid alone: refused as before, exit 2
    assert main(["modal", str(study)]) == 2
    err = capsys.readouterr().err
    assert f"ε at rest = {sag / 2e-4:.3g} ≥ 1" in err and err.endswith(f"{study}: overrides)\n")
    # one case on its housing: refused, that case named (and the overrides that made it so)
    write("3.0e-4, 2.2e-4")
    assert main(["check", str(study)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"error: {tmp_path / 'rotor.yaml'}: supports.s1.sfd: ε at rest = "
                          f"{sag / 2.2e-4:.3g} ≥ 1")  # fmt: skip
    assert err.endswith(f"(set by {study}: overrides, in grid case C=0.00022)\n")
    assert err.count("\n") == 1 and "Traceback" not in err
    # without the overrides the file's k_b = 5e5 sags W / 1e6 = 96.8 µm: valid at the file's C,
    # on the housing at a grid value of 90 µm: the grid case alone is to blame
    write("9.0e-5, 2.0e-4", overrides="{}")
    with pytest.raises(InputError) as e:
        load_study(study)
    assert f"ε at rest = {WEIGHT / 1e6 / 9e-5:.3g} ≥ 1" in e.value.reason
    assert e.value.reason.endswith(f"(set by {study}: grid case C=9e-05)")


def test_a_rotor_its_supports_cannot_hold_is_an_error_not_a_huge_sag():
    """Was `check ... OK` and ε = 2.9e11 (a 1e7 m sag) in `modal --linearise`."""
    for name in ("gravity_not_held", "gravity_on_a_pivot"):
        with pytest.raises(InputError, match="not held against its gravity") as err:
            load_model(BAD / f"{name}.yaml")
        assert err.value.path == "supports"


# --- modal --linearise: a crossing that cannot be followed is a row, not a failed command ------


def test_modal_linearise_prints_its_table_and_the_lost_crossing(capsys):
    """The user's rotor with its SFD linearised at ε0 = 0.715 (anisotropic, strong damping):
    the damped 1st crossing cannot be followed from the undamped one. Was exit 1, `error:
    RuntimeError: critical speed near 2895.0 rpm: lost the branch ...` and no table. Reference:
    the undamped crossing is the rotor's 1st critical speed without the SFD (2895.0 rpm)."""
    assert main(["modal", str(COMPRESSOR)]) == 0
    plain = capsys.readouterr().out
    assert "     1     48.250     2895.0  forward" in plain
    assert main(["modal", str(COMPRESSOR), "--linearise"]) == 0
    out = capsys.readouterr().out
    assert "nonlinear elements sfdbrg.sfd: linearised" in out
    assert "  mode   f_d [Hz]" in out and "    12 " in out  # the table, all 12 modes
    (row,) = [line for line in out.splitlines() if "not found" in line]
    assert row.startswith("     - not found near 2895.0 rpm (undamped crossing): lost the branch")
    # the damped mode nearest in frequency that an unbalance drives: net backward, but with
    # nearly planar orbits (forward circles 48 % of the mode) under the anisotropic film; it was
    # skipped as "backward" for the mixed one at 6463 rpm, leaving out the 1st critical
    assert row.endswith("drives nearest in frequency crosses the 1× line at 2837 rpm (listed)")
    assert "     1     47.282     2836.9  backward" in out  # the damped crossing found instead
    assert main(["modal", str(COMPRESSOR), "--linearise", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    (lost,) = data["critical_speeds_not_found"]
    assert lost["undamped_rpm"] == pytest.approx(2895.0, abs=0.05)
    assert "lost the branch" in lost["reason"]
    # independent check of the crossing listed instead: at that spin speed the linearised
    # rotor has a mode whose damped frequency is the spin speed itself (1×), not backward
    from rotordesign.analyses.modal import modal_system, natural_frequencies
    from rotordesign.model.assembly import assemble

    # the first: the replacement of the lost crossing; the second (6462.8 rpm, mixed) a mode
    # of the damped rotor only, found from the damped modes at the range's middle and top
    crit, other = data["critical_speeds"]
    assert other["rpm"] == pytest.approx(6462.8, abs=0.05) and other["whirl"] == "mixed"
    rotor = assemble(load_model(COMPRESSOR))
    speed = crit["rpm"] * math.pi / 30
    modes = natural_frequencies(rotor, speed, 12, system=modal_system(rotor, linearise=True))
    (mode,) = [m for m in modes if abs(m.rpm - crit["rpm"]) < 1e-6 * crit["rpm"]]
    assert mode.whirl == crit["whirl"] == "backward"
    assert mode.damping_ratio == pytest.approx(crit["damping_ratio"], rel=1e-6)
    from rotordesign.analyses.modal import typical_length
    from rotordesign.analyses.whirl import forward_circle_share

    assert forward_circle_share(mode.shape, typical_length(rotor)) > 0.4  # unbalance drives it


# --- unbalance: says what it did with the SFDs; its curves reach the refined peaks ------------


FORCE_PEAKS: dict = {}  # what the unbalance figure was given to draw the forces through


def _run_unbalance(tmp_path, monkeypatch, linearise: bool):
    import rotordesign.plots.frc_plots as frc_plots

    titles = []
    original = frc_plots.plot_frc

    def spy(*args, **kw):
        titles.append(kw.get("title", ""))
        FORCE_PEAKS.update(kw.get("force_peaks") or {})
        return original(*args, **kw)

    monkeypatch.setattr(frc_plots, "plot_frc", spy)
    (tmp_path / "m.yaml").write_text(COMPRESSOR.read_text())
    (tmp_path / "s.yaml").write_text(
        "study: u\nmodel: m.yaml\nanalysis: {type: unbalance, speed_range_rpm: [2000, 4000], "
        f"n_speeds: 21, linearise: {str(linearise).lower()}}}\n"
        "outputs: {nodes: [sfdbrg, imp2]}\n"
    )
    assert main(["run", str(tmp_path / "s.yaml"), "--out", str(tmp_path / "r"), "--jobs", "1"]) == 0
    with open(tmp_path / "r" / "u" / "summary.csv", newline="") as f:
        (row,) = list(csv.DictReader(f))
    return titles, row


@pytest.mark.parametrize(("linearise", "how"), [(False, "left out"), (True, "linearised")])
def test_unbalance_says_when_the_sfds_are_left_out_or_linearised(
    linearise, how, tmp_path, monkeypatch, capsys
):
    """F4: a 245 µm peak without the SFD read like the rotor's answer (nothing said)."""
    titles, row = _run_unbalance(tmp_path, monkeypatch, linearise)
    out = capsys.readouterr().out
    assert f"unbalance: sfdbrg.sfd {how}" in out  # the log
    assert titles == [f"overhung_compressor: linear unbalance response\n(sfdbrg.sfd {how})"]
    assert row["nonlinear_elements"] == f"sfdbrg.sfd: {how}"  # summary.csv
    assert f"; sfdbrg.sfd: {how}" in out  # the printed summary table


def test_unbalance_curve_is_drawn_through_its_refined_peaks():
    """A lightly damped peak between two grid speeds was drawn at the grid's 48 µm under a
    245 µm marker (the user's rotor, 200 speeds over 500-20000 rpm). Reference: the peak
    point given is on the drawn line; the sampled points stay."""
    from rotordesign.plots.frc_plots import plot_frc, plot_overlay, with_peaks

    class Peak:
        rpm, amplitude = 2500.0, 5e-4

    rpm, amp = np.array([2000.0, 3000.0, 4000.0]), np.array([1e-5, 4e-5, 1e-5])
    x, y = with_peaks(rpm, amp, [(Peak.rpm, Peak.amplitude)])
    assert list(x) == [2000.0, 2500.0, 3000.0, 4000.0] and list(y) == [1e-5, 5e-4, 4e-5, 1e-5]
    fig = plot_frc(rpm, {"a": amp}, {"a": [Peak]})
    (line,) = [ln for ln in fig.axes[0].get_lines() if ln.get_label() == "a"]
    assert max(line.get_ydata()) == pytest.approx(500.0)  # µm
    fig = plot_overlay([("case", rpm, amp, [(2500.0, 5e-4)])], "a")
    assert max(fig.axes[0].get_lines()[0].get_ydata()) == pytest.approx(500.0)


# --- plausibility: the key the user wrote ----------------------------------------------------


def test_warnings_name_the_key_as_written(tmp_path, capsys):
    """F8: a top-level material was reported once per section at shaft[i].material.rho; a
    k_vv slip at k_b. Reference: the keys in the files."""
    file = DATA / "suspicious" / "density_in_g_per_cm3.yaml"
    assert main(["check", str(file)]) == 0
    err = capsys.readouterr().err
    assert err == (
        f"warning: {file}: material.rho: density 7.85 kg/m³ is outside 500 … 25000 kg/m³ "
        "(steel 7850; g/cm³, not kg/m³?)\n"
    )
    text = (GOOD / "small_rotor.yaml").read_text()
    text = text.replace(
        "left: {position: 0.0, k_b: 1e6}", "left: {position: 0.0, k_vv: 1.0, k_ww: 1e6}"
    )
    text = text.replace("damping:", "gravity: {g: 9810}\ndamping:")
    (tmp_path / "m.yaml").write_text(text)
    assert main(["check", str(tmp_path / "m.yaml")]) == 0
    err = capsys.readouterr().err
    assert "supports.left.k_vv: support stiffness 1 N/m" in err and ".k_b:" not in err
    assert "gravity.g: g = 9810 m/s²" in err


def test_sfd_geometry_in_mm_warns(tmp_path, capsys):
    """R: 30, L: 12, C: 0.1 (all mm) kept C/R plausible and passed without a word."""
    text = (GOOD / "small_rotor.yaml").read_text()
    sfd = "sfd: {mu: 0.03, R: 30, L: 12, C: 0.1}}"
    text = text.replace("left: {position: 0.0, k_b: 1e6}", "left: {position: 0.0, k_b: 1e6, " + sfd)
    (tmp_path / "m.yaml").write_text(text)
    assert main(["check", str(tmp_path / "m.yaml")]) == 0
    err = capsys.readouterr().err
    assert "supports.left.sfd.R: R = 30 m, above 2 m (mm instead of m?)" in err
    assert "supports.left.sfd.L: L = 12 m" in err


def test_campbell_lists_a_lost_crossing_and_says_the_sfd_is_linearised(tmp_path, capsys):
    """The same rotor in a `campbell` study with `linearise: true` failed the case with the
    RuntimeError; now the case is done, the log and case.json list the lost crossing and the
    crossing found from the damped mode (2836.9 rpm, as `modal --linearise`; 6462.8 rpm the
    damped rotor's own)."""
    (tmp_path / "m.yaml").write_text(COMPRESSOR.read_text())
    (tmp_path / "s.yaml").write_text(
        "study: c\nmodel: m.yaml\nanalysis: {type: campbell, speed_range_rpm: [0, 10000], "
        "n_speeds: 5, n_modes: 4, linearise: true}\noutputs: {figures: false}\n"
    )
    assert main(["run", str(tmp_path / "s.yaml"), "--out", str(tmp_path / "r"), "--jobs", "1"]) == 0
    out = capsys.readouterr().out
    assert "campbell: critical speed not found near 2895.0 rpm (undamped crossing)" in out
    record = json.loads((tmp_path / "r" / "c" / "cases" / "base" / "case.json").read_text())
    summary = record["summary"]
    assert summary["nonlinear_elements"] == {"sfdbrg.sfd": "linearised"}
    (lost,) = summary["critical_speeds_not_found"]
    assert lost["undamped_rpm"] == pytest.approx(2895.0, abs=0.05)
    assert [round(c["rpm"], 1) for c in summary["critical_speeds"]] == [2836.9, 6462.8]


def test_api684_figure_shows_the_critical_on_its_curve_and_the_panel_says_sfd_left_out():
    """The user's linear API panel drew the 2895 rpm critical's marker (762 µm pk-pk) above a
    665 µm curve, its label cut by the top of the axes. Reference: the marker's amplitude."""
    from types import SimpleNamespace

    from rotordesign.plots.api_plots import plot_api

    crit = SimpleNamespace(response="linear", rpm=2500.0, amplitude_pp_m=8e-4, passed=True,
                           n1_rpm=None, n2_rpm=None, required_pct=16.0, position="below",
                           af=None, margin_pct=60.0, location="imp2")  # fmt: skip
    rpm, amp = np.array([2000.0, 3000.0, 4000.0]), np.array([1e-5, 3e-4, 1e-5])  # radius [m]
    fig = plot_api(rpm, {"linear": {"imp2": amp}}, [crit], (3500, 3900), 2.5e-5,
                   labels={"linear": "linear (SFD / cubic left out)"})  # fmt: skip
    ax = fig.axes[0]
    (line,) = [ln for ln in ax.get_lines() if ln.get_label() == "imp2"]
    assert max(line.get_ydata()) == pytest.approx(800.0)  # µm pk-pk, through the critical
    assert ax.get_ylim()[1] >= 1.25 * 800.0  # room for the label above the marker
    assert ax.get_ylabel() == "linear (SFD / cubic left out) response, pk-pk [µm]"


@pytest.mark.parametrize(
    ("inertias", "words"),
    [
        # J_p = m R²/2 → R = √(2 · 22 / 4) = 3.32 m for the 4 kg impeller
        ("J_d: 12, J_p: 22", "masses.imp1.J_p: J_p = 22 kg m² for 4 kg is a disk of radius 3.32 m"),
        # perpendicular-axis theorem: J_p ≤ 2 J_d for every rigid body
        ("J_d: 0.022, J_p: 0.052", "masses.imp1.J_p: J_p = 0.052 kg m² is above 2 J_d = 0.044"),
    ],
)
def test_implausible_disk_inertias_warn(inertias, words, tmp_path, capsys):
    """Inertias in kg cm² (or J_d and J_p swapped) passed `check` without a word."""
    text = COMPRESSOR.read_text().replace("J_d: 0.012, J_p: 0.022", inertias)
    (tmp_path / "m.yaml").write_text(text)
    assert main(["check", str(tmp_path / "m.yaml")]) == 0
    assert words in capsys.readouterr().err
    assert main(["check", str(COMPRESSOR)]) == 0
    assert capsys.readouterr().err == ""  # the thin-disk values as written: no warning


def test_a_pivot_of_two_supports_is_named_in_plain_words(tmp_path):
    text = COMPRESSOR.read_text().replace("sfdbrg: {position: 0.42", "sfdbrg: {position: 0.05")
    (tmp_path / "m.yaml").write_text(text)
    with pytest.raises(InputError, match="only drive and sfdbrg have stiffness, at one axial"):
        load_model(tmp_path / "m.yaml")


def test_unbalance_force_at_a_sharp_peak_is_drawn_and_said(tmp_path, monkeypatch, capsys):
    """The force panel cut a sharp resonance at the grid (95 N drawn, 491 N true at sfdbrg on
    the user's 200-speed run) and the log gave only the grid's maximum. Reference: sfdbrg is an
    isotropic spring (k_b = 2e6 N/m, no c_b, SFD left out) with the Rayleigh share β k_b =
    40 N s/m of damping, so its force on the casing is |k_b + iΩ β k_b| times the orbit radius
    at the refined peak."""
    FORCE_PEAKS.clear()
    _run_unbalance(tmp_path, monkeypatch, linearise=False)
    out = capsys.readouterr().out
    record = json.loads((tmp_path / "r" / "u" / "cases" / "base" / "case.json").read_text())
    peak = record["summary"]["peak"]["sfdbrg"]
    ((rpm, force),) = [p for p in FORCE_PEAKS["sfdbrg"] if p[0] == pytest.approx(peak["rpm"])]
    omega = rpm * math.pi / 30
    assert force == pytest.approx(
        abs(2e6 + 1j * omega * 2e-5 * 2e6) * peak["amplitude_m"], rel=1e-9
    )
    assert f"{force:.4g} N at the {rpm:.0f} rpm peak (between grid speeds)" in out
    # the summary's largest casing force is that peak force, not the grid's fraction of it
    largest = record["summary"]["force_max"]["sfdbrg"]
    assert largest["force_N"] == pytest.approx(force, rel=1e-12)
    assert largest["rpm"] == pytest.approx(rpm, rel=1e-12)
