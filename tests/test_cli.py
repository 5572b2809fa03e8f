"""The ``rotordesign`` command line: exit codes, messages, summaries and JSON output.

References: hand counts for ``check`` (small_rotor.yaml: sections of 0.25 m at ≤ 0.05 m elements
→ 11 nodes, 44 DOFs; shaft mass π r² L ρ), the analytic pinned–pinned Euler–Bernoulli frequency
for ``modal`` (f₁ = π/(2L²) √(EI/ρA) = 81.25 Hz), and the Python API for ``--json``.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

from rotordesign.cli import main

TESTS = Path(__file__).parent
GOOD, BAD = TESTS / "data" / "good", TESTS / "data" / "bad"
ENV = dict(os.environ, PYTHONPATH=os.pathsep.join([str(TESTS), str(TESTS.parent)]))


def cli(*args: str) -> subprocess.CompletedProcess:
    cmd = [sys.executable, "-m", "rotordesign.cli", *args]
    return subprocess.run(cmd, capture_output=True, text=True, env=ENV, timeout=120)


@pytest.fixture(autouse=True)
def _fake_analysis_importable(monkeypatch):
    monkeypatch.syspath_prepend(str(TESTS))


def test_help_and_version_import_nothing_heavy():
    """--help is fast because nothing numeric is imported before a command runs."""
    code = (
        "import sys, contextlib, io\n"
        "from rotordesign import cli\n"
        "with contextlib.suppress(SystemExit), contextlib.redirect_stdout(io.StringIO()):\n"
        "    cli.main(['--help'])\n"
        "print(sorted(m for m in ('numpy', 'scipy', 'casadi', 'matplotlib', 'yaml')"
        " if m in sys.modules))\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=ENV)
    assert done.stdout.strip() == "[]", done.stderr
    help_run = cli("--help")
    assert help_run.returncode == 0 and "check" in help_run.stdout and "run" in help_run.stdout
    assert cli("--version").stdout.strip() == "rotordesign 0.1.0"


@pytest.mark.parametrize("name", sorted(p.stem for p in BAD.glob("*.yaml")))
def test_bad_files_exit_2_with_one_line(name, capsys):
    file = str(BAD / f"{name}.yaml")
    assert main(["check", file]) == 2
    out, err = capsys.readouterr()
    assert err.startswith("error: ") and err.count("\n") == 1 and ": " in err
    assert out == ""


def test_bad_file_in_a_real_process_has_no_traceback():
    file = BAD / "support_outside.yaml"
    for command in (["check"], ["modal"], ["run", "--out", "/nonexistent/never"]):
        done = cli(*command, str(file))
        want = f"error: {file}: supports.s2.position: 1.2 m is outside"
        if command[0] == "run":
            want = f"error: {file}: not a study file"
        assert done.returncode == 2 and done.stderr.startswith(want), done.stderr
        assert "Traceback" not in done.stderr
    done = cli("run", str(BAD / "study_grid_bad_value.yaml"), "--out", "/nonexistent/never")
    assert done.returncode == 2 and "grid case k_b=-2000000" in done.stderr


def test_check_model_summary(capsys):
    assert main(["check", str(GOOD / "small_rotor.yaml")]) == 0
    out = capsys.readouterr().out
    shaft = math.pi * 7850 * 0.25 * (0.01**2 + 0.01**2 - 0.002**2)
    assert "nodes:     11   DOFs: 44" in out
    assert "masses:    1 (12.3 kg)" in out and "supports:  2" in out
    assert f"total mass: {shaft + 12.3:.4g} kg" in out


def test_check_study_summary(capsys):
    assert main(["check", str(GOOD / "fake_study.yaml")]) == 0
    out = capsys.readouterr().out
    assert "fake_grid (6 cases), analysis python:_fake_analysis" in out
    assert "case left.k_b=1000000__right.k_b=1000000__m=10" in out


def test_modal_pinned_shaft_matches_euler_bernoulli(capsys):
    """Rigid-ish supports (1e13 N/m) at the ends of a uniform shaft: a pinned–pinned beam."""
    from rotordesign.analyses.modal import critical_speeds, natural_frequencies
    from rotordesign.model.yaml_io import load_model

    assert main(["modal", str(GOOD / "pinned_shaft.yaml"), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    f1 = math.pi / 2 * math.sqrt(2.1e11 * 0.02**2 / (4 * 7850))  # L = 1 m
    first = out["natural_frequencies"][:2]
    assert {m["whirl"] for m in first} == {"forward", "backward"}  # the doubled pair at Ω = 0
    for mode in first:
        assert mode["hz"] == pytest.approx(f1, rel=2e-3)  # rotary inertia lowers it ≈ 0.06 %
        assert mode["rpm"] == pytest.approx(60 * mode["hz"])
    (crit,) = out["critical_speeds"]  # only the first is below 10000 rpm
    assert crit["whirl"] == "forward" and crit["rpm"] == pytest.approx(60 * f1, rel=2e-3)
    model = load_model(GOOD / "pinned_shaft.yaml")
    api = natural_frequencies(model, 0.0)
    assert [m["hz"] for m in out["natural_frequencies"]] == [m.hz for m in api]
    assert crit["hz"] == critical_speeds(model, (0.0, 10000.0), n=3)[0].hz


def test_modal_table_and_speed(capsys):
    assert main(["modal", str(GOOD / "small_rotor.yaml"), "--speed", "3000", "--modes", "4"]) == 0
    out = capsys.readouterr().out
    assert "natural frequencies at 3000 rpm" in out and "critical speeds in" in out
    assert len([line for line in out.splitlines() if "ward" in line]) >= 4


def test_run_command_summary_and_exit_codes(tmp_path):
    study = tmp_path / "s.yaml"
    (tmp_path / "small_rotor.yaml").write_text((GOOD / "small_rotor.yaml").read_text())
    study.write_text(
        "study: cli_run\nmodel: small_rotor.yaml\n"
        "grid: {product: {supports.left.k_b: [1.0e6, 9.0e6]}}\n"
        "analysis: {type: 'python:_fake_analysis', fail_above_kb: 5.0e6}\n"
    )
    done = cli("run", str(study), "--out", str(tmp_path / "r"), "--jobs", "1", "--no-figures")
    assert done.returncode == 1, done.stderr  # one case failed
    assert "2 cases - 1 done, 0 skipped, 1 failed" in done.stdout
    assert "RuntimeError: k_b sum 1e+07 above 5e+06" in done.stdout
    # no scheduler listens on port 1: without dask installed the message names the missing
    # package, with it the unreachable address — both a usage error (exit 2), no traceback
    missing = cli("run", str(study), "--scheduler", "tcp://127.0.0.1:1", "--out", str(tmp_path))
    assert missing.returncode == 2, missing.stderr
    assert "Traceback" not in missing.stderr
    assert (
        "needs dask.distributed" in missing.stderr
        or "cannot connect to a Dask scheduler" in missing.stderr
    )


def test_model_validity_error_exits_1_without_traceback(monkeypatch, capsys):
    """A solver-side failure (here ε ≥ 1 raised by the modal code) is a message and exit 1."""
    import rotordesign.analyses.modal as modal
    from rotordesign.system import ModelValidityError

    def fail(*_args, **_kw):
        raise ModelValidityError("support1 SFD", "ε", 1.02, 1.0, "at 3000 rpm")

    monkeypatch.setattr(modal, "natural_frequencies", fail)
    file = GOOD / "small_rotor.yaml"
    assert main(["modal", str(file)]) == 1
    err = capsys.readouterr().err
    # first-hour trial: the file and the reason, no exception class name (was "error:
    # ModelValidityError: support1 SFD: ..."; this assertion failed before the fix)
    assert err.startswith(f"error: {file}: support1 SFD: ε = 1.02") and "at 3000 rpm" in err
    assert "Error" not in err and err.count("\n") == 1


def test_a_bug_keeps_its_traceback(monkeypatch):
    """Only input and solver errors are turned into messages; a TypeError is a bug to see."""
    import rotordesign.analyses.modal as modal

    monkeypatch.setattr(modal, "natural_frequencies", lambda *a, **k: None + 1)
    with pytest.raises(TypeError):
        main(["modal", str(GOOD / "small_rotor.yaml")])


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["--modes", "0"], "argument --modes: expected a whole number ≥ 1, got '0'"),
        (["--modes", "-2"], "argument --modes: expected a whole number ≥ 1, got '-2'"),
        (["--range", "5000", "100"], "error: --range: expected 0 ≤ MIN < MAX [rpm], got 5000 100"),
        (["--range", "-5", "100"], "error: --range: expected 0 ≤ MIN < MAX"),
    ],
)
def test_modal_rejects_empty_requests(args, words, capsys):
    """No mode wanted, or an empty speed range: a usage error (exit 2), not an empty table."""
    try:
        code = main(["modal", str(GOOD / "small_rotor.yaml"), *args])
    except SystemExit as e:  # argparse's own usage errors
        code = e.code
    out, err = capsys.readouterr()
    assert code == 2 and words in err and out == ""


def test_bad_option_values_in_a_real_process_have_no_traceback():
    """Values refused by an analysis' Options (ValueError in __post_init__) and optimise design
    variables unknown to the model: exit 2, one line naming the field, for check and run."""
    cases = {
        "study_hb_speed_range_reversed": "analysis.speed_range_rpm: speed_range_rpm must be",
        "study_time_unknown_integrator": "analysis.integrator: integrator must be newmark",
        "study_optimise_unknown_support": "analysis.variables[0].name: supports.support2.k_b: no",
    }
    for name, want in cases.items():
        file = BAD / f"{name}.yaml"
        for command in (["check"], ["run", "--out", "/nonexistent/never"]):
            done = cli(*command, str(file))
            assert done.returncode == 2, done.stderr
            assert done.stderr == f"error: {file}: {want}" + done.stderr.split(want, 1)[1]
            assert done.stderr.count("\n") == 1 and "Traceback" not in done.stderr


@pytest.mark.parametrize("where", ["file", "below_a_file"])
def test_run_with_out_on_a_file_is_one_line_exit_2(tmp_path, where, capsys):
    """Issue 13 item 4: `run STUDY --out FILE` printed a 41-line traceback ending in
    NotADirectoryError. Now: exit 2, one line naming the --out path and what is wrong, and
    nothing run (every study is checked before any case starts)."""
    (tmp_path / "small_rotor.yaml").write_text((GOOD / "small_rotor.yaml").read_text())
    study = tmp_path / "s.yaml"
    study.write_text(
        "study: s\nmodel: small_rotor.yaml\nanalysis: {type: 'python:_fake_analysis'}\n"
    )
    blocker = tmp_path / "results.txt"
    blocker.write_text("not a folder\n")
    out = blocker if where == "file" else blocker / "sub"
    assert main(["run", str(study), "--out", str(out)]) == 2
    stdout, err = capsys.readouterr()
    assert err == f"error: {out}: cannot write results here: {blocker} is a file, not a folder\n"
    assert stdout == ""


def test_run_into_an_unwritable_folder_is_one_line_exit_2(tmp_path, monkeypatch, capsys):
    """A results folder that cannot be written (read-only file system or permissions; simulated,
    since the tests may run as root): exit 2 with the system's reason, no traceback."""
    (tmp_path / "small_rotor.yaml").write_text((GOOD / "small_rotor.yaml").read_text())
    study = tmp_path / "s.yaml"
    study.write_text(
        "study: s\nmodel: small_rotor.yaml\nanalysis: {type: 'python:_fake_analysis'}\n"
    )

    def read_only(self, *args, **kwargs):
        raise PermissionError(13, "Permission denied", str(self))

    monkeypatch.setattr(Path, "touch", read_only)
    assert main(["run", str(study), "--out", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err
    assert err == f"error: {tmp_path / 'r'}: cannot write results here: Permission denied\n"


SUSPICIOUS = TESTS / "data" / "suspicious"
SLIPS = {  # file -> the field each units slip is reported at (issue 13 item 5)
    "sfd_clearance_ratio": "supports.left.sfd.C: C/R = 0.025 is outside",
    "sfd_long_land": "supports.left.sfd.L: L/D = 1.25 is above 0.5",
    "shaft_radii_in_mm": "shaft: the rotor weighs 1.21e+06 kg",
    "density_in_g_per_cm3": "material.rho: density 7.85 kg/m³ is outside",
    "modulus_in_GPa": "material.E: Young's modulus 210 Pa is outside",
    "stiffness_in_N_per_mm": "supports.left.k_b: support stiffness 1 N/m is outside",
    "viscosity_in_cP": "supports.left.sfd.mu: oil viscosity 30 Pa s is outside",
    "unbalance_in_g_mm": "unbalance.u1.me: me = 100 kg m moves the mass centre",
    "mesh_in_mm": "mesh.max_element_length: 50 m is longer than the shaft (0.5 m)",
    "bearing_table_negative_at_rest": "supports.right.k_vv: the table starts at 3000 rpm and "
    "extrapolates to -1e+06 N/m at rest",
}


@pytest.mark.parametrize("name", sorted(SLIPS))
def test_check_warns_about_units_slips(name, capsys):
    """Issue 13 item 5: a clearance in mm, radii in mm (a 1.2e6 kg rotor), ... gave `check ...
    OK`. Now a warning naming the file, the field and the suspect number (still exit 0: the
    model is valid). Reference: each file is tests/data/good/small_rotor.yaml with one number
    written in the wrong unit, and the original gives no warning."""
    file = SUSPICIOUS / f"{name}.yaml"
    assert main(["check", str(file)]) == 0
    out, err = capsys.readouterr()
    assert f"warning: {file}: {SLIPS[name]}" in err
    n = err.count("warning: ")
    assert out.splitlines()[-1].endswith(f"({n} warning{'s' if n > 1 else ''})")
    assert main(["check", str(GOOD / "small_rotor.yaml")]) == 0
    out, err = capsys.readouterr()
    assert err == "" and out.splitlines()[-1].endswith(": OK")


def test_every_committed_study_is_plausible():
    """No false alarm on the project's own studies (the paper rotor, its SFDs including the
    weak-film cases, the cubic supports) in any grid case."""
    from rotordesign.strict_yaml import read_yaml
    from rotordesign.study.schema import is_study_mapping, load_study, study_warnings

    studies = sorted((TESTS.parent / "studies").glob("*.yaml"))
    studies = [s for s in studies if is_study_mapping(read_yaml(s))]  # not the model files
    assert studies
    warned = {s.name: study_warnings(load_study(s)) for s in studies}
    # the one true alarm: the compressor studies (ROSS's compressor example and its tables)
    # run below 4000 rpm or above 11000 rpm, outside some of its bearing and seal tables
    extrapolating = {"compressor_campbell.yaml", "compressor_sfd_campbell.yaml",
                     "compressor_sfd_hb.yaml"}  # fmt: skip
    assert {n for n, w in warned.items() if w} == extrapolating
    for name in extrapolating:
        (line,) = warned[name]
        assert "beyond the speed table of" in line and "extrapolated linearly" in line


def test_a_speed_table_left_by_the_analysis_is_warned_about(tmp_path, capsys):
    """ROSS warns where its coefficient tables are used outside their speed range; rotordesign
    extrapolated without a word. Reference: the table's own first and last speeds."""
    text = (
        (GOOD / "small_rotor.yaml")
        .read_text()
        .replace(
            "left: {position: 0.0, k_b: 1e6}",
            "left: {position: 0.0, speed_rpm: [1000, 3000], k_b: [1.0e6, 2.0e6]}",
        )
    )
    (tmp_path / "m.yaml").write_text(text)
    for top, warns in ((2500, False), (4000, True)):
        analysis = f"{{type: campbell, speed_range_rpm: [1000, {top}]}}"
        (tmp_path / "s.yaml").write_text(f"study: s\nmodel: m.yaml\nanalysis: {analysis}\n")
        assert main(["check", str(tmp_path / "s.yaml")]) == 0
        err = capsys.readouterr().err
        assert ("supports.left (1000–3000 rpm)" in err) == warns, err


def test_speeds_typed_in_hz_are_warned_about(tmp_path, capsys):
    """A new user's hb study over 40–100 "rpm" (meant: Hz) ran to nanometre orbits without a
    word; now `check` warns, naming the field and the ×60 reading. Reference: the rotor's first
    natural frequency at rest from the modal analysis (30.6 Hz for this rotor): a range below
    1/20 of it warns, one at 3/25 of it does not."""
    from rotordesign.analyses.modal import natural_frequencies
    from rotordesign.model.yaml_io import load_model

    model = GOOD / "small_rotor.yaml"
    f1 = natural_frequencies(load_model(model), 0.0, n_modes=1)[0].undamped_hz
    slow = 60 * f1 / 25  # below 1/20 of it, in rpm
    (tmp_path / "s.yaml").write_text(
        f"study: s\nmodel: {model}\nanalysis: {{type: hb, speed_range_rpm: [10, {slow:.6g}]}}\n"
    )
    fine = 3 * slow
    (tmp_path / "ok.yaml").write_text(
        f"study: ok\nmodel: {model}\nanalysis: {{type: hb, speed_range_rpm: [10, {fine:.6g}]}}\n"
    )
    assert main(["check", str(tmp_path / "s.yaml")]) == 0
    err = capsys.readouterr().err
    assert "analysis.speed_range_rpm: every speed is at most" in err and "Hz instead of rpm?" in err
    assert f"({f1:.4g} Hz" in err
    assert main(["check", str(tmp_path / "ok.yaml")]) == 0
    assert "Hz instead of rpm" not in capsys.readouterr().err


def test_run_prints_the_warnings_before_any_case(tmp_path, capsys):
    (tmp_path / "m.yaml").write_text((SUSPICIOUS / "stiffness_in_N_per_mm.yaml").read_text())
    (tmp_path / "s.yaml").write_text(
        "study: s\nmodel: m.yaml\nanalysis: {type: 'python:_fake_analysis'}\n"
    )
    assert main(["run", str(tmp_path / "s.yaml"), "--out", str(tmp_path / "r")]) == 0
    out, err = capsys.readouterr()
    assert "supports.left.k_b: support stiffness 1 N/m" in err
    assert "s [1/1] base: done" in out or "s base: done" in out  # the case ran after


@pytest.mark.parametrize("speed", ["-100", "nan", "inf", "fast"])
def test_modal_refuses_a_negative_speed(speed, capsys):
    """Issue 13 item 6: `--speed -100` was accepted and swapped the whirl labels (the spin
    direction is fixed, v towards w). Now a usage error, exit 2."""
    with pytest.raises(SystemExit) as done:
        main(["modal", str(GOOD / "small_rotor.yaml"), "--speed", speed])
    assert done.value.code == 2
    assert f"argument --speed: expected a speed ≥ 0 [rpm], got '{speed}'" in capsys.readouterr().err


def test_run_of_a_model_file_alone_is_an_error(tmp_path, capsys):
    """Issue 13 item 6: `run MODEL.yaml` ran nothing and exited 0. Alone it is an input error
    (exit 2); beside a study (as in `run studies/*.yaml`) it is skipped with a note."""
    model = GOOD / "small_rotor.yaml"
    assert main(["run", str(model), "--out", str(tmp_path / "r")]) == 2
    out, err = capsys.readouterr()
    assert err.startswith(f"error: {model}: a model file, not a study: nothing to run")
    assert err.count("\n") == 1 and out == ""
    (tmp_path / "small_rotor.yaml").write_text(model.read_text())
    (tmp_path / "s.yaml").write_text(
        "study: s\nmodel: small_rotor.yaml\nanalysis: {type: 'python:_fake_analysis'}\n"
    )
    assert main(["run", str(model), str(tmp_path / "s.yaml"), "--out", str(tmp_path / "r")]) == 0
    assert f"{model}: a model file, not a study: skipped" in capsys.readouterr().out


def test_check_of_a_large_grid_warns_and_builds_each_case_cheaply(tmp_path, monkeypatch, capsys):
    """Issue 13 item 6: `check` of a 10 000-case grid took 47 s (measured again: 37-50 s CPU),
    mostly re-evaluating the dataclasses' string annotations for every case (16 per case) and
    deep-copying the model mapping once per grid key; now 6.5 s (benchmarks/bench_check.py).
    Reference, without timing: the annotations are evaluated at most once per class whatever
    the number of cases, and the size of the run is warned about."""
    import typing

    from rotordesign import typed_mapping

    typed_mapping._type_hints.cache_clear()
    calls = []
    real = typing.get_type_hints
    monkeypatch.setattr(typing, "get_type_hints", lambda cls: calls.append(cls) or real(cls))
    (tmp_path / "small_rotor.yaml").write_text((GOOD / "small_rotor.yaml").read_text())
    values = ", ".join(f"{1e6 + i:.1f}" for i in range(1001))
    (tmp_path / "s.yaml").write_text(
        "study: big\nmodel: small_rotor.yaml\n"
        f"grid: {{product: {{supports.left.k_b: [{values}]}}}}\n"
        "analysis: {type: 'python:_fake_analysis'}\n"
    )
    assert main(["check", str(tmp_path / "s.yaml")]) == 0
    out, err = capsys.readouterr()
    assert "big (1001 cases)" in out
    assert err == (
        f"warning: {tmp_path / 's.yaml'}: grid: 1001 cases, each a full "
        "'python:_fake_analysis' analysis: a large run (try a coarser grid first)\n"
    )
    assert len(calls) == len(set(calls)) < 20


def test_output_piped_into_head_ends_quietly():
    """`rotordesign modal … | head -2` printed a BrokenPipeError traceback: a reader that stops
    early is not an error. Reference: the exit status and stderr of the real pipe."""
    import subprocess
    import sys

    cmd = [
        sys.executable,
        "-m",
        "rotordesign",
        "modal",
        str(TESTS.parent / "studies/paper_rotor.yaml"),
    ]
    env = {**os.environ, "PYTHONPATH": str(TESTS.parent), "PYTHONUNBUFFERED": "1"}
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env)
    proc.stdout.close()  # the reader is gone before the table is printed (unbuffered: the
    # first print meets the closed pipe, as a long table does through `head`)
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=120) == 0, err
    assert "Traceback" not in err and "BrokenPipe" not in err


