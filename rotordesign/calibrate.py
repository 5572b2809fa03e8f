"""Calibration of the reconstructed paper rotor against the paper's Table 1 and §5.1 (SPEC §5).

The paper gives the shaft and the supports but not the eight stage masses, their inertias, the
damping or the unbalance. ``studies/paper_rotor.yaml`` fixes the layout by engineering judgement
(stage positions, the disk-like inertia relation J_p = m R²/2, J_d = J_p/2); this module fits the
rest by least squares (``scipy.optimize.least_squares``) so that

* the first three forward critical speeds (undamped 1× crossings) match the paper's own code;
* the linear unbalance response (unbalance at the 6th mass, 2000–5000 rpm) peaks at each support
  at the level the paper's gap choices imply and in the order §5.1 describes.

All physics goes through the project: :func:`rotordesign.analyses.modal.critical_speeds` and
:func:`rotordesign.analyses.frequency_response.unbalance_response`.

    python -m rotordesign.calibrate studies/paper_rotor.yaml            # fit, print paper vs ours
    python -m rotordesign.calibrate studies/paper_rotor.yaml --check    # only evaluate the file
    python -m rotordesign.calibrate studies/paper_rotor.yaml --write    # fit and update the file
"""

from __future__ import annotations

import argparse
import re
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rotordesign.analyses.frequency_response import unbalance_response
from rotordesign.analyses.modal import critical_speeds
from rotordesign.errors import InputError
from rotordesign.model.assembly import assemble
from rotordesign.model.config import RotorModel
from rotordesign.model.yaml_io import apply_overrides, model_from_mapping, read_yaml

PAPER_RPM = (2071.14, 3929.41, 4587.68)  # Table 1, the paper's own code
ANSYS_RPM = (2077.8, 3973.8, 4621.2)  # Table 1, ANSYS
SUPPORTS = ("support1", "support2", "support3")


@dataclass(frozen=True)
class Level:
    """The highest linear peak at a support, read from the gap the paper chose just above it."""

    support: str
    mode: int  # which critical (1-based) gives that peak (§5.1)
    value: float  # [m]


@dataclass(frozen=True)
class Relation:
    """§5.1 peak order at a support: P_a = ratio·P_b ("equal") or P_a ≤ ratio·P_b ("at_most")."""

    support: str
    a: int
    b: int
    ratio: float
    kind: str = "equal"


# C1 starts at 5.45e-5, C2 at 1.6e-5, C3 at 9.5e-6 "just above the linear peak" (SPEC §5).
LEVELS = (
    Level("support1", 3, 5.40e-5),
    Level("support2", 3, 1.58e-5),
    Level("support3", 2, 9.40e-6),
)
# §5.1 in words -> numbers: "slightly lower" = 0.92-0.95, "approximately equal, slightly higher"
# = 1.05, "lowest" / "highest" = a margin of at least 15-30 %.
RELATIONS = (
    Relation("support1", 1, 3, 0.92),  # 1st slightly lower than 3rd
    Relation("support1", 2, 1, 0.70, "at_most"),  # 2nd the lowest
    Relation("support2", 2, 1, 1.05),  # 2nd ≈ 1st, slightly higher
    Relation("support2", 2, 3, 0.85, "at_most"),  # 3rd the highest
    Relation("support3", 3, 2, 0.95),  # 3rd slightly below 2nd
    Relation("support3", 1, 3, 0.80, "at_most"),  # 1st the lowest
)


@dataclass(frozen=True)
class Free:
    """One calibrated unknown: a model field (dotted path) or a derived quantity (see below)."""

    name: str
    lower: float
    upper: float
    log: bool = False


COMPRESSOR = ("c1", "c2", "c3", "c4", "c5", "c6")
TURBINE = ("t1", "t2")
# Derived unknowns: the outer radius R of each stage group sets both inertias (thin disk).
RADIUS = {"radius.compressor": COMPRESSOR, "radius.turbine": TURBINE}
FREE = (
    *(Free(f"masses.{n}.m", 1.0, 12.0) for n in COMPRESSOR),
    *(Free(f"masses.{n}.m", 2.0, 25.0) for n in TURBINE),
    Free("radius.compressor", 0.05, 0.20),
    Free("radius.turbine", 0.05, 0.20),
    Free("damping.rayleigh.beta", 1e-6, 1e-3, log=True),
    Free("unbalance.u6.me", 1e-6, 1e-2, log=True),
)


def to_overrides(values: dict[str, float]) -> dict[str, float]:
    """Free values -> dotted model paths (inertias follow mass and radius: J_p = m R²/2)."""
    out = {k: v for k, v in values.items() if k not in RADIUS}
    for key, names in RADIUS.items():
        if key in values:
            for n in names:
                m = values[f"masses.{n}.m"]
                out[f"masses.{n}.J_p"] = 0.5 * m * values[key] ** 2
                out[f"masses.{n}.J_d"] = 0.25 * m * values[key] ** 2
    return out


