"""Benchmark: the Duffing FRC of docs/hb.md by HB continuation with stability, H = 7.

    python benchmarks/bench_duffing.py [--H 7] [--repeat 10] [--chord-tol 1e-3]

System: v'' + c v' + k v + k3 v³ = F cos Ωt with m = 1, c = 0.05, k = 1, k3 = 0.1, F = 0.18,
Ω = 0.5–1.6, H = 7 harmonics, N = 29 time samples, Floquet stability on every segment
("segments"). Two step controls, alternated over ``--repeat`` rounds:

* **chord**: steps set by the curvature so that the polyline through the points stays within
  ``--chord-tol`` (scaled units) of the branch (``Settings.chord_tol``, step_max 0.5): the FRC
  the target is for;
* **fixed**: step_max 0.05, the settings of earlier versions of this benchmark (297 points).

For each: the first call of the process (which also builds the force law's mapped Functions),
the median time, µs per point, the folds, and the **resolution**: the largest distance of the
FRC's polyline (amplitude against speed) from a reference traced with steps 12× finer
(step_max 0.004, ≈ 3600 points), in units of the speed range and the peak amplitude. Accuracy
check: the largest distance of the H = 1 branch from the closed-form single-harmonic relation
[(k + ¾ k3 A² − Ω²)² + (cΩ)²] A² = F² (it must be round-off: H = 1 HB *is* that relation).
Reference beside it: NLvib (Octave) traces the same FRC with H = 7 in ≈ 2 s (issue 15); target
≤ 0.1 s with stability.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import casadi as ca  # noqa: E402
import numpy as np  # noqa: E402

from rotordesign.continuation import Settings  # noqa: E402
from rotordesign.continuation.arclength import segment_distance  # noqa: E402
from rotordesign.hb import frc  # noqa: E402
from rotordesign.system import Excitation, ForceLaw, NonlinearElement, SecondOrderSystem  # noqa: E402

M, C, K, K3, F = 1.0, 0.05, 1.0, 0.1, 0.18
RANGE = (0.5, 1.6)


def duffing() -> SecondOrderSystem:
    u, v, p = ca.SX.sym("u", 1), ca.SX.sym("v", 1), ca.SX.sym("p", 1)
    law = ForceLaw("cubic1", ca.Function("f", [u, v, p], [-p * u**3]), ("k3",))
    return SecondOrderSystem(
        M * np.eye(1), C * np.eye(1), np.zeros((1, 1)), K * np.eye(1),
        Excitation(np.array([F]), np.array([0.0]), power=0),
        (NonlinearElement("duffing", law, [K3], np.eye(1)),),
    )  # fmt: skip


def closed_form_distance(result) -> float:
    """Largest relative residual of the single-harmonic relation along an H = 1 branch."""
    A = result.amplitudes[:, 0]
    w = result.speeds
    g = ((K + 0.75 * K3 * A**2 - M * w**2) ** 2 + (C * w) ** 2) * A**2
    return float(np.max(np.abs(g - F**2)) / F**2)


def resolution(result, reference) -> float:
    """Largest distance of the reference FRC's points from ``result``'s polyline, in the plane
    (Ω / speed range, A / peak amplitude) of the reference."""
    span, peak = RANGE[1] - RANGE[0], float(reference.amplitudes[:, 0].max())
    P = np.column_stack([result.speeds / span, result.amplitudes[:, 0] / peak])
    R = np.column_stack([reference.speeds / span, reference.amplitudes[:, 0] / peak])
    segments = list(zip(P[:-1], P[1:], strict=True))
    return max(min(segment_distance(p, a, b) for a, b in segments) for p in R)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--H", type=int, default=7)
    ap.add_argument("--n-time", type=int, default=29)
    ap.add_argument("--repeat", type=int, default=10)
    ap.add_argument("--chord-tol", type=float, default=1e-3)
    a = ap.parse_args()
    system = duffing()
    locs = {"mass": np.eye(1)}
    controls = {
        "chord": Settings(step=0.01, step_max=0.5, chord_tol=a.chord_tol),
        "fixed": Settings(step=0.01, step_max=0.05),
    }

    def run(settings: Settings, H: int = a.H, n_time: int | None = a.n_time):
        return frc(system, RANGE, locs, n_harmonics=H, n_time=n_time, settings=settings,
                   stability="segments")  # fmt: skip

    first, times, results = {}, {name: [] for name in controls}, {}
    for name, settings in controls.items():
        t0 = time.perf_counter()
        results[name] = run(settings)
        first[name] = time.perf_counter() - t0
    for _ in range(a.repeat):  # alternated: the machine's speed drifts
        for name, settings in controls.items():
            t0 = time.perf_counter()
            results[name] = run(settings)
            times[name].append(time.perf_counter() - t0)
    reference = run(Settings(step=0.001, step_max=0.004))
    print(f"Duffing H = {a.H}, N = {a.n_time}; resolution against a {len(reference.speeds)}-point "
          "reference FRC")  # fmt: skip
    for name in controls:
        result, ts = results[name], times[name]
        t, n = float(np.median(ts)), len(result.speeds)
        label = f"chord_tol {a.chord_tol:g}" if name == "chord" else "step_max 0.05"
        print(f"{name} ({label}): {n} points, {len(result.folds)} folds, "
              f"{int(result.stable.sum())} stable; {result.message}")  # fmt: skip
        for f in result.folds:
            print(f"  fold Ω = {f.speed:.5f}, A = {f.amplitude:.5f} ({f.kind})")
        print(f"  resolution: polyline within {resolution(result, reference):.1e} of the "
              "reference (fraction of speed range / peak amplitude)")  # fmt: skip
        print(f"  HB FRC with stability: {t:.3f} s (median of {a.repeat}, range "
              f"{min(ts):.3f}–{max(ts):.3f} s; first call {first[name]:.3f} s), "
              f"{t / n * 1e6:.0f} µs per point")  # fmt: skip
        print(f"  reference: NLvib (Octave) ≈ 2 s for this FRC → {2.0 / t:.0f}×"
              + ("; target ≤ 0.1 s" if name == "chord" else ""))  # fmt: skip
    one = run(Settings(step=0.01, step_max=0.05), 1, 16)
    print(f"accuracy: H = 1 branch ({len(one.speeds)} points) against the closed-form relation: "
          f"largest relative residual {closed_form_distance(one):.1e}")  # fmt: skip


if __name__ == "__main__":
    main()
