"""Model and study files: valid ones load to the numbers written in them, every malformed one
gives exactly one ``FILE: field.path: reason`` naming the offending field.

Reference: the files themselves — each bad file has one defect, written by hand, and the table
below states the field path and reason a reader would look for.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

from rotordesign.errors import InputError
from rotordesign.model.yaml_io import apply_overrides, load_model, read_yaml
from rotordesign.study.schema import case_id_of, expand_grid, load_study
from rotordesign.typed_mapping import from_mapping

DATA = Path(__file__).parent / "data"
BAD = DATA / "bad"
GOOD = DATA / "good"

# file -> (field path in the message, words of the reason)
BAD_MODELS = {
    "unknown_top_key": ("bearings", "unknown key"),
    "unknown_support_key": (
        "supports.s1.kb_nl",
        "unknown key (allowed: c_b, c_vv, c_vw, c_wv, c_ww, interpolation, k_b, k_bnl, k_vv, k_vw, "
        "k_wv, k_ww, position, sfd, speed_rpm); did you mean 'k_bnl'?",
    ),
    "missing_shaft": ("shaft", "missing"),
    "missing_kb": ("supports.s1.k_b", "missing"),
    "typo_kb_required": (
        "supports.s1.kb",
        "unknown key (allowed: c_b, c_vv, c_vw, c_wv, c_ww, "
        "interpolation, k_b, k_bnl, k_vv, k_vw, k_wv, k_ww, position, sfd, "
        "speed_rpm); did you mean 'k_b'?",
    ),  # fmt: skip
    "wrong_type_length": ("shaft[0].length", "expected a number, got str"),
    "bool_as_number": ("masses.d1.m", "expected a number, got bool"),
    "negative_length": ("shaft[1].length", "must be > 0"),
    "zero_radius": ("shaft[0].outer_radius", "must be > 0"),
    "inner_ge_outer": ("shaft[0].inner_radius", "less than outer_radius"),
    "negative_E": ("material.E", "must be > 0"),
    "zero_rho_section": ("shaft[0].material.rho", "must be > 0"),
    "no_material": ("shaft[0].material", "no top-level material"),
    "zero_mass": ("masses.d1.m", "must be > 0"),
    "negative_stiffness": ("supports.s1.k_b", "negative stiffness"),
    "support_outside": ("supports.s2.position", "outside the shaft (0 … 1 m)"),
    "mass_outside": ("masses.d1.position", "outside the shaft"),
    "unbalance_outside": ("unbalance.u1.position", "outside the shaft"),
    "duplicate_support": ("supports.s1", "duplicate key (line 7, first at line 5)"),
    "duplicate_field": ("masses.d1.m", "duplicate key"),
    "duplicate_field_flow": (
        "masses.d1.m",
        "duplicate key (line 5, column 31, first at column 23)",
    ),  # fmt: skip
    "duplicate_name_mass_support": ("supports.b1", "duplicate name"),
    "unbalance_unknown_mass": ("unbalance.u1.at", "no mass named 'c6'"),
    "unbalance_at_and_position": ("unbalance.u1", "exactly one of"),
    "unbalance_phase_radians_key": ("unbalance.u1.phase", "did you mean 'phase_deg'?"),
    "unbalance_zero_me": ("unbalance.u1.me", "must be > 0 (got 0)"),
    "damping_unknown_kind": ("damping.hysteretic", "unknown damping kind"),
    "damping_missing_beta": ("damping.rayleigh.beta", "missing"),
    "sfd_zero_clearance": ("supports.s1.sfd.C", "must be > 0"),
    "sfd_missing_mu": ("supports.s1.sfd.mu", "missing"),
    "syntax_error": ("line 3, column 6", "YAML syntax error"),
    "bad_indentation": ("line 5, column 4", "YAML syntax error"),
    "supports_as_list": ("supports", "expected a mapping"),
    "infinite_value": ("material.E", "must be finite"),
    "mesh_zero_element": ("mesh.max_element_length", "must be > 0"),
    "not_a_mapping": ("", "must be a mapping"),
    # issue 13: the corpus grown to every field the loader checks (one defect per file)
    "mesh_too_fine": ("mesh.max_element_length", "gives 2e+07 elements over the 1 m shaft"),
    # a new user's slips: the shaft in mm blamed the mesh; a key in the wrong case had no hint
    "shaft_length_mm": ("shaft[0].length", "600 m makes a 600 m shaft (2e+04 elements"),
    "sfd_lowercase_clearance": ("supports.s1.sfd.c", "did you mean 'C'?"),
    "support_name_with_dot": ("supports.s.1", "not a usable name"),
    "mass_name_digits": ("masses.1", "not only digits"),
    "top_key_with_newline": ("['mesh\\n']", "did you mean 'mesh'?"),
    "sfd_negative_viscosity": ("supports.s1.sfd.mu", "must be > 0 (got -0.03)"),
    "sfd_as_number": ("supports.s1.sfd", "expected a mapping of SFD fields, got float"),
    "sfd_unknown_film": ("supports.s1.sfd.film", "unknown film model 'full'"),
    "shaft_empty": ("shaft", "non-empty list of sections"),
    "section_not_mapping": ("shaft[0]", "expected a mapping of ShaftSection fields"),
    "masses_as_list": ("masses", "expected a mapping name → {fields}, got list"),
    "unbalance_missing_me": ("unbalance.u1.me", "missing"),
    "unbalance_not_mapping": ("unbalance.u1", "expected a mapping"),
    "damping_modal_zeta_ge_1": ("damping.modal.zeta", "must be < 1"),
    "damping_two_kinds": ("damping", "expected {rayleigh: {alpha, beta}}"),
    "damping_negative_alpha": ("damping.rayleigh.alpha", "must be ≥ 0"),
    "damping_rayleigh_bad_stiffness": ("damping.rayleigh.stiffness", "'bearings'"),
    "material_unknown_key": ("material.yield_strength", "unknown key (allowed: E, G, name,"),
    "support_position_text": ("supports.s1.position", "expected a number, got str 'left end'"),
    "merge_tolerance_negative": ("mesh.merge_tolerance", "must be ≥ 0"),
    "name_not_string": ("name", "expected a string, got list"),
    "tab_indentation": ("line 6, column 1", "found character '\\t' that cannot start"),
    "empty_file": ("", "must be a mapping"),
    "cubic_negative": ("supports.s1.k_bnl", "softening"),
    "position_nan": ("supports.s1.position", "must be finite, got nan"),
    "inner_radius_negative": ("shaft[0].inner_radius", "must be ≥ 0"),
    "mass_negative_inertia": ("masses.d1.J_d", "must be ≥ 0"),
    "seal_values_unequal": ("seals.l1.k_vv", "expected 3 values (one per speed_rpm), got 2"),
    "seal_values_without_speeds": ("seals.l1.k_vv", "needs speed_rpm"),
    "support_negative_speed": ("supports.s1.speed_rpm", "speeds must be ≥ 0 rpm, got -100"),
    "gravity_negative": ("gravity.g", "must be ≥ 0"),
    "static_load_outside": ("static_loads.f1.position", "outside the shaft"),
    "static_load_unknown_at": ("static_loads.f1.at", "no mass or support named 'gear'"),
    "anchor_undefined": ("line 6, column 14", "found undefined alias 'disk'"),
    # first-hour trial (issue 13): slips and impossible rest states that used to pass `check`
    "sfd_clearance_in_mm": (
        "supports.left.sfd.C",
        "C = 0.1 m must be below the damper radius R = 0.04 m (C in mm? 0.1 mm is C: 0.0001",
    ),
    "sfd_clearance_in_um": ("supports.s1.sfd.C", "(C in µm? 100 µm is C: 0.0001; all SI, m)"),
    "gravity_journal_on_housing": (
        "supports.s1.sfd",
        "ε at rest = 1.94 ≥ 1: the journal rests 96.77 µm from its housing centre",
    ),
    "gravity_not_held": ("supports", "not held against its gravity: no support has stiffness"),
    "gravity_on_a_pivot": ("supports", "only s1 has stiffness, at one axial position (a pivot)"),
    "sfd_offset_outside_clearance": ("supports.s1.sfd", "ε at rest = 2 ≥ 1"),
}

BAD_STUDIES = {
    "study_unknown_analysis_key": ("analysis.delay", "did you mean 'delay_s'?"),
    "study_unknown_analysis_type": ("analysis.type", "unknown analysis 'frequency_response'"),
    "study_missing_model": ("model", "missing"),
    "study_model_file_missing": ("model", "is read relative to the study file's folder"),
    "study_unknown_top_key": ("parameters", "unknown key"),
    "study_zip_unequal": ("grid.zip", "equal lengths"),
    "study_grid_unknown_support": ("grid.product.supports.support9.k_b", "no key 'support9'"),
    "study_grid_bad_value": ("supports.left.k_b", "set by"),
    "study_override_bad_sfd": ("supports.left.sfd.C", "overrides"),
    "study_grid_not_list": ("grid.product.supports.left.k_b", "non-empty list"),
    "study_grid_unknown_kind": ("grid.cartesian", "unknown key"),
    "study_option_wrong_type": ("analysis.speeds_rpm", "expected a list of numbers, got str"),
    "study_outputs_unknown_node": ("outputs.nodes[1]", "no support or mass 'support3'"),
    # a ROSS user's slips: a node name in the wrong case got no hint
    "study_outputs_node_wrong_case": ("outputs.nodes[1]", "did you mean 'disk'?"),
    "study_override_letter_o_for_zero": ("overrides.masses.dO.m", "did you mean 'd0'?"),  # not d1
    "study_bad_name": ("study", "a folder"),
    "study_duplicate_grid_key": ("grid.product.supports.left.k_b", "duplicate key"),
    "study_missing_analysis_type": ("analysis.type", "missing"),
    # values rejected by an analysis' Options.__post_init__ (a ValueError), placed at the field
    "study_hb_speed_range_reversed": ("analysis.speed_range_rpm", "must be increasing"),
    "study_hb_negative_harmonics": ("analysis.n_harmonics", "n_harmonics must be ≥ 1"),
    "study_hb_orbit_speed_outside": ("analysis.orbit_speeds_rpm", "1000 … 6000 rpm"),
    "study_time_too_few_steps": ("analysis.steps_per_revolution", "21% at 4"),
    "study_time_unknown_integrator": ("analysis.integrator", "must be newmark, idas or cvodes"),
    "study_campbell_bad_counts": ("analysis", "need n_speeds ≥ 2"),  # names three fields
    # optimise design variables: checked at load, against the model too
    "study_optimise_no_variables": ("analysis.variables", "at least one design variable"),
    "study_optimise_unknown_field": ("analysis.variables[0].name", "field must be position"),
    "study_optimise_unknown_support": ("analysis.variables[0].name", "no support 'support2'"),
    "study_optimise_support_without_sfd": ("analysis.variables[0].name", "left has no SFD"),
    "study_optimise_bounds_reversed": ("analysis.variables[0]", "lower 1e+07 must be below"),
    "study_optimise_limit_in_um": ("analysis.limits.amplitude_disk", "25 µm is 2.5e-05"),
    # the model's own rules at the ends of a variable's range (first-hour trial: check said OK)
    "study_optimise_clearance_above_radius": ("analysis.variables[0].upper", "R = 0.025 m"),
    "study_optimise_negative_stiffness": ("analysis.variables[0].lower", "is negative"),
    "study_optimise_position_off_shaft": ("analysis.variables[0]", "leaves the shaft (0 … 0.5 m)"),
    "study_optimise_initial_outside": ("analysis.variables[0].initial", "outside [lower, upper]"),
    "study_optimise_unknown_objective_node": ("analysis.objective_nodes[0]", "'disc'"),
    "study_optimise_reference_not_a_variable": (
        "analysis.reference_design.supports.right.k_b",
        "not a design variable",
    ),
    "study_not_a_mapping": ("", "a study file must be a mapping"),
    "study_name_with_slash": ("study", "'a/b': use letters, digits"),
    "study_grid_empty_list": ("grid.product.supports.left.k_b", "non-empty list"),
    "study_override_unknown_support": ("overrides.supports.nosuch.k_b", "no key 'nosuch'"),
    "study_override_empty_component": ("overrides.supports..k_b", "empty component"),
    "study_grid_varies_type": ("grid", "analysis.type cannot vary"),
    "study_grid_key_twice": ("grid.zip.supports.left.k_b", "also in grid.product"),
    "study_hb_eps_limit_ge_1": ("analysis.eps_limit", "must be in (0, 1), got 1.2"),
    "study_hb_n_time_aliasing": ("analysis", "n_time must be 0 (auto) or ≥ 2 n_harmonics + 1"),
    "study_hb_zero_step": ("analysis.max_step_rpm", "must be > 0"),
    "study_outputs_figures_text": ("outputs.figures", "expected true or false, got str 'yes'"),
    "study_analysis_not_mapping": ("analysis", "expected a mapping, got str"),
    "study_python_module_missing": ("analysis.type", "is not available"),
    "study_grid_duplicate_values": ("grid", "two cases have the same values"),
    "study_description_number": ("description", "expected a string, got int 42"),
    "study_model_is_a_study": ("model", "is a study file, not a model"),
    "study_sweep_reversed_range": ("analysis.speed_range_rpm", "must be increasing"),
    "study_override_journal_on_housing": (
        "supports.s1.sfd",
        "ε at rest = 1.94 ≥ 1",  # "(set by …: overrides)": test_rest_error_names_the_override
    ),
    "study_grid_path_typo": ("grid.product.support.left.k_b", "did you mean 'supports'?"),
    "study_api684_range_outside": (
        "analysis.speed_range_rpm",
        "1000 … 6000 rpm must contain the operating range 8000 … 12000 rpm",
    ),
    "study_api684_unknown_load_support": (
        "analysis.load_supports[0]",
        "no support named 'lefft' (have: left, right)",
    ),
    "study_unbalance_position_outside": (
        "analysis.positions[0]",
        "0.9 m is outside the shaft (0 … 0.5 m)",
    ),
}


@pytest.fixture(autouse=True)
def _fake_analysis_importable(monkeypatch):
    monkeypatch.syspath_prepend(str(Path(__file__).parent))  # `type: python:_fake_analysis`


def test_every_bad_file_is_in_a_table():
    names = {p.stem for p in BAD.glob("*.yaml")}
    assert names == set(BAD_MODELS) | set(BAD_STUDIES)
    assert len(BAD_MODELS) >= 15 and len(names) >= 60  # issue 13: a corpus of at least 60


@pytest.mark.parametrize("name", sorted(BAD_MODELS))
def test_bad_model(name):
    path, words = BAD_MODELS[name]
    file = BAD / f"{name}.yaml"
    with pytest.raises(InputError) as err:
        load_model(file)
    assert err.value.file == str(file)
    assert err.value.path == path
    assert words in err.value.reason
    where = f"{file}: {path}" if path else str(file)
    assert str(err.value) == f"{where}: {err.value.reason}"
    assert "\n" not in str(err.value)


@pytest.mark.parametrize("name", sorted(BAD_STUDIES))
def test_bad_study(name):
    path, words = BAD_STUDIES[name]
    with pytest.raises(InputError) as err:
        load_study(BAD / f"{name}.yaml")
    assert err.value.path == path
    assert words in err.value.reason
    assert "\n" not in str(err.value)


def test_model_errors_from_a_study_name_the_model_file_and_the_grid_case():
    with pytest.raises(InputError) as err:
        load_study(BAD / "study_grid_bad_value.yaml")
    assert err.value.file == str(GOOD / "small_rotor.yaml")
    assert "study_grid_bad_value.yaml: grid case k_b=-2000000" in err.value.reason


def test_good_model_values():
    """Each number as written in small_rotor.yaml; phase 90° → π/2 rad; 1e6 (no dot) a float."""
    m = load_model(GOOD / "small_rotor.yaml")
    assert m.name == "small_rotor" and m.length == pytest.approx(0.5)
    assert [s.inner_radius for s in m.sections] == [0.0, 0.002]
    assert all(s.material.E == 2.1e11 and s.material.rho == 7850 for s in m.sections)
    assert m.support("left").k_b == 1.0e6 and isinstance(m.support("left").k_b, float)
    assert m.support("right").c_b == 50.0 and m.support("right").sfd is None
    assert m.mass("disk").J_p == 0.0616
    (u,) = m.unbalances
    assert (u.position, u.me, u.phase) == (0.25, 1.0e-4, math.pi / 2)
    assert (m.damping.kind, m.damping.alpha, m.damping.beta) == ("rayleigh", 1.0, 1.0e-5)
    assert m.mesh.max_element_length == 0.05 and m.mesh.merge_tolerance == 3e-3  # default


def test_section_material_overrides_the_default(tmp_path):
    text = (
        (GOOD / "small_rotor.yaml")
        .read_text()
        .replace(
            "inner_radius: 0.002}",
            "inner_radius: 0.002, material: {name: ti, E: 1.1e11, rho: 4430}}",
        )
    )
    (tmp_path / "m.yaml").write_text(text)
    m = load_model(tmp_path / "m.yaml")
    assert m.sections[0].material.name == "steel"
    assert (m.sections[1].material.name, m.sections[1].material.E) == ("ti", 1.1e11)


def test_overrides_dotted_paths():
    """Overrides land where the path says, add a new last key, and name a wrong path."""
    m = load_model(
        GOOD / "small_rotor.yaml",
        {
            "supports.left.sfd": {"mu": 0.03, "R": 0.025, "L": 0.005, "C": 5e-5},
            "shaft.1.length": 0.3,
        },
    )
    assert m.support("left").sfd.C == 5e-5 and m.length == pytest.approx(0.55)
    data = read_yaml(GOOD / "small_rotor.yaml")
    assert apply_overrides(data, {"shaft[0].outer_radius": 0.02}, "f", "o")["shaft"][0] == {
        "length": 0.25,
        "outer_radius": 0.02,
    }
    assert data["shaft"][0]["outer_radius"] == 0.01  # the input is not modified
    with pytest.raises(InputError, match="o.supports.lft.k_b: no key 'lft'"):
        apply_overrides(data, {"supports.lft.k_b": 1.0}, "f", "o")
    with pytest.raises(InputError, match="index 5 out of range"):
        apply_overrides(data, {"shaft.5.length": 1.0}, "f", "o")


def test_yaml_merge_keys_are_not_duplicates(tmp_path):
    """`<<: *base` followed by an explicit key is YAML's override idiom, not a duplicate."""
    (tmp_path / "a.yaml").write_text("base: &b {x: 1, y: 2}\nuse: {<<: *b, y: 3}\n")
    assert read_yaml(tmp_path / "a.yaml")["use"] == {"x": 1, "y": 3}