def current_values(data: dict, free: tuple[Free, ...] = FREE) -> dict[str, float]:
    """Current values of the free unknowns in a model mapping (radius from J_p = m R²/2)."""
    out = {}
    for f in free:
        if f.name in RADIUS:
            first = data["masses"][RADIUS[f.name][0]]
            out[f.name] = float(np.sqrt(2 * first["J_p"] / first["m"]))
        else:
            node = data
            for part in f.name.split("."):
                node = node[part]
            out[f.name] = float(node)
    return out


# --- evaluation -------------------------------------------------------------------------------


@dataclass(frozen=True)
class Evaluation:
    critical_rpm: tuple[float, ...]  # undamped forward 1× crossings (the Campbell reading)
    peak_rpm: dict[str, tuple[float, ...]]  # per support, the peak speed near each critical
    peak: dict[str, tuple[float, ...]]  # per support, the peak amplitude near each critical [m]


def evaluate(model: RotorModel, window: float = 0.05, n_grid: int = 61) -> Evaluation:
    """Critical speeds and the linear peaks at the supports near each of them.

    The peak near critical k is the local maximum nearest it within ±``window`` (grid, then a
    parabola through three points in log amplitude: smooth in the parameters, as a fit needs).
    """
    rotor = assemble(model)
    crit = critical_speeds(rotor, (1000.0, 6000.0), n=3, damped=False)
    if len(crit) < 3:
        raise RuntimeError(f"only {len(crit)} forward critical speeds below 6000 rpm")
    rpm = tuple(c.rpm for c in crit)
    peak_rpm = {s: [] for s in SUPPORTS}
    peak = {s: [] for s in SUPPORTS}
    for r in rpm:
        grid = np.linspace(r * (1 - window), r * (1 + window), n_grid)
        response = unbalance_response(rotor, grid * np.pi / 30)
        for s in SUPPORTS:
            x, y = _peak_near(grid, response.amplitude(s), r)
            peak_rpm[s].append(x)
            peak[s].append(y)
    return Evaluation(
        rpm, {s: tuple(v) for s, v in peak_rpm.items()}, {s: tuple(v) for s, v in peak.items()}
    )


def _peak_near(x: np.ndarray, y: np.ndarray, centre: float) -> tuple[float, float]:
    """The interior local maximum of y nearest ``centre``, refined by a parabola in log y.

    A neighbouring mode's broad skirt can make the window's edge higher than this mode's own
    peak, so the plain window maximum is not the peak; with no interior maximum (a shoulder)
    the value at ``centre`` is returned.
    """
    inner = np.flatnonzero((y[1:-1] >= y[:-2]) & (y[1:-1] > y[2:])) + 1
    if len(inner) == 0:
        j = int(np.argmin(np.abs(x - centre)))
        return float(x[j]), float(y[j])
    i = int(inner[np.argmin(np.abs(x[inner] - centre))])
    ly = np.log(y[i - 1 : i + 2])
    denom = ly[0] - 2 * ly[1] + ly[2]
    t = 0.5 * (ly[0] - ly[2]) / denom if denom < 0 else 0.0  # vertex offset in grid steps
    return float(x[i] + t * (x[1] - x[0])), float(np.exp(ly[1] - 0.25 * (ly[0] - ly[2]) * t))


def residuals(ev: Evaluation, weight: float = 10.0) -> np.ndarray:
    """Critical-speed errors in %, then ``weight``·log errors of levels and relations."""
    r = [100 * (c - p) / p for c, p in zip(ev.critical_rpm, PAPER_RPM, strict=True)]
    for lv in LEVELS:
        r.append(weight * np.log(ev.peak[lv.support][lv.mode - 1] / lv.value))
    for rel in RELATIONS:
        p = ev.peak[rel.support]
        q = np.log(p[rel.a - 1] / (rel.ratio * p[rel.b - 1]))
        r.append(weight * (q if rel.kind == "equal" else max(q, 0.0)))
    return np.array(r)


# --- fitting ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class Calibration:
    values: dict[str, float]
    evaluation: Evaluation
    cost: float
    message: str


def model_with(data: dict, values: dict[str, float], source: str) -> RotorModel:
    return model_from_mapping(
        apply_overrides(data, to_overrides(values), source, "calibration"), source
    )


def prior(values: dict[str, float], weight: float) -> np.ndarray:
    """Weak pull of each stage mass towards its group's geometric mean.

    The targets do not determine eight masses (SPEC §5: many layouts fit); without this the fit
    parks some stages at the 1 kg bound. ``weight`` 0.3 costs as much as a 2 % peak error for a
    stage twice the group mean.
    """
    out = []
    for names in (COMPRESSOR, TURBINE):
        logs = np.log([values[f"masses.{n}.m"] for n in names if f"masses.{n}.m" in values])
        out += list(weight * (logs - logs.mean())) if len(logs) > 1 else []
    return np.array(out)


