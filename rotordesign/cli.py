"""The ``rotordesign`` command, kept thin: parse, load, run, print; heavy imports inside commands.

Exit codes: 0 success; 1 a case, solve or model-validity check failed; 2 invalid input (a
one-line ``FILE: field.path: reason`` on stderr, no traceback); 130 interrupted.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from collections.abc import Sequence

from rotordesign import __version__


def main(argv: Sequence[str] | None = None) -> int:
    # Our matrices are small (~200 DOFs) and studies run cases in parallel processes: BLAS
    # threads only fight each other (a 360×360 eig measured 8.9 s instead of 0.14 s under load).
    # Set before numpy is imported; a user's explicit setting wins.
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")
    args = _parser().parse_args(argv)
    from rotordesign.errors import InputError

    try:
        return args.command(args)
    except BrokenPipeError:  # `rotordesign modal … | head`: the reader stopped, not an error
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # no 2nd one at exit
        return 0
    except InputError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except Exception as e:  # noqa: BLE001 - solver failures: a message, not a traceback
        if not _is_solver_failure(e):
            raise
        where = getattr(args, "model", None) or getattr(args, "file", None)
        print(f"error: {where + ': ' if where else ''}{_plain(e)}", file=sys.stderr)
        return 1


def _plain(e: Exception) -> str:
    """A solver failure as one line in the user's words: what failed, where and why (the
    exception's own message; its class name is for programmers, not a reason)."""
    from numpy.linalg import LinAlgError  # here, not at import: `--help` stays fast

    text = " ".join(str(e).split()) or type(e).__name__
    if isinstance(e, ArithmeticError | LinAlgError):
        text = f"numerical failure ({text}): the model's matrices may be singular or ill-scaled"
    return text


def _is_solver_failure(e: Exception) -> bool:
    # ModelValidityError (ε ≥ 1), NewmarkDivergence, CasadiIntegrationError and the HB and
    # continuation Newton failures all derive from RuntimeError; anything else is a bug and
    # keeps its traceback.
    return isinstance(e, RuntimeError | ArithmeticError | __import__("numpy").linalg.LinAlgError)


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="rotordesign",
        description="Flexible rotors with squeeze film dampers: check model and study files, "
        "modal analysis, parameter studies. File formats: docs/yaml.md.",
    )
    p.add_argument("--version", action="version", version=f"rotordesign {__version__}")
    sub = p.add_subparsers(title="commands", required=True, metavar="COMMAND")

    check = sub.add_parser("check", help="validate a model or study file and summarise it")
    check.add_argument("file", metavar="FILE.yaml")
    check.set_defaults(command=_check)

    modal = sub.add_parser("modal", help="natural frequencies and critical speeds")
    modal.add_argument("model", metavar="MODEL.yaml")
    modal.add_argument(
        "--speed",
        type=_speed_rpm,
        default=0.0,
        metavar="RPM",
        help="rotor speed for the natural frequencies [rpm] (default 0; the spin direction "
        "is fixed, v towards w, so whirl is named relative to it)",
    )
    modal.add_argument(
        "--modes", type=_positive_int, default=12, help="number of modes (default 12)"
    )
    modal.add_argument(
        "--range",
        type=float,
        nargs=2,
        default=(0.0, 10000.0),
        metavar=("MIN", "MAX"),
        help="critical-speed search range [rpm]",
    )
    modal.add_argument("--json", action="store_true", help="print JSON instead of tables")
    modal.add_argument(
        "--linearise",
        action="store_true",
        help="include the SFDs and cubic supports linearised about the static equilibrium "
        "(a weightless rotor: the centred state, where a π-film SFD is the damper "
        "π μ R L³/(2 C³))",
    )
    modal.set_defaults(command=_modal)

    imp = sub.add_parser("import-ross", help="convert a rotor saved by ROSS 3.x into a model file")
    imp.add_argument("toml", metavar="FILE.toml")
    imp.add_argument(
        "-o", "--output", required=True, metavar="MODEL.yaml", help="model file to write"
    )
    imp.set_defaults(command=_import_ross)

    run = sub.add_parser("run", help="run parameter studies (resumable: finished cases are kept)")
    run.add_argument("studies", nargs="+", metavar="STUDY.yaml")
    run.add_argument(
        "--out",
        default="results",
        metavar="DIR",
        help="results root; each study writes DIR/<study>/ (default results)",
    )
    run.add_argument(
        "--jobs",
        type=_positive_int,
        default=None,
        metavar="N",
        help="worker processes (default: one per CPU; 1 = serial)",
    )
    run.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="run cases on a Dask distributed scheduler (needs dask[distributed])",
    )
    run.add_argument("--no-figures", action="store_true", help="skip figures (CSV/JSON only)")
    run.add_argument(
        "--rerun",
        action="store_true",
        help="recompute finished cases too (each is replaced only once its new result is written)",
    )
    run.set_defaults(command=_run)
    return p


