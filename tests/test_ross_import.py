"""ROSS 3.x rotor files converted to rotordesign models (issue 12 item 3).

References: our own YAML of the same rotor written by hand from the file's README; every field
that maps one to one read back from the converted model; and the damped frequencies and log
decrements ROSS 3.1.0 itself computes (``Rotor.load(file).run_modal(speed)``, recorded below —
run by hand with /work/ross-venv, not in CI)."""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest

from rotordesign.analyses import modal
from rotordesign.errors import InputError
from rotordesign.model.ross_import import COEFFICIENT_MAP, read_ross, write_model
from rotordesign.model.yaml_io import load_model, model_from_mapping
from rotordesign.units import RPM

DATA = Path(__file__).parent / "data" / "ross"
FILES = ("rotor_three_disks", "rotor_timoshenko_anisotropic", "compressor_example")

# ROSS 3.1.0 run_modal: damped natural frequencies [Hz] and log decrements of the lowest
# lateral modes (ROSS's axial/torsional modes left out)
ROSS = {
    ("rotor_timoshenko_anisotropic", 0.0): (
        [51.33630554, 62.89113519, 95.9925038, 97.46168935, 121.4308027, 145.1781384,
         166.4664349, 175.5127419],
        [0.12468639, 0.059506278, 0.059697043, 0.051945455, 0.16355263, 0.14285882, 0.1018391,
         0.09262974],
    ),
    ("rotor_timoshenko_anisotropic", 9000.0): (
        [51.31864098, 62.89853495, 95.15590507, 98.24253757, 121.127387, 145.3072691,
         165.6733911, 176.361506],
        [0.12452946, 0.059612398, 0.057784376, 0.053912269, 0.1628458, 0.1429296, 0.10135573,
         0.093407493],
    ),
    ("compressor_example", 0.0): (
        [164.1145703, 166.1459049, 356.199208, 356.6528643],
        [1.1652942, 1.2285996, 0.63669625, 0.64571267],
    ),
    ("compressor_example", 9000.0): (
        [160.5367664, 165.5817037, 250.7346171, 255.6782985, 270.9593192, 274.9941299,
         348.7645635, 368.7134898],
        [1.774076, 0.72827007, 4.6894097, 4.6367167, 3.1435865, 3.2965037, 0.83454763,
         0.66736574],
    ),
}  # fmt: skip


def converted(name: str, tmp_path: Path):
    mapping, warnings = read_ross(DATA / f"{name}.toml")
    out = tmp_path / f"{name}.yaml"
    write_model(mapping, out, source=f"{name}.toml", warnings=warnings)
    return load_model(out), warnings


BY_HAND = [("rotor_three_disks", "three_disks_by_hand"),
           ("rotor_timoshenko_anisotropic", "timoshenko_anisotropic_by_hand")]  # fmt: skip


@pytest.mark.parametrize(("name", "by_hand"), BY_HAND)
def test_converted_rotor_matches_the_rotor_written_by_hand(name, by_hand, tmp_path):
    """Reference: the same rotor written by hand from the file's README (one section per
    diameter, not one per ROSS element): damped frequencies and log decrements at rest and at
    speed agree to round-off."""
    model, warnings = converted(name, tmp_path)
    assert warnings == []
    hand = load_model(DATA / f"{by_hand}.yaml")
    for rpm in (0.0, 6000.0):
        a = modal.natural_frequencies(model, rpm / RPM, 10)
        b = modal.natural_frequencies(hand, rpm / RPM, 10)
        np.testing.assert_allclose([m.hz for m in a], [m.hz for m in b], rtol=1e-9)
        np.testing.assert_allclose([m.log_dec for m in a], [m.log_dec for m in b], atol=1e-9)