def calibrate(
    path: str | Path,
    start: dict[str, float] | None = None,
    free: tuple[Free, ...] = FREE,
    max_nfev: int = 200,
    prior_weight: float = 0.3,
) -> Calibration:
    """Fit the free unknowns of the model file at ``path`` from ``start`` (default: the file).

    Residuals: :func:`residuals` (critical speeds, peak levels and order) and :func:`prior`.
    """
    from scipy.optimize import least_squares

    data, source = read_yaml(path), str(path)
    start = start or current_values(data, free)
    lo = np.array([np.log10(f.lower) if f.log else f.lower for f in free])
    hi = np.array([np.log10(f.upper) if f.log else f.upper for f in free])
    z0 = np.array([np.log10(start[f.name]) if f.log else start[f.name] for f in free])

    def values(z: np.ndarray) -> dict[str, float]:
        return {f.name: float(10**v if f.log else v) for f, v in zip(free, z, strict=True)}

    def fun(z: np.ndarray) -> np.ndarray:
        v = values(z)
        return np.r_[residuals(evaluate(model_with(data, v, source))), prior(v, prior_weight)]

    sol = least_squares(
        fun, np.clip(z0, lo, hi), bounds=(lo, hi), diff_step=1e-4, max_nfev=max_nfev
    )
    best = values(sol.x)
    return Calibration(best, evaluate(model_with(data, best, source)), float(sol.cost), sol.message)


def write_values(path: str | Path, values: dict[str, float]) -> None:
    """Put fitted numbers into the model file in place, keeping its comments and layout.

    Each dotted path ``block.name.key`` is found as ``key: number`` on the line of ``name:``
    inside top-level ``block:`` (the flow-mapping style of the paper rotor file).
    """
    lines = Path(path).read_text(encoding="utf-8").splitlines(keepends=True)
    for dotted, value in to_overrides(values).items():
        block, name, key = dotted.split(".")
        start = next(i for i, ln in enumerate(lines) if re.match(rf"{block}:", ln))
        for i in range(start, len(lines)):
            if i > start and re.match(r"\S", lines[i]):
                raise KeyError(f"{path}: no line for {dotted}")
            if re.search(rf"\b{name}:", lines[i]):
                pattern = rf"(?<![\w.]){key}:\s*[-+0-9.eE]+"
                lines[i], n = re.subn(pattern, f"{key}: {value:.6g}", lines[i], count=1)
                if n == 1:
                    break
        else:
            raise KeyError(f"{path}: no line for {dotted}")
    Path(path).write_text("".join(lines), encoding="utf-8")


# --- report -----------------------------------------------------------------------------------


def report(ev: Evaluation) -> str:
    head = f"{'order':>5} {'paper':>9} {'ours':>9} {'diff %':>7} {'ANSYS':>9} {'diff %':>7}"
    rows = ["critical speeds (forward, undamped 1x crossings) [rpm]", head]
    table = zip(ev.critical_rpm, PAPER_RPM, ANSYS_RPM, strict=True)
    for k, (ours, paper, ansys) in enumerate(table, 1):
        rows.append(
            f"{k:>5} {paper:9.2f} {ours:9.2f} {100 * (ours / paper - 1):7.2f} "
            f"{ansys:9.1f} {100 * (ours / ansys - 1):7.2f}"
        )
    rows.append("linear peaks at the supports near each critical [m] (paper: highest peak level)")
    for s in SUPPORTS:
        p = ev.peak[s]
        order = " > ".join(f"P{k + 1}" for k in np.argsort(p)[::-1])
        lv = next(lv for lv in LEVELS if lv.support == s)
        rows.append(
            f"{s}: P1 {p[0]:.3e} P2 {p[1]:.3e} P3 {p[2]:.3e}  ({order}); "
            f"paper P{lv.mode} just below/about {lv.value:.3g}"
        )
    return "\n".join(rows)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m rotordesign.calibrate", description=__doc__)
    ap.add_argument("model", help="model YAML file (studies/paper_rotor.yaml)")
    ap.add_argument("--check", action="store_true", help="evaluate the file only, no fit")
    ap.add_argument("--write", action="store_true", help="write the fitted values into the file")
    ap.add_argument(
        "--from-file", action="store_true", help="start from the file's values, not from START"
    )
    ap.add_argument("--max-nfev", type=int, default=200)
    args = ap.parse_args(argv)
    try:
        data = read_yaml(args.model)
        model = model_from_mapping(data, args.model)
    except InputError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    if args.check:
        print(report(evaluate(model)))
        return 0
    result = calibrate(args.model, None if args.from_file else START, max_nfev=args.max_nfev)
    print(f"least squares: cost {result.cost:.4g} ({result.message})")
    for k, v in result.values.items():
        print(f"  {k:28s} {v:.6g}")
    print(report(result.evaluation))
    if args.write:
        write_values(args.model, result.values)
        print(f"wrote the fitted values into {args.model}")
    return 0


# The engineering-judgement start of the fit (what the layout suggests before calibration).
START = {
    **{f"masses.{n}.m": 6.0 for n in COMPRESSOR},
    **{f"masses.{n}.m": 8.0 for n in TURBINE},
    "radius.compressor": 0.10,
    "radius.turbine": 0.12,
    "damping.rayleigh.beta": 5e-5,
    "unbalance.u6.me": 1e-4,
}

if __name__ == "__main__":
    sys.exit(main())