def _speed_rpm(text: str) -> float:
    # a negative speed would spin the rotor the other way and swap the whirl labels
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not 0 <= value < float("inf"):
        raise argparse.ArgumentTypeError(f"expected a speed ≥ 0 [rpm], got {text!r}")
    return value


def _positive_int(text: str) -> int:
    if not text.isdigit() or int(text) < 1:
        raise argparse.ArgumentTypeError(f"expected a whole number ≥ 1, got {text!r}")
    return int(text)


def _warn(lines: list[str]) -> None:
    for line in lines:
        print(f"warning: {line}", file=sys.stderr, flush=True)


def _load_any(path: str):
    """(study or None, model) for a model or study file."""
    from rotordesign.errors import InputError
    from rotordesign.model.yaml_io import model_from_mapping, not_a_ross_file, read_yaml
    from rotordesign.study.schema import is_study_mapping, load_study

    not_a_ross_file(path)  # a ROSS rotor file: say how to convert it (import-ross)
    data = read_yaml(path)
    if is_study_mapping(data):
        study = load_study(path)
        return study, study.model
    if not isinstance(data, dict):
        why = "a model or study file must be a mapping (name:, shaft:, supports:, ... for a "
        raise InputError(path, "", why + "model; study:, model:, analysis:, ... for a study)")
    return None, model_from_mapping(data, path)


def _check(args: argparse.Namespace) -> int:
    from rotordesign.model.assembly import assemble
    from rotordesign.model.plausibility import plausibility_warnings
    from rotordesign.strict_yaml import read_yaml
    from rotordesign.study.schema import ANALYSIS_PREFIX, study_warnings

    study, model = _load_any(args.file)
    # a grid setting model fields (C, k_b, the load, ...): each case's SFDs rest where its own
    # numbers put them, printed under the case, not the model's after overrides (no case's)
    per_case = study is not None and any(
        not k.startswith(ANALYSIS_PREFIX) for c in study.cases for k in c.values
    )
    for line in model_summary(model, rest=not per_case):
        print(line)
    if study is not None:
        print(f"study:     {study.name} ({len(study.cases)} cases), analysis {study.analysis_type}")
        for case in study.cases[:10]:
            print(f"  case {case.case_id}")
            for line in _rest_lines(case.model, assemble(case.model)) if per_case else []:
                print(f"    {line}")
        if len(study.cases) > 10:
            print(f"  ... and {len(study.cases) - 10} more")
    if study is not None:
        warnings = study_warnings(study)
    else:
        warnings = plausibility_warnings(model, read_yaml(args.file))  # the keys as written
    _warn(warnings)
    n = len(warnings)
    print(f"{args.file}: OK" + (f" ({n} warning{'s' if n > 1 else ''})" if n else ""))
    return 0


def model_summary(model, rest: bool = True) -> list[str]:
    """The lines ``check`` prints about a model (``rest``: with each SFD's ε at rest)."""
    from rotordesign.model.assembly import assemble
    from rotordesign.model.plausibility import total_mass

    rotor = assemble(model)
    total, shaft = total_mass(model)
    points = total - shaft
    sup = ", ".join(
        f"{s.name}@{s.position:g} m" + (" +SFD" if s.sfd else "") for s in model.supports
    )
    return [
        *_summary_head(model, rotor, total, shaft, points, sup),
        *_held_lines(model),
        *(_rest_lines(model, rotor) if rest else []),
    ]


def _held_lines(model) -> list[str]:
    """A line if the linear supports leave a rigid-body motion free (e.g. an SFD on k_b = 0
    beside one stiff bearing): valid for modal and time analyses, refused by harmonic balance."""
    from rotordesign.model.rest import supports_hold, why_not_held

    if supports_hold(model):
        return []
    return [
        f"held:      not by the linear supports: {why_not_held(model)}; modal analysis lists "
        "the flexible modes only, hb / fold_map / api684 / optimise refuse the model"
    ]