@pytest.mark.parametrize(("name", "rpm"), sorted(ROSS))
def test_converted_rotor_matches_ross_run_modal(name, rpm, tmp_path):
    """Reference: ROSS 3.1.0's own modal analysis of the file (recorded above)."""
    model, _ = converted(name, tmp_path)
    hz, log_dec = ROSS[name, rpm]
    modes = modal.natural_frequencies(model, rpm / RPM, len(hz))
    np.testing.assert_allclose([m.hz for m in modes], hz, rtol=2e-9)
    np.testing.assert_allclose([m.log_dec for m in modes], log_dec, rtol=2e-7, atol=1e-9)


@pytest.mark.parametrize("name", FILES)
def test_round_trip_of_every_one_to_one_field(name, tmp_path):
    """Reference: the TOML itself. Node positions are the cumulative element lengths; radii
    the diameters / 2; materials E, ρ, G; disks m, Id, Ip; bearings and seals every kxx … cyx
    at every speed [rad/s] and the interpolation."""
    with open(DATA / f"{name}.toml", "rb") as f:
        data = tomllib.load(f)
    model, _ = converted(name, tmp_path)
    shafts = [v for k, v in data.items() if k.startswith("ShaftElement_")]
    first = {}
    for e in shafts:
        first.setdefault(e["n"], e)
    x = np.concatenate([[0.0], np.cumsum([first[n]["L"] for n in sorted(first)])])
    assert len(model.sections) == len(first)
    assert len(model.sections) + len(model.sleeves) == len(shafts)
    tubes = list(model.sections) + list(model.sleeves)
    layers = [first[n] for n in sorted(first)] + [e for e in shafts if first[e["n"]] is not e]
    for tube, e in zip(tubes, layers, strict=True):
        assert tube.length == e["L"]
        assert (2 * tube.outer_radius, 2 * tube.inner_radius) == (e["odl"], e["idl"])
        m = e["material"]
        assert (tube.material.E, tube.material.rho, tube.material.G) == (m["E"], m["rho"], m["G_s"])
    for sleeve, e in zip(model.sleeves, layers[len(first) :], strict=True):
        assert sleeve.start == x[e["n"]]
    assert model.beam == ("timoshenko" if shafts[0]["shear_effects"] else "euler-bernoulli")
    disks = [v for k, v in data.items() if k.startswith("DiskElement_")]
    assert [(m.position, m.m, m.J_d, m.J_p) for m in model.masses] == [
        (x[d["n"]], d["m"], d["Id"], d["Ip"]) for d in disks
    ]
    for prefix, items in (("BearingElement_", model.supports), ("SealElement_", model.seals)):
        elements = [v for k, v in data.items() if k.startswith(prefix)]
        assert len(items) == len(elements)
        for item, b in zip(items, elements, strict=True):
            assert item.position == x[b["n"]]
            k, c = item.matrices()
            ours = {"k": k, "c": c}
            for theirs, name_ in COEFFICIENT_MAP.items():
                i, j = "vw".index(name_[2]), "vw".index(name_[3])
                np.testing.assert_array_equal(ours[name_[0]][:, i, j], b[theirs])
            if len(b["kxx"]) > 1:
                np.testing.assert_allclose(item.speeds, b["speed"], rtol=1e-15)
                assert item.interpolation == b["interpolation"]


def test_unconvertible_content_is_named_in_warnings(tmp_path):
    """A tapered element, an axial force, bearing mass coefficients, a linked bearing and an
    unknown element class each give a warning (nothing is dropped silently)."""
    text = (DATA / "rotor_three_disks.toml").read_text()
    text = text.replace('idr = 0.0\nodr = 0.05\nn = 3\naxial_force = 0', 'idr = 0.0\nodr = 0.06'
                        '\nn = 3\naxial_force = 100.0', 1)  # fmt: skip
    text = text.replace("mxx = [ 0.0,]", "mxx = [ 2.0,]", 1)
    text += '\n["CouplingElement_Coupling 0"]\nn = 5\nm = 1.0\n'
    zeros = "".join(f"{k} = [0.0]\n" for k in ("kxy", "kyx", "cxx", "cyy", "cxy", "cyx"))
    text += '\n["BearingElement_Linked"]\nn = 10\nn_link = 81\nkxx = [1.0]\nkyy = [1.0]\n' + zeros
    path = tmp_path / "odd.toml"
    path.write_text(text)
    mapping, warnings = read_ross(path)
    joined = "\n".join(warnings)
    for words in ("tapered", "axial_force", "mass coefficients", "linked to node 81",
                  "CouplingElement"):  # fmt: skip
        assert words in joined, words
    model_from_mapping(mapping, str(path))  # still a valid model


