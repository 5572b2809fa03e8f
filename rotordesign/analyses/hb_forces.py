"""Forces on the casing and orbits along an HB branch (the ``hb`` analysis' design outputs).

* :func:`branch_forces`: at every point of a branch, the force each support puts on the casing
  (:mod:`rotordesign.forces.transmitted`) from the recovered displacement harmonics of the
  support and the force laws sampled over the period: its maximum |F| over the period, the
  semi-major axis of its force ellipse at each harmonic, and each nonlinear element's own
  maximum (at an SFD: the film force alone). Written by :func:`write_csv` as ``hb_forces.csv``,
  one row per point of ``hb_frc.csv`` (same order, same stable/fold columns).
* :func:`orbits_at`: every periodic solution of the branch (and the branches crossing it) at a
  chosen speed — in a bistable band there are several — corrected at exactly that speed, with
  its stability and its orbit at the output locations.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from rotordesign.analyses.peaks import branch_max
from rotordesign.forces.transmitted import ForceTable, Support, periodic_forces
from rotordesign.model.loads import housing_centres
from rotordesign.units import RPM


def branch_forces(hb, result, supports: tuple[Support, ...]) -> ForceTable:
    """:class:`ForceTable` of an FRC traced by ``hb`` (its ``states`` are needed)."""
    P = np.hstack([s.placement for s in supports])
    phasors = hb.responses(result.states, result.speeds, P)
    return periodic_forces(supports, phasors, result.speeds)


def columns(table: ForceTable, static: bool = False) -> list[str]:
    """The force columns; ``static`` (a static load): also each support's max |F − F_0|."""
    H = table.harmonics.shape[2] - 1
    head = []
    for s in table.supports:
        head += [f"force_{s}_max_N"] + [f"force_{s}_h{h}_N" for h in range(H + 1)]
        head += [f"force_{s}_dynamic_max_N"] if static else []
    return head + [f"element_{e}_max_N" for e in table.elements]


def has_mean(result) -> bool:
    """Whether the branch's orbits have a mean position (a static load): then the casing force
    has a mean too, the support's share of the load, and its dynamic part is reported apart."""
    return bool(getattr(result, "means", np.zeros(0)).size)


def write_csv(result, table: ForceTable, path: Path) -> Path:
    """speed [rpm, Hz], stable, fold, then per support its max |F| and harmonics [N], then per
    nonlinear element its max |f| [N]; the rows of ``hb_frc.csv``."""
    fold_at = {f.index: f for f in result.folds}
    static = has_mean(result)
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["speed_rpm", "speed_hz", "stable", "fold"] + columns(table, static))
        for i, speed in enumerate(result.speeds):
            fold = fold_at.get(i)
            row = [f"{speed * RPM:.6f}", f"{speed / (2 * np.pi):.6f}",
                   int(result.stable[i]) if result.stability_evaluated else "",
                   f"{fold.kind} (sweep {fold.sweep})" if fold else ""]  # fmt: skip
            for j in range(len(table.supports)):
                row += [f"{table.max[i, j]:.7e}"] + [f"{h:.7e}" for h in table.harmonics[i, j]]
                row += [f"{table.dynamic_max[i, j]:.7e}"] if static else []
            w.writerow(row + [f"{f:.7e}" for f in table.element_max[i]])
    return Path(path)


def read_max(path: Path) -> dict[str, np.ndarray]:
    """Support name -> max |F| [N] per row of an ``hb_forces.csv``."""
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    head, body = rows[0], rows[1:]
    return {
        h[len("force_") : -len("_max_N")]: np.array([float(r[j]) for r in body])
        for j, h in enumerate(head)
        if h.startswith("force_") and h.endswith("_max_N") and not h.endswith("_dynamic_max_N")
    }


def stable_max(result, values: np.ndarray, refine: bool = False) -> tuple[float, float]:
    """(value, rpm) of the largest value over the stable points (all points where stability was
    not evaluated); (nan, nan) if there is no stable point. ``refine``: the parabola vertex
    through the largest sample and its neighbours, as every amplitude peak of the case."""
    ok = result.stable if result.stability_evaluated else np.ones(len(result.speeds), bool)
    if refine:
        return branch_max(result.speeds * RPM, values, ok)
    if not np.any(ok):
        return float("nan"), float("nan")
    v = np.where(ok, values, -np.inf)
    i = int(np.argmax(v))
    return float(v[i]), float(result.speeds[i] * RPM)


