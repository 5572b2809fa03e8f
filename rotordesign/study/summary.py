"""The study summary table: ``summary.csv``, one row per case, and its printed form.

Each row holds the case's grid values, its status (and the reason when it failed), and the
standard summary keys its analysis returned (:mod:`rotordesign.analyses.summary_keys`):

    case_id, <grid key>..., status, reason,
    peak_<node>_m, peak_<node>_rpm              largest amplitude per output node and its speed
    force_max_<support>_N, force_max_<support>_rpm
                                                largest force on the casing per support
    force_dynamic_max_<support>_N, ..._rpm      hb under a static load: the same without the
                                                force's mean (the support's share of the load),
                                                comparable with a linear analysis' force
    element_force_max_<element>_N, ..._rpm      each nonlinear element's own (SFD: film force)
    quasiperiodic_max_<node>_m, ..._rpm         hb: the largest radius of the quasi-periodic
                                                (torus) motion, where a torus was traced
    eps_max_<element>                           largest ε per SFD
    jump_up_rpm, jump_down_rpm                  jump speeds of a sweep up / down (space-separated)
    bistable_rpm                                bands with two stable responses ("lo-hi lo-hi")
    unstable_rpm                                hb: bands with no stable periodic response
                                                ("lo-hi": past a Neimark–Sacker point, say)
    nonlinear_elements                          a linear analysis: each SFD / cubic support
                                                "left out" or "linearised" (when it has any)
    verdict                                     PASS / FAIL of an analysis that judges the
                                                design (api684: every criterion met; optimise:
                                                feasible and verified, else why not)
    optimum                                     optimise: the design variables at the optimum
    not_settled_rpm                             time, sweep: speeds where the motion did not
                                                settle (its peaks are of that motion, not a
                                                steady state); a sweep's "up: …; down: …"
    critical_rpm, critical_log_dec              campbell: the critical speeds found and their
                                                log decrements (space-separated, in order)
    min_log_dec                                 campbell: the smallest log decrement of the
                                                branches over the speed range
    separation_margin_pct, required_margin_pct  campbell with operating_range_rpm: each
                                                critical's margin and the API 684 required one
                                                (at AF = π/δ), in the order of critical_rpm

A case that did not finish has its status and reason and empty result columns. Written from the
cases' ``case.json`` records, so it also covers the cases finished by earlier runs.
"""

from __future__ import annotations

import csv
import json
from collections.abc import Callable
from pathlib import Path

_PAIRS = (  # standard key -> (column prefix, value key, value unit suffix)
    ("peak", "peak", "amplitude_m", "m"),
    ("force_max", "force_max", "force_N", "N"),
    ("element_force_max", "element_force_max", "force_N", "N"),
    ("force_dynamic_max", "force_dynamic_max", "force_N", "N"),  # hb under a static load
    ("quasiperiodic_max", "quasiperiodic_max", "amplitude_m", "m"),  # hb with a torus branch
)


def case_row(case_id: str, values: dict, record: dict | None) -> dict[str, str]:
    """One row: the grid values, the status and the flattened standard keys of a case."""
    row = {"case_id": case_id, **{k: _number(v) for k, v in values.items()}}
    if record is None:
        return {**row, "status": "not run", "reason": ""}
    row["status"], row["reason"] = record.get("status", ""), record.get("reason", "")
    summary = record.get("summary") or {}
    for key, prefix, value_key, unit in _PAIRS:
        for name, entry in (summary.get(key) or {}).items():
            entry = entry or {}
            row[f"{prefix}_{name}_{unit}"] = _number(entry.get(value_key))
            row[f"{prefix}_{name}_rpm"] = _number(entry.get("rpm"))
    if isinstance(summary.get("passed"), bool):  # an analysis' own judgement (api684, optimise)
        row["verdict"] = "PASS" if summary["passed"] else "FAIL"
        if not summary["passed"] and isinstance(summary.get("verdict"), str):
            row["verdict"] += f" ({summary['verdict']})"  # optimise: why (INFEASIBLE …)
    if summary.get("optimum_text"):
        row["optimum"] = summary["optimum_text"]
    note = summary.get("nonlinear_elements")  # a linear analysis: SFDs left out / linearised
    if note:
        row["nonlinear_elements"] = "; ".join(f"{k}: {v}" for k, v in note.items())
    for name, eps in (summary.get("eps_max") or {}).items():
        row[f"eps_max_{name}"] = _number(eps)
    jumps = summary.get("jump_rpm") or {}
    row["jump_up_rpm"] = " ".join(_number(w) for w in jumps.get("up", []))
    row["jump_down_rpm"] = " ".join(_number(w) for w in jumps.get("down", []))
    row["bistable_rpm"] = " ".join(_band(a, b) for a, b in summary.get("bistable_rpm") or [])
    if summary.get("unstable_rpm"):  # hb: bands with no stable periodic response
        row["unstable_rpm"] = " ".join(f"{a:.0f}-{b:.0f}" for a, b in summary["unstable_rpm"])
    unsettled = summary.get("not_settled_rpm")
    if isinstance(unsettled, dict):  # a sweep: per direction
        unsettled = "; ".join(f"{d}: " + " ".join(f"{w:.0f}" for w in v)
                              for d, v in unsettled.items() if v)  # fmt: skip
    elif unsettled:
        unsettled = " ".join(f"{w:.0f}" for w in unsettled)
    if unsettled:
        row["not_settled_rpm"] = unsettled
    crit = summary.get("critical_speeds")
    if crit is not None:  # campbell: the answer of a linear design study
        row["critical_rpm"] = " ".join(f"{c['rpm']:.0f}" for c in crit)
        row["critical_log_dec"] = " ".join(f"{c['log_dec']:.3g}" for c in crit)
    margins = summary.get("separation_margins")
    if margins:
        row["separation_margin_pct"] = " ".join(f"{m['margin_pct']:.1f}" for m in margins)
        row["required_margin_pct"] = " ".join(f"{m['required_pct']:.1f}" for m in margins)
    if isinstance(summary.get("min_log_dec"), float):
        row["min_log_dec"] = _number(summary["min_log_dec"])
    return row