@dataclass(frozen=True)
class _Inner:
    a: float


@dataclass(frozen=True)
class _Opts:
    span: tuple[float, float]
    n: int = 3
    tag: str | None = None
    values: tuple[float, ...] = ()
    inner: _Inner | None = None


def test_from_mapping_types():
    o = from_mapping(_Opts, {"span": [1, 2.5], "values": [1, 2], "inner": {"a": 3}}, "f", "x")
    assert o == _Opts(span=(1.0, 2.5), values=(1.0, 2.0), inner=_Inner(3.0))
    cases = [
        ({"span": [1]}, "x.span: expected a list of 2 numbers, got 1 items"),
        ({"span": [1, "b"]}, r"x.span\[1\]: expected a number"),
        ({"span": [1, 2], "n": 2.0}, "x.n: expected an integer"),
        ({"span": [1, 2], "n": True}, "x.n: expected an integer"),
        ({"span": [1, 2], "inner": {"b": 1}}, "x.inner.b: unknown key"),
        ({"span": [1, 2], "tag": 5}, "x.tag: expected a string"),
        ({}, "x.span: missing"),
        ({"span": [1, 2], "m": 1}, r"x.m: unknown key \(allowed: inner, n, span, tag, values\)"),
    ]
    for data, message in cases:
        with pytest.raises(InputError, match=message):
            from_mapping(_Opts, data, "f", "x")