# --- orbits at chosen speeds ---------------------------------------------------------------------
@dataclass(frozen=True)
class Orbit:
    """One periodic solution at a chosen speed."""

    rpm: float
    stable: bool | None  # None: stability not evaluated
    branch: str  # "primary" or "crossing k"
    state: np.ndarray
    samples: dict[str, np.ndarray]  # location -> (N, 2) v, w over one period [m]
    amplitudes: dict[str, float]  # location -> max orbit radius [m] (about the mean, if loaded)
    means: dict[str, float] = field(default_factory=dict)  # location -> mean's offset [m]


def orbits_at(hb, result, rpm: float, placements: dict[str, np.ndarray], n_samples: int = 256):
    """Every solution at ``rpm`` on ``result`` and its crossing branches: one per crossing of
    that speed by the branch, corrected by Newton at exactly that speed from the interpolated
    neighbours (duplicates — a branch crossing the speed twice at one solution — dropped)."""
    from rotordesign.forces.transmitted import samples_from_phasors
    from rotordesign.hb.residual import orbit_amplitude

    w = rpm / RPM
    found: list[Orbit] = []
    branches = [("primary", result)] + [(f"crossing {k}", c) for k, c in
                                        enumerate(result.crossing, 1)]  # fmt: skip
    for label, b in branches:
        s = b.speeds
        for j in range(len(s) - 1):
            if (s[j] - w) * (s[j + 1] - w) > 0 or s[j] == s[j + 1]:
                continue
            t = (w - s[j]) / (s[j + 1] - s[j])
            try:
                x = hb.solve(w, (1 - t) * b.states[j] + t * b.states[j + 1])
            except RuntimeError:
                continue
            if any(np.abs(x - o.state).max() <= 1e-6 * max(np.abs(x).max(), 1e-300)
                   for o in found):  # fmt: skip
                continue
            stable = bool(b.stable[j] and b.stable[j + 1]) if b.stability_evaluated else None
            samples, amps, means = {}, {}, {}
            for name, B in placements.items():
                U = hb.response(x, w, B)
                samples[name] = samples_from_phasors(U, w, n_samples)[0].T
                amps[name] = orbit_amplitude(U, about_mean=hb.about_mean)
                if hb.about_mean:  # the orbit about its mean, as hb_frc.csv measures it
                    means[name] = float(np.hypot(*U[0, :2].real))
            found.append(Orbit(float(rpm), stable, label, x, samples, amps, means))
    return found


def _mean_note(mean: float, amplitude: float) -> str:
    """ " (mean 115 µm off the axis)" where the orbit's mean position is off the axis by more
    than a hundredth of its radius (a loaded rotor: the radius is measured about the mean)."""
    return f" (mean {mean * 1e6:.3g} µm off the axis)" if mean > 0.01 * amplitude else ""


def write_orbits_csv(orbits: list[Orbit], path: Path) -> Path:
    """τ = Ω t over one period [rad], then v, w [m] per solution and location."""
    if not orbits:
        Path(path).write_text("tau_rad\n")
        return Path(path)
    n = next(iter(orbits[0].samples.values())).shape[0]
    head, cols = ["tau_rad"], [2 * np.pi * np.arange(n) / n]
    for k, o in enumerate(orbits, 1):
        for name, vw in o.samples.items():
            head += [f"solution{k}_{name}_v_m", f"solution{k}_{name}_w_m"]
            cols += [vw[:, 0], vw[:, 1]]
    np.savetxt(path, np.column_stack(cols), delimiter=",", header=",".join(head), comments="",
               fmt="%.9e")  # fmt: skip
    return Path(path)