def _rest_lines(model, rotor) -> list[str]:
    """ε of each SFD's journal in its housing at rest (static equilibrium; 0 weightless)."""
    from rotordesign.model.rest import rest_states

    out = []
    for r in rest_states(model, rotor):
        s = model.support(r.support)
        rest = s.sfd.rest if isinstance(s.sfd.rest, str) else _rest_kind(s.sfd.rest)
        sag = math.hypot(*r.journal) * 1e6
        out.append(
            f"SFD rest:  {r.support} ε = {r.eps:.3g} ({rest}; journal {sag:.4g} µm off the "
            f"undeflected axis, C = {s.sfd.C * 1e6:.4g} µm)"
        )
    return out


def _rest_kind(rest) -> str:
    if rest.offset is not None:
        return f"offset {rest.offset[0]:g}, {rest.offset[1]:g} m"
    return f"eccentricity {rest.eccentricity:g}"


def _summary_head(model, rotor, total, shaft, points, sup) -> list[str]:
    return [
        f"model:     {model.name} ({model.length:g} m, {len(model.sections)} shaft sections"
        + (f", {len(model.sleeves)} sleeves" if model.sleeves else "")
        + f", {model.beam})",
        f"nodes:     {len(rotor.nodes)}   DOFs: {rotor.n_dof}",
        f"masses:    {len(model.masses)} ({points:.4g} kg)",
        f"supports:  {len(model.supports)} ({sup})"
        + (f"   seals: {len(model.seals)}" if model.seals else ""),
        f"unbalance: {len(model.unbalances)}   damping: {model.damping.kind}",
        f"total mass: {total:.4g} kg (shaft {shaft:.4g} kg)",
    ]


def _modal(args: argparse.Namespace) -> int:
    import math

    from rotordesign.analyses.modal import (
        critical_speeds,
        modal_system,
        natural_frequencies,
        nonlinear_note,
        rigid_body_count,
    )
    from rotordesign.errors import InputError
    from rotordesign.model.assembly import assemble

    lo, hi = args.range
    if not 0 <= lo < hi:
        raise InputError("--range", "", f"expected 0 ≤ MIN < MAX [rpm], got {lo:g} {hi:g}")
    study, model = _load_any(args.model)  # a model, or a study's model after its overrides
    if study is not None and study.model_error is not None:
        raise study.model_error  # invalid alone (its grid cases valid): no model to analyse
    rotor = assemble(model)
    system = modal_system(rotor, linearise=args.linearise)
    speed = args.speed * math.pi / 30.0
    modes = natural_frequencies(rotor, speed, n_modes=args.modes, system=system)
    lost: list = []  # crossings not followed: rows with their reason, not a failed command
    crit = critical_speeds(  # every crossing in the range (n: more than any rotor has there)
        rotor, speed_range_rpm=tuple(args.range), n=10_000, system=system, not_found=lost
    )
    how = "linearised" if args.linearise else "left out"
    nonlinear = nonlinear_note(rotor, args.linearise)
    rigid = rigid_body_count(system, speed)  # motions no linear support resists (λ ≈ 0)
    if args.json:
        out = {
            "model": model.name,
            "speed_rpm": args.speed,
            "nonlinear_elements": nonlinear,
            "rigid_body_modes": rigid,
            "natural_frequencies": [_mode_record(m) for m in modes],
            "critical_speeds": [
                {
                    "hz": c.hz,
                    "rpm": c.rpm,
                    "whirl": c.whirl,
                    "damping_ratio": c.damping_ratio,
                    "log_dec": c.log_dec,
                }  # fmt: skip
                for c in crit
            ],
            "critical_speeds_not_found": [
                {"undamped_rpm": c.undamped_rpm, "reason": c.reason} for c in lost
            ],
        }
        print(json.dumps(out, indent=1))
        return 0
    print(f"{model.name}: damped natural frequencies at {args.speed:g} rpm")
    if nonlinear:
        note = "" if args.linearise else " (--linearise includes them)"
        print(f"  nonlinear elements {', '.join(nonlinear)}: {how}{note}")
    if rigid:
        print(f"  rigid body: {rigid} motion{'s' if rigid > 1 else ''} no linear support resists "
              "(0 Hz, not listed; e.g. a pivot about the one stiff bearing)")  # fmt: skip
    print(f"  {'mode':>4} {'f_d [Hz]':>10} {'[rpm]':>10}  {'whirl':<9} {'zeta':>8} {'log dec':>8}")
    for i, m in enumerate(modes, 1):
        print(f"  {i:4d} {m.hz:10.3f} {m.rpm:10.1f}  {m.whirl:<9} {_f4(m.damping_ratio)} "
              f"{_f4(m.log_dec)}")  # fmt: skip
    print(f"critical speeds in {lo:g} … {hi:g} rpm (the 1× crossings an unbalance drives)")
    for c in crit:
        print(f"  {c.order:4d} {c.hz:10.3f} {c.rpm:10.1f}  {c.whirl:<9} {_f4(c.damping_ratio)} "
              f"{_f4(c.log_dec)}")  # fmt: skip
    for c in lost:
        print(f"     - not found near {c.undamped_rpm:.1f} rpm (undamped crossing): {c.reason}")
    if not crit and not lost:
        print("  none")
    return 0


