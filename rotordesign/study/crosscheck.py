"""HB against the paper's own method: an HB FRC beside a stepped Newmark sweep, with numbers.

    python -m rotordesign.study.crosscheck HB_CASE_DIR SWEEP_CASE_DIR OUT_DIR

reads ``hb_frc.csv`` and ``sweep.csv``, writes ``hb_vs_newmark.png`` (per location: HB stable
solid / unstable dashed, Newmark up/down markers) and ``hb_vs_newmark.csv`` (per sweep speed the
Newmark amplitude, the HB amplitude interpolated on the stable branch, and the relative
difference), and prints the largest difference per location. Valid where the HB branch is
single-valued in speed (no folds); with folds each sweep point is compared with the nearest
stable HB point at that speed.
"""

from __future__ import annotations

import csv
import sys
from pathlib import Path

import numpy as np

from rotordesign.analyses.sweep import read_csv as read_sweep
from rotordesign.hb.frc import RPM
from rotordesign.hb.frc import read_csv as read_hb


def hb_at(rpm: np.ndarray, amp: np.ndarray, stable: np.ndarray, at: float, near: float) -> float:
    """Amplitude on the stable HB branch at speed ``at`` [rpm] closest to ``near`` [m]."""
    best = np.nan
    for j in range(len(rpm) - 1):
        a, b = rpm[j], rpm[j + 1]
        if not (stable[j] and stable[j + 1]) or (a - at) * (b - at) > 0 or a == b:
            continue
        v = amp[j] + (at - a) / (b - a) * (amp[j + 1] - amp[j])
        if np.isnan(best) or abs(v - near) < abs(best - near):
            best = v
    return float(best)


def compare(hb_dir: Path, sweep_dir: Path, out_dir: Path) -> dict[str, float]:
    from matplotlib.figure import Figure

    hb = read_hb(Path(hb_dir) / "hb_frc.csv")
    sweeps = read_sweep(Path(sweep_dir) / "sweep.csv")
    rpm_hb = hb.speeds * RPM
    names = [n for n in hb.locations if all(n in amps for _, amps in sweeps.values())]
    fig = Figure(figsize=(8, 3.2 * len(names)), layout="constrained")
    axes = np.atleast_1d(fig.subplots(len(names), 1, sharex=True))
    rows, worst = [], {}
    for ax, name in zip(axes, names, strict=True):
        amp = hb.amplitude(name)
        for st in (True, False):
            y = np.where(hb.stable == st, amp, np.nan) * 1e6
            ax.plot(rpm_hb, y, "-" if st else "--", color="C0", lw=1.5,
                    label=f"HB {'stable' if st else 'unstable'}")  # fmt: skip
        for (d, (rpm, amps)), mk in zip(sweeps.items(), ("^", "v"), strict=False):
            ax.plot(rpm, amps[name] * 1e6, mk, ms=4, mfc="none", color="C3" if d == "up" else "C2",
                    label=f"Newmark stepped sweep {d}")  # fmt: skip
            for r, a in zip(rpm, amps[name], strict=True):
                h = hb_at(rpm_hb, amp, hb.stable, r, a)
                rows.append([name, d, r, a, h, (a - h) / h])
        rel = [abs(r[5]) for r in rows if r[0] == name and np.isfinite(r[5])]
        worst[name] = max(rel, default=float("nan"))
        ax.set_ylabel(f"{name} amplitude [µm]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
        ax.set_title(f"{name}: max |Newmark − HB| / HB = {100 * worst[name]:.2f} %", fontsize=9)
    axes[-1].set_xlabel("spin speed [rpm]")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    fig.savefig(out / "hb_vs_newmark.png", dpi=120)
    with open(out / "hb_vs_newmark.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["location", "direction", "rpm", "newmark_m", "hb_m", "rel_diff"])
        w.writerows([[n, d, f"{r:.6g}", f"{a:.8e}", f"{h:.8e}", f"{e:+.3e}"]
                     for n, d, r, a, h, e in rows])  # fmt: skip
    return worst


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    for loc, e in compare(*map(Path, sys.argv[1:])).items():
        print(f"{loc}: max |Newmark - HB| / HB = {100 * e:.3f} %")