# --- what the hb analysis adds to its case -------------------------------------------------------
def standard_keys(result, tables: list[ForceTable] | None = None) -> dict:
    """The standard summary keys (:mod:`rotordesign.analyses.summary_keys`) of a branch and the
    branches crossing it (``tables``: the force table of each, primary first; none: no force
    keys): maxima over the stable points of all of them."""
    from rotordesign.analyses.summary_keys import at, standard

    curves = [result, *result.crossing]

    def best(values_of, refine: bool = False) -> tuple[float, float]:
        found = [stable_max(c, values_of(c, k), refine) for k, c in enumerate(curves)]
        found = [f for f in found if np.isfinite(f[0])]
        return max(found, default=(float("nan"), float("nan")))

    peak = {n: at(*best(lambda c, k, j=j: c.amplitudes[:, j], True), "amplitude_m")
            for j, n in enumerate(result.locations)}  # fmt: skip
    first = tables[0] if tables else ForceTable((), np.zeros(0), np.zeros(0), (), np.zeros(0))
    force = {s: at(*best(lambda c, k, j=j: tables[k].max[:, j]), "force_N")
             for j, s in enumerate(first.supports)}  # fmt: skip
    element = {e: at(*best(lambda c, k, j=j: tables[k].element_max[:, j]), "force_N")
               for j, e in enumerate(first.elements)}  # fmt: skip
    dynamic = {}
    if has_mean(result) and tables:  # a static load: the casing force without its mean too
        dynamic = {s: at(*best(lambda c, k, j=j: tables[k].dynamic_max[:, j]), "force_N")
                   for j, s in enumerate(first.supports)}  # fmt: skip
    eps = {e: max(float(c.eps[:, c.eps_names.index(e)].max()) for c in curves if e in c.eps_names)
           for e in result.eps_names}  # fmt: skip
    jumps = {d: sorted({round(w * RPM, 3) for c in curves for w in c.jump_speeds[d]})
             for d in ("up", "down")}  # fmt: skip
    return {**standard(peak, force, element, eps, jumps),
            **({"force_dynamic_max": dynamic} if dynamic else {})}  # fmt: skip


def case_outputs(ctx, hb, result, supports, locs, options, reference) -> list[ForceTable]:
    """Forces (``hb_forces.csv``, ``hb_forces_crossing<k>.csv``), orbits at the chosen speeds
    (``hb_orbit_<rpm>rpm.csv/.png``) and the case figure ``hb_frc.png`` (amplitude, force on
    the casing and ε panels); returns the force tables, primary branch first."""
    from rotordesign.plots import branches as bp

    out = Path(ctx.out_dir)
    tables = [branch_forces(hb, result, supports)]
    write_csv(result, tables[0], out / "hb_forces.csv")
    for k, other in enumerate(result.crossing, 1):
        tables.append(branch_forces(hb, other, supports))
        write_csv(other, tables[-1], out / f"hb_forces_crossing{k}.csv")
    clearances = {s.name: s.sfd.C for s in ctx.model.supports if s.sfd is not None}
    for rpm in options.orbit_speeds_rpm:
        orbits = orbits_at(hb, result, rpm, locs)
        write_orbits_csv(orbits, out / f"hb_orbit_{rpm:.6g}rpm.csv")
        amps = "; ".join(
            f"{'stable' if o.stable else 'unstable' if o.stable is False else '?'} "
            + ", ".join(
                f"{n} {a * 1e6:.3g} µm" + _mean_note(o.means.get(n, 0.0), a)
                for n, a in o.amplitudes.items()
            )
            for o in orbits
        )
        ctx.progress(f"hb: {rpm:g} rpm: {len(orbits)} periodic solutions: {amps or 'none'}")
        if ctx.figures:
            sols = [(f"solution {k} ({o.branch})", o.stable, o.samples)
                    for k, o in enumerate(orbits, 1)]  # fmt: skip
            title = f"{ctx.model.name}: HB orbits at {rpm:g} rpm ({rpm / 60:.2f} Hz)"
            bp.plot_orbits(sols, clearances, title, housing_centres(hb.system)).savefig(
                out / f"hb_orbit_{rpm:.6g}rpm.png", dpi=120
            )
    if ctx.figures:
        crossing = [bp.with_values(c, t.supports, t.max)
                    for c, t in zip(result.crossing, tables[1:], strict=True)]  # fmt: skip
        forces = bp.with_values(result, tables[0].supports, tables[0].max, crossing)
        fig = bp.plot_frc_panels(
            result, forces, f"{ctx.model.name}: HB FRC (H = {options.n_harmonics})",
            options.eps_limit, reference, options.log_scale,
        )  # fmt: skip
        fig.savefig(out / "hb_frc.png", dpi=120)
    return tables