def _f4(x: float) -> str:
    """x in the table's 4 decimals; round-off below them (an undamped mode's ζ of −1e-17)
    prints as 0.0000, not −0.0000."""
    return f"{round(x, 4) + 0.0:8.4f}"


def _mode_record(m) -> dict:
    """One mode for ``modal --json``: damped frequency, whirl, ζ, log decrement, eigenvalue."""
    return {"hz": m.hz, "rpm": m.rpm, "whirl": m.whirl, "damping_ratio": m.damping_ratio,
            "log_dec": m.log_dec, "undamped_hz": m.undamped_hz,
            "eigenvalue": [m.eigenvalue.real, m.eigenvalue.imag]}  # fmt: skip


def _import_ross(args: argparse.Namespace) -> int:
    """ROSS TOML -> model YAML (rotordesign.model.ross_import); warnings name what was not
    converted. The written file is read back and validated before the command succeeds."""
    from pathlib import Path

    from rotordesign.errors import InputError
    from rotordesign.model.ross_import import read_ross, write_model
    from rotordesign.model.yaml_io import load_model

    out = Path(args.output)
    if out.exists() and out.resolve() == Path(args.toml).resolve():  # would destroy the input
        raise InputError(str(out), "", "is the ROSS file being converted: give another -o")
    mapping, warnings = read_ross(args.toml)
    try:
        write_model(mapping, out, source=args.toml, warnings=warnings)
    except OSError as e:
        raise InputError(str(out), "", f"cannot write: {e.strerror or e}") from None
    model = load_model(out)
    for w in warnings:
        print(f"warning: {w}", file=sys.stderr)
    print(f"{args.toml} -> {out}: {len(model.sections)} shaft sections, {len(model.sleeves)} "
          f"sleeves, {len(model.masses)} masses, {len(model.supports)} bearings, "
          f"{len(model.seals)} seals, beam {model.beam}; {len(warnings)} warning(s)")  # fmt: skip
    return 0


def _run(args: argparse.Namespace) -> int:
    from rotordesign.errors import InputError
    from rotordesign.model.yaml_io import model_from_mapping, not_a_ross_file, read_yaml
    from rotordesign.study.report import format_report
    from rotordesign.study.runner import results_folder, run_study
    from rotordesign.study.schema import is_study_mapping, load_study, study_warnings

    paths, models = [], []
    for path in args.studies:  # every input valid before any case runs
        not_a_ross_file(path)  # a ROSS rotor file: say how to convert it (import-ross)
        data = read_yaml(path)
        if is_study_mapping(data):
            paths.append(path)
        elif isinstance(data, dict) and "shaft" in data:  # a model file (`run studies/*.yaml`)
            try:
                model_from_mapping(data, path)
            except InputError as e:  # a broken model is still an error
                where = f"{e.path}: " if e.path else ""
                reason = f"not a study file; as a model: {where}{e.reason}"
                raise InputError(path, "", reason) from None
            models.append(path)
        else:
            raise InputError(path, "", "not a study file (needs study:, model:, analysis:)")
    if not paths:  # only model files: nothing would run
        raise InputError(models[0], "", "a model file, not a study: nothing to run (a study "
                         "names it under model:, with an analysis:; see docs/yaml.md)")  # fmt: skip
    for path in models:
        print(f"{path}: a model file, not a study: skipped", flush=True)
    studies = [load_study(path) for path in paths]
    names = [s.name for s in studies]
    for name in names:
        if names.count(name) > 1:
            raise InputError(paths[names.index(name)], "study", f"{name!r} given twice")
    for name in names:  # an unusable --out is found before any case runs
        results_folder(args.out, name)
    for study in studies:
        _warn(study_warnings(study))
    reports = []
    for study in studies:
        reports.append(
            run_study(
                study,
                args.out,
                jobs=args.jobs,
                figures=not args.no_figures,
                scheduler=args.scheduler,
                echo=lambda line: print(line, flush=True),
                rerun=args.rerun,
            )
        )
    for report in reports:
        print(format_report(report))
    return 0 if all(r.ok for r in reports) else 1


if __name__ == "__main__":
    sys.exit(main())