def _band(a, b) -> str:
    """A band of speeds "lo-hi"; one speed (a stepped sweep differing at one grid speed) as
    itself, not "6200-6200"."""
    return _number(a) if a == b else f"{_number(a)}-{_number(b)}"


def _number(v) -> str:
    if v is None:
        return ""
    return f"{v:.6g}" if isinstance(v, float) else str(v)


def rows(study, cases_dir: Path) -> list[dict[str, str]]:
    """One row per case of ``study``, from ``cases_dir/<case_id>/case.json``."""
    out = []
    for case in study.cases:
        try:
            record = json.loads((Path(cases_dir) / case.case_id / "case.json").read_text())
        except (OSError, ValueError):
            record = None
        out.append(case_row(case.case_id, case.values, record))
    return out


def write_csv(table: list[dict[str, str]], path: Path) -> Path:
    """``summary.csv``: the union of the rows' columns, in the order they first appear."""
    columns = list(dict.fromkeys(c for r in table for c in r))
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, columns, restval="")
        w.writeheader()
        w.writerows(table)
    return Path(path)


def format_rows(table: list[dict[str, str]]) -> list[str]:
    """The table for a terminal: one line per case (µm, N, rpm)."""
    lines = []
    for r in table:
        parts = [
            f"{r['case_id']}: {r['status']}" + (f" ({r['reason']})" if r.get("reason") else "")
        ]
        if r.get("verdict"):
            parts.append(r["verdict"])
        if r.get("optimum"):
            parts.append("optimum " + r["optimum"])
        peaks = _at_speeds(r, "peak_", "m")
        forces = _at_speeds(r, "force_max_", "N")
        dynamic = _at_speeds(r, "force_dynamic_max_", "N")
        eps = [f"{c[8:]} {float(v):.3f}" for c, v in r.items() if c.startswith("eps_max_") and v]
        qp = _at_speeds(r, "quasiperiodic_max_", "m")
        if peaks:
            parts.append("peak " + ", ".join(peaks))
        if forces:
            parts.append("force on the casing " + ", ".join(forces))
        if dynamic:
            parts.append("without the static load " + ", ".join(dynamic))
        if qp:
            parts.append("quasi-periodic up to " + ", ".join(qp))
        if eps:
            parts.append("ε max " + ", ".join(eps))
        if r.get("jump_up_rpm") or r.get("jump_down_rpm"):
            parts.append(f"jumps up {r.get('jump_up_rpm') or '-'} / down "
                         f"{r.get('jump_down_rpm') or '-'} rpm")  # fmt: skip
        if r.get("not_settled_rpm"):
            parts.append(f"not settled at {r['not_settled_rpm']} rpm")
        if r.get("critical_rpm"):
            crit = zip(r["critical_rpm"].split(), r["critical_log_dec"].split(), strict=True)
            parts.append("critical speeds " + ", ".join(f"{w} rpm (δ {d})" for w, d in crit))
        if r.get("separation_margin_pct"):
            sm = zip(r["separation_margin_pct"].split(), r["required_margin_pct"].split(),
                     strict=True)  # fmt: skip
            parts.append("SM " + ", ".join(f"{a} % (required {b} %)" for a, b in sm))
        if r.get("min_log_dec"):
            parts.append(f"min log dec {float(r['min_log_dec']):.3g}")
        if r.get("bistable_rpm"):
            parts.append(f"bistable {r['bistable_rpm']} rpm")
        if r.get("unstable_rpm"):
            parts.append(f"no stable periodic response {r['unstable_rpm']} rpm")
        if r.get("nonlinear_elements"):
            parts.append(r["nonlinear_elements"])
        lines.append("; ".join(parts))
    return lines


def _at_speeds(row: dict, prefix: str, unit: str) -> list[str]:
    """ "<name> <value> @ <rpm>" of the row's ``<prefix><name>_<unit>`` columns: amplitudes
    (unit "m") in µm, forces ("N") in N."""
    text = {"m": lambda v: f"{v * 1e6:.3g} µm", "N": lambda v: f"{v:.4g} N"}[unit]
    tail = f"_{unit}"
    return [f"{c[len(prefix) : -len(tail)]} {text(float(v))} @ {_rpm(row, c[: -len(tail)])}"
            for c, v in row.items() if c.startswith(prefix) and c.endswith(tail) and v]  # fmt: skip


def _rpm(row: dict, prefix: str) -> str:
    v = row.get(f"{prefix}_rpm")
    return f"{float(v):.0f} rpm" if v else "?"


def summarise(study, cases_dir: Path, out_dir: Path, echo: Callable[[str], None] = print) -> Path:
    """Write ``out_dir/summary.csv`` for ``study`` and print it through ``echo``."""
    table = rows(study, cases_dir)
    path = write_csv(table, Path(out_dir) / "summary.csv")
    echo(f"{study.name}: summary of the cases ({path}):")
    for line in format_rows(table):
        echo(f"    {line}")
    return path