def test_modal_table_prints_no_negative_zero():
    """An undamped mode's ζ of round-off size printed as −0.0000 (a new user's remark); a real
    negative value keeps its sign. Reference: the printed strings."""
    from rotordesign.cli import _f4

    assert _f4(-1e-17) == "  0.0000" and _f4(-0.0) == "  0.0000"
    assert _f4(-0.01234) == " -0.0123" and _f4(0.5) == "  0.5000"


@pytest.mark.parametrize(("shaft", "mass"), [
    # trial D e03: the first section written in mm (length 100, radius 35)
    ([{"length": 100, "outer_radius": 35}, {"length": 0.4, "outer_radius": 0.02}], "3.02e+09"),
    # a radius alone in mm on a short section: 6.17e+03 kg, below the 1e6 kg total-mass warning
    ([{"length": 0.01, "outer_radius": 5}, {"length": 0.49, "outer_radius": 0.02}], "6.17e+03"),
])  # fmt: skip
def test_every_shaft_size_warning_names_the_rotor_mass(shaft, mass):
    """A shaft written in mm warns (the model is valid); each warning on a shaft size says
    what the rotor then weighs, so the slip is obvious. Reference: π r² L ρ by hand (35² π
    100 × 7850 = 3.02e9 kg; 5² π 0.01 × 7850 = 6.17e3 kg, plus the 0.49 m of 20 mm radius)."""
    from rotordesign.model.plausibility import plausibility_warnings
    from rotordesign.model.yaml_io import model_from_mapping

    supports = {"a": {"position": 0.0, "k_b": 1e7}, "b": {"position": 0.1, "k_b": 1e7}}
    data = {"name": "t", "material": {"E": 2.1e11, "rho": 7850}, "shaft": shaft,
            "mesh": {"max_element_length": 1.0}, "supports": supports}  # fmt: skip
    found = plausibility_warnings(model_from_mapping(data, "t.yaml"))
    sizes = [w for w in found if "shaft radius" in w or "long, above" in w or "weighs" in w]
    assert sizes and all(f"the rotor weighs {mass} kg" in w for w in sizes), found


def test_a_warning_on_a_value_the_study_set_names_the_study(tmp_path, capsys):
    """An SFD added by a study's overrides with its geometry in mm: the warnings named the
    model file only, which has no SFD (a ROSS user searched it); errors already said "set by".
    Reference: the study file's own overrides (the field set there, and one that is not)."""
    (tmp_path / "m.yaml").write_text(
        (GOOD / "small_rotor.yaml").read_text().replace("E: 2.1e11", "E: 2.1e5")  # GPa slip
    )
    (tmp_path / "s.yaml").write_text(
        "study: s\nmodel: m.yaml\noverrides:\n"
        "  supports.left.sfd: {mu: 0.03, R: 30, L: 12, C: 0.1}\n"
        "analysis: {type: 'python:_fake_analysis'}\n"
    )
    assert main(["check", str(tmp_path / "s.yaml")]) == 0
    err = capsys.readouterr().err.splitlines()
    (r_line,) = [w for w in err if "supports.left.sfd.R:" in w]
    assert r_line.endswith(f"(set by {tmp_path / 's.yaml'}: overrides)")
    (e_line,) = [w for w in err if "material.E:" in w]
    assert "set by" not in e_line  # the model's own number