def test_grid_expansion_product_times_zip():
    """3 product values × 2 zip rows = 6 cases, in product-major order, ids from the values."""
    grid = {"product": {"a.k": [1, 2, 3]}, "zip": {"b.k": [10, 20], "c": [0.5, 1e-5]}}
    cases = expand_grid(grid, "f")
    assert [v for _, v in cases][:2] == [
        {"a.k": 1, "b.k": 10, "c": 0.5},
        {"a.k": 1, "b.k": 20, "c": 1e-5},
    ]
    assert len(cases) == 6 and len({i for i, _ in cases}) == 6
    assert cases[1][0] == "a.k=1__b.k=20__c=1e-05"
    assert expand_grid(None, "f") == [("base", {})]


def test_case_ids_are_filesystem_safe_and_short():
    long = {f"supports.s{i}.sfd.C": [1e-5 * i] * 3 for i in range(20)}
    case_id = case_id_of(long)
    assert len(case_id) <= 120 and case_id == case_id_of(dict(long))
    assert case_id_of({"outputs.name": "a/b c"}) == "name=a-b-c"


def test_study_loads(capsys):
    s = load_study(GOOD / "fake_study.yaml")
    assert (s.name, s.analysis_type, len(s.cases)) == ("fake_grid", "python:_fake_analysis", 6)
    assert s.options.speeds_rpm == (1000.0, 2000.0)
    assert s.outputs.nodes == ("left", "disk") and s.outputs.figures is False
    first = s.cases[0].model
    assert first.support("left").sfd.C == 5.0e-5  # override, then the grid on top
    assert [c.model.mass("disk").m for c in s.cases] == [10.0, 20.0] * 3
    assert sys.modules.get("_fake_analysis") is not None