@pytest.mark.parametrize(("text", "words"), [
    ("not = [toml", "not a TOML file"),
    ('ross_version = "3.1.0"\n[parameters]\nalpha = 0.0\n', "no ShaftElement"),
])  # fmt: skip
def test_bad_ross_files_are_input_errors(text, words, tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(InputError, match=words):
        read_ross(path)


def test_import_ross_command_and_modal_on_the_result(tmp_path, capsys):
    from rotordesign.cli import main

    out = tmp_path / "compressor.yaml"
    assert main(["import-ross", str(DATA / "compressor_example.toml"), "-o", str(out)]) == 0
    assert "36 sleeves" in capsys.readouterr().out
    assert main(["modal", str(out), "--speed", "9000", "--modes", "4", "--range", "0", "1"]) == 0
    table = capsys.readouterr().out
    assert "log dec" in table and "4.6894" in table  # ROSS: 4.6894097 (third mode, 9000 rpm)
    assert main(["import-ross", str(tmp_path / "missing.toml"), "-o", str(out)]) == 2
    # -o the input itself: refused, the ROSS file kept (it was overwritten by the YAML)
    copy = tmp_path / "copy.toml"
    copy.write_text((DATA / "compressor_example.toml").read_text())
    assert main(["import-ross", str(copy), "-o", str(copy)]) == 2
    assert "is the ROSS file being converted" in capsys.readouterr().err
    assert copy.read_text() == (DATA / "compressor_example.toml").read_text()


def test_campbell_follows_the_modes_that_emerge_at_speed(tmp_path):
    """Reference: ROSS's modes of the compressor at 9000 rpm (table above). The heavily damped
    seal modes (250.7 Hz, δ = 4.69 …) do not exist at rest (overdamped pairs); the Campbell
    diagram starts a branch where each emerges and carries ROSS's values at 9000 rpm."""
    model, _ = converted("compressor_example", tmp_path)
    camp = modal.campbell(model, np.array([0.0, 6000.0, 9000.0]) / RPM, n_modes=8)
    assert camp.hz.shape[1] > 8 and np.all(np.isnan(camp.hz[0, 8:]))
    hz, log_dec = ROSS["compressor_example", 9000.0]
    for f, d in zip(hz, log_dec, strict=True):
        (b,) = np.flatnonzero(np.abs(camp.hz[2] / f - 1) < 1e-6)
        assert camp.log_dec[2, b] == pytest.approx(d, rel=1e-6)


def test_tags_keep_their_case(tmp_path):
    """Reference: the tags in the file. ``brgA`` stays ``brgA`` (it was ``brga``); a blank,
    which field paths cannot carry on a command line, becomes ``_``; case-different tags are
    different names."""
    text = (DATA / "rotor_three_disks.toml").read_text()
    text = text.replace('tag = "Bearing 0"', 'tag = "brgA"').replace('tag = "Bearing 1"',
                                                                     'tag = "brga"')  # fmt: skip
    path = tmp_path / "tags.toml"
    path.write_text(text)
    mapping, _ = read_ross(path)
    assert list(mapping["supports"]) == ["brgA", "brga", "Bearing_2"]
    assert list(mapping["masses"]) == ["Disk_0", "Disk_1", "Disk_2"]
    model = model_from_mapping(mapping, str(path))
    assert model.support("brgA").position == 0.0


@pytest.mark.parametrize(("rad_s", "rpm"), [
    (1256.6370614359173, 12000.0),  # the product is 12000.000000000002
    (418.87902047863906, 4000.0),  # 3999.9999999999995
    (628.3185307179587, 6000.0),  # 6000.000000000001
    (0.0, 0.0),
    (100.0, 954.929658551372),  # no round rpm: the shortest that reads back
    (418.8790204788, 4000.000000001537),  # ROSS's value is 1.6e-10 rad/s off 4000 rpm: kept
])  # fmt: skip
def test_speeds_in_rpm_without_the_conversions_round_off(rad_s, rpm):
    """Reference: the rpm written by hand, and the model reader's conversion rpm / RPM giving
    back ROSS's stored rad/s to 2 ulp."""
    from rotordesign.model.ross_import import rpm_of

    assert rpm_of(rad_s) == rpm
    assert abs(rpm / RPM - rad_s) <= 2 * np.spacing(rad_s)


def test_written_speed_tables_read_clean(tmp_path):
    """Reference: the compressor's two bearing tables over 4000 … 11000 rpm in 1000 rpm steps
    and its seal's over 2000 … 12000 rpm as the YAML text (6000.000000000001,
    11000.000000000002, 12000.000000000002 before); read back at ROSS's rad/s by the 1e-15
    round trip above. (Its other seals' speeds ROSS stored 1.6e-10 rad/s off round rpm: they
    keep their digits, 4000.000000001537, ...)"""
    converted("compressor_example", tmp_path)
    text = (tmp_path / "compressor_example.yaml").read_text()
    bearings = ", ".join(f"{r:.1f}" for r in range(4000, 12000, 1000))
    seal = ", ".join(f"{r:.1f}" for r in range(2000, 14000, 2000))
    assert text.count(f"speed_rpm: [{bearings}]") == 2
    assert text.count(f"speed_rpm: [{seal}]") == 1


def test_a_table_the_same_at_every_speed_is_written_as_numbers(tmp_path):
    """A ROSS bearing whose coefficients are equal at all its speeds: numbers, no speed_rpm
    (the written file was an input error before: speed_rpm without a list over it)."""
    text = (DATA / "rotor_three_disks.toml").read_text()
    text = text.replace("kxx = [ 1000000.0,]", "kxx = [ 1000000.0, 1000000.0,]\n"
                        "speed = [ 0.0, 1000.0,]", 1)  # fmt: skip
    for key in ("cxx", "cxy", "cyx", "cyy", "kxy", "kyx", "kyy"):
        value = "1000000.0" if key == "kyy" else "0.0"
        text = text.replace(f"{key} = [ {value},]", f"{key} = [ {value}, {value},]", 1)
    path = tmp_path / "flat.toml"
    path.write_text(text)
    mapping, _ = read_ross(path)
    item = next(iter(mapping["supports"].values()))  # Bearing_0
    assert "speed_rpm" not in item and item["k_vv"] == item["k_ww"] == 1e6
    model = model_from_mapping(mapping, str(path))
    assert not model.supports[0].tabulated


@pytest.mark.parametrize("command", [["modal"], ["check"], ["run"], ["modal", "--speed", "9000"]])
def test_a_ross_file_given_as_a_model_says_to_convert_it(command, capsys):
    """It was 'a model or study file must be a mapping' (a TOML file parsed as YAML)."""
    from rotordesign.cli import main

    path = DATA / "compressor_example.toml"
    assert main([command[0], str(path), *command[1:]]) == 2
    err = capsys.readouterr().err
    assert "this looks like a ROSS rotor file: convert it with `rotordesign import-ross" in err
    assert "compressor_example.toml -o compressor_example.yaml`" in err


def test_a_study_whose_model_is_a_ross_file_says_to_convert_it(tmp_path):
    from rotordesign.study.schema import load_study

    (tmp_path / "rotor.toml").write_text((DATA / "rotor_three_disks.toml").read_text())
    study = tmp_path / "s.yaml"
    study.write_text("study: s\nmodel: rotor.toml\nanalysis: {type: modal}\n")
    with pytest.raises(InputError, match="looks like a ROSS rotor file"):
        load_study(study)
    with pytest.raises(InputError, match="looks like a ROSS rotor file"):
        load_model(tmp_path / "rotor.toml")


def test_split_critical_speeds_of_anisotropic_bearings_are_critical_speeds(tmp_path):
    """Reference: ROSS 3.1.0 `run_critical_speed(num_modes=16)` on the same rotor (damped
    frequencies `wd` at the 1× crossings [rpm], and log decrements). Its bearings are stiffer
    one way than the other, so each forward critical has a "split" one below it whose backward
    whirl is elliptical; an unbalance drives it (a 115 µm peak at 7274 rpm in the unbalance
    response, larger than the first critical's), but it was left out as "backward"."""
    model, _ = converted("rotor_timoshenko_anisotropic", tmp_path)
    crit = modal.critical_speeds(model, (0.0, 12000.0), n=20)
    ross_rpm = [3080.05411179, 3773.54632247, 5734.88343488, 5871.92689785, 7273.92781431,
                8717.96711976, 9931.08460659, 10599.37715409]  # fmt: skip
    ross_log_dec = [0.12466798, 0.05952498, 0.05839282, 0.05330502, 0.16308885, 0.14292587,
                    0.10128989, 0.09363298]  # fmt: skip
    assert [c.rpm for c in crit] == pytest.approx(ross_rpm, rel=1e-6)
    assert [c.log_dec for c in crit] == pytest.approx(ross_log_dec, rel=1e-4)
    assert [c.whirl for c in crit] == ["backward", "forward"] * 4
    # an isotropic rotor's backward modes stay out: circular orbits, nothing to drive
    iso, _ = converted("rotor_three_disks", tmp_path)
    assert all(c.whirl != "backward" for c in modal.critical_speeds(iso, (0.0, 12000.0), n=20))


def test_hb_continues_through_an_ill_conditioned_linear_structure(tmp_path):
    """The ROSS three-disk rotor (undamped bearings, no structural damping) with an SFD at
    Bearing_0, H = 1: near 5827 rpm the linear structure is ill-conditioned (cond D ≈ 2.5e9, a
    lightly damped mode), the residual cannot get below ~1e-9 of the amplitude scale, and the
    corrector failed there at tol 1e-10 ("step size fell below step_min") although Newton solves
    every speed. It now accepts a stalled Newton at the residual's measured round-off.
    Reference: Newton at fixed speed (hb.solve) beyond the old stop, on the same residual."""
    from rotordesign.continuation import Settings
    from rotordesign.hb import HarmonicBalance, frc
    from rotordesign.model.assembly import assemble, rotor_system

    mapping, warnings = read_ross(DATA / "rotor_three_disks.toml")
    out = tmp_path / "r.yaml"
    write_model(mapping, out, source="rotor_three_disks.toml", warnings=warnings)
    over = {"supports.Bearing_0.sfd": {"mu": 0.02, "R": 0.025, "L": 0.01, "C": 1.0e-4},
            "unbalance": {"u1": {"at": "Disk_1", "me": 1.1678e-4}}}  # fmt: skip
    model = load_model(out, over)
    rotor = assemble(model)
    system = rotor_system(model, rotor)
    P = rotor.support_placement("Bearing_0")
    hb = HarmonicBalance(system, 1)
    settings = Settings(step=0.01, step_max=0.05, max_dlam=25 / 7500)
    result = frc(system, (1500 / RPM, 9000 / RPM), {"b0": P}, 1, None, settings, "segments",
                 0.95, hb=hb)  # fmt: skip
    assert result.status == "COMPLETED", result.message
    s, a = result.speeds * RPM, result.amplitude("b0")
    for rpm in (5840.0, 5860.0):
        i = next(j for j in range(len(s) - 1) if (s[j] - rpm) * (s[j + 1] - rpm) <= 0)
        x = hb.solve(rpm / RPM, result.states[i])
        direct = np.abs(hb.response(x, rpm / RPM, P)).max()
        on_branch = a[i] + (rpm - s[i]) / (s[i + 1] - s[i]) * (a[i + 1] - a[i])
        assert on_branch == pytest.approx(direct, rel=2e-3)  # the polyline between 25 rpm steps


def test_a_bearing_linked_to_a_pedestal_mass_is_an_error_naming_the_bearing(tmp_path):
    """A ROSS user's rotor with one bearing on a pedestal (n_link to a point mass off the shaft,
    which has its own bearing to ground): the import failed with 'PointMass_pedestal: node n =
    99 is not a node of the shaft', blaming the mass and never saying why; and a linked bearing
    alone was documented as a warning. Leaving the chain out would leave the shaft unsupported
    there: an error naming the linked bearing and what to do instead."""
    text = (DATA / "rotor_three_disks.toml").read_text()
    text = text.replace(
        '["BearingElement_Bearing 0"]\n', '["BearingElement_Bearing 0"]\nn_link = 99\n'
    )
    text += '\n[PointMass_pedestal]\nn = 99\nm = 25.0\nmx = 25.0\nmy = 25.0\ntag = "pedestal"\n'
    path = tmp_path / "linked.toml"
    path.write_text(text)
    with pytest.raises(
        InputError, match="linked to node 99 \\(n_link\\), where PointMass_pedestal"
    ):
        read_ross(path)
    with pytest.raises(InputError) as err:
        read_ross(path)
    assert err.value.path == "BearingElement_Bearing 0" and "series stiffness" in str(err.value)


def test_a_mode_that_exists_only_through_damping_has_its_critical_speed(tmp_path):
    """Reference: ROSS 3.1.0 `run_critical_speed(num_modes=16)` of its compressor: a forward
    critical at 19413.85 rpm (log dec 0.9619), a seal-damped mode with no root in the undamped
    synchronous problem that seeds the search, so it was missing (9962.3, 21558.4, 23727.0 rpm
    only). The modes an unbalance drives at the range's middle and top now seed it too. ROSS's
    other crossings in the range are here as well, except its backward one at 17442 rpm, whose
    orbits are circular to 0.13 % (forward circles' share: no unbalance drives it)."""
    model, _ = converted("compressor_example", tmp_path)
    crit = modal.critical_speeds(model, (0.0, 25000.0), n=20)
    ross = {9647.93652764: 1.80161588, 9962.29325453: 0.64516857, 19413.85204839: 0.96191897,
            20542.21154185: 1.63732032, 21558.70514955: 1.35909178, 22514.01265898: 0.63281733,
            23726.83286508: 0.4547457}  # fmt: skip
    assert [c.rpm for c in crit] == pytest.approx(list(ross), rel=2e-5)
    assert [c.log_dec for c in crit] == pytest.approx(list(ross.values()), rel=2e-4)
    (seal,) = [c for c in crit if abs(c.rpm - 19413.85) < 1.0]
    assert seal.whirl == "forward" and np.isnan(seal.undamped_rpm)  # no undamped seed


def test_peak_windows_cover_every_critical_of_the_linear_rotor(tmp_path):
    """The hb peak table compares, per critical speed, the linear and the nonlinear peak in a
    window around it. With the first three criticals only, ROSS's anisotropic rotor's 4th–8th
    (5872 … 10599 rpm, ROSS's run_critical_speed) fell into the 3rd window, which paired the
    linear peak at 8725 rpm with a nonlinear one at 5709 rpm. Reference: ROSS's list."""
    from rotordesign.analyses import peaks

    model, _ = converted("rotor_timoshenko_anisotropic", tmp_path)
    ref = peaks.linear_reference(model, (), (2000.0, 9000.0), n_speeds=11)
    assert list(ref.critical_rpm) == pytest.approx(
        [3080.05, 3773.55, 5734.88, 5871.93, 7273.93, 8717.97, 9931.08, 10599.38], rel=1e-3
    )  # the table's windows use the undamped roots: within 6e-4 of ROSS's damped crossings
    (last,) = [w for w in peaks.windows(list(ref.critical_rpm), (2000.0, 9000.0)) if w[0] == 6]
    assert 7900 < last[2] < 8725 and last[3] == 9000.0  # 8725 rpm in it, 5709 rpm not


def test_rayleigh_damping_of_a_ross_rotor_is_imported_as_ross_applies_it(tmp_path):
    """A ROSS user's rotor with Rotor(alpha=2, beta=2e-5): ROSS puts βK of the rotor without its
    bearings into C, rotordesign put β K with them (a warning only: the 439.5 Hz mode's δ came
    out 0.696 against ROSS's 0.591). Now `damping.rayleigh.stiffness: shaft`, written by the
    import. Reference: ROSS 3.1.0 run_modal of the file (damped frequencies [Hz], log decs)."""
    mapping, warnings = read_ross(DATA / "rayleigh_rotor.toml")
    assert mapping["damping"] == {"rayleigh": {"alpha": 2.0, "beta": 2e-5, "stiffness": "shaft"}}
    assert not [w for w in warnings if "Rayleigh" in w]
    out = tmp_path / "r.yaml"
    write_model(mapping, out, source="rayleigh_rotor.toml", warnings=warnings)
    model = load_model(out)
    ross = {
        0.0: ([47.730768519, 47.730768519, 217.383615119, 217.383615121, 346.296163054,
               346.296163056],
              [0.04797464, 0.04797464, 0.213579866, 0.213579866, 0.516343811, 0.516343811]),
        9000.0: ([45.787406248, 49.327391204, 178.130038748, 244.459820155, 320.245553172,
                  378.155799034],
                 [0.046275179, 0.049528502, 0.193281305, 0.234113009, 0.42537455, 0.615543586]),
    }  # fmt: skip
    for rpm, (hz, log_dec) in ross.items():
        modes = modal.natural_frequencies(model, rpm / RPM, 6)
        np.testing.assert_allclose([m.hz for m in modes], hz, rtol=2e-9)
        np.testing.assert_allclose([m.log_dec for m in modes], log_dec, rtol=2e-7)


def test_shaft_only_rayleigh_puts_no_beta_damper_into_the_supports_forces(tmp_path):
    """With βK of the shaft alone, no support's β k is in C, so the force it passes to the
    casing has no β k u̇ part (with the default, K with the bearings, it has; forces/transmitted).
    Reference: C itself — the support DOFs' β k entries are in C only with the default."""
    from dataclasses import replace

    from rotordesign.forces.transmitted import rotor_supports
    from rotordesign.model.assembly import assemble, rotor_system

    mapping, warnings = read_ross(DATA / "rayleigh_rotor.toml")
    out = tmp_path / "r.yaml"
    write_model(mapping, out, source="x", warnings=warnings)
    shaft = load_model(out)
    every = replace(shaft, damping=replace(shaft.damping, stiffness="all"))
    parts = {}
    for name, model in (("shaft", shaft), ("all", every)):
        rotor = assemble(model)
        supports = rotor_supports(model, rotor_system(model, rotor))
        parts[name] = sum(len(s.linear) for s in supports)
    n_constant = sum(not s.tabulated for s in shaft.supports + shaft.seals)
    assert parts["all"] == parts["shaft"] + n_constant  # one β k damper per constant element
    C_shaft, C_all = assemble(shaft).C.toarray(), assemble(every).C.toarray()
    assert not np.allclose(C_shaft, C_all)


def test_the_symbolic_model_damps_the_shaft_alone_too(tmp_path):
    """The optimiser's CasADi model (model/symbolic.py) follows `stiffness: shaft`. Reference:
    the numeric assembly's C at the baseline design."""
    import casadi as ca

    from rotordesign.model.assembly import assemble
    from rotordesign.model.symbolic import symbolic_rotor

    mapping, warnings = read_ross(DATA / "rayleigh_rotor.toml")
    out = tmp_path / "r.yaml"
    write_model(mapping, out, source="x", warnings=warnings)
    model = load_model(out)
    name = f"supports.{model.supports[0].name}.position"
    sym = symbolic_rotor(model, [name])
    C = ca.Function("C", [sym.p], [sym.C])(sym.baseline).full()
    np.testing.assert_allclose(C, assemble(model).C.toarray(), rtol=0, atol=1e-9 * np.abs(C).max())