def test_grid_over_analysis_options(tmp_path):
    """`analysis.<field>` grid paths vary the Options per case; bad values name the case."""
    (tmp_path / "small_rotor.yaml").write_text((GOOD / "small_rotor.yaml").read_text())
    text = (
        "study: opt\nmodel: small_rotor.yaml\n"
        "grid: {product: {analysis.delay_s: [0, 0.5], supports.left.k_b: [1.0e6, 2.0e6]}}\n"
        "analysis: {type: 'python:_fake_analysis', speeds_rpm: [1000]}\n"
    )
    (tmp_path / "s.yaml").write_text(text)
    s = load_study(tmp_path / "s.yaml")
    assert [c.options.delay_s for c in s.cases] == [0.0, 0.0, 0.5, 0.5]
    assert [c.model.support("left").k_b for c in s.cases] == [1e6, 2e6] * 2
    assert all(c.options.speeds_rpm == (1000.0,) for c in s.cases)
    assert s.cases[2].case_id == "delay_s=0.5__k_b=1000000"
    (tmp_path / "s.yaml").write_text(text.replace("[0, 0.5]", "[0, fast]"))
    with pytest.raises(InputError, match=r"analysis.delay_s: expected a number.*grid case delay_s"):
        load_study(tmp_path / "s.yaml")
