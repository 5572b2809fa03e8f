"""Benchmark: how the cost grows with model size, harmonics and nonlinear elements.

    python benchmarks/bench_scaling.py [--quick] [--repeat 3]
                                       [--parts hb,harmonics,elements,newmark,campbell]

All on the paper rotor (studies/paper_rotor.yaml) with the SFD of bench_hb.py at support 1
(C = 5.45e-5 m), 2000–5000 rpm, meshes of max element length 0.1 … 0.003125 m (100 … 2576 DOFs):

* hb: the HB FRC (H = 1, Floquet stability "segments", amplitudes at the three supports)
  against DOFs, median of ``--repeat`` runs after a first call, and the peak of Python-visible
  memory (tracemalloc, NumPy arrays included; one extra traced run);
* harmonics: the same FRC against H = 1 … 9 at 176 DOFs: first call (builds the H's mapped law
  Function) and median, and the time per branch point;
* elements: against the number of nonlinear elements (SFDs at supports 1, 2, 3: k = 2, 4, 6
  local coordinates), 176 DOFs, H = 1;
* newmark: µs per Newmark step (interpreted kernels, 20 revolutions of 128 steps at 3000 rpm
  from rest) against DOFs;
* campbell: the Campbell diagram (20 speeds 0–6000 rpm, 8 modes, ``modal.campbell``) and the
  three damped critical speeds against DOFs.

Each series prints the fitted exponent p of time ∝ nᵖ (least squares on log–log over the points
from 340 DOFs / H = 3 up, where fixed per-call costs no longer dominate) and the ratio of the
largest to the 176-DOF time; for hb also from runs of the two sizes alternated (medians of
max(repeat, 5) each), which the drifting load of a shared machine biases less.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
import tracemalloc  # noqa: E402
from pathlib import Path  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

from rotordesign.hb import frc  # noqa: E402
from rotordesign.model.assembly import assemble, rotor_system  # noqa: E402
from rotordesign.model.yaml_io import load_model  # noqa: E402

RPM = 30 / np.pi
SFD = {"mu": 0.02976, "R": 0.025, "L": 0.005, "C": 5.45e-5}
SPEEDS = (2000 / RPM, 5000 / RPM)
SUPPORTS = ("support1", "support2", "support3")
MESHES = (0.1, 0.05, 0.025, 0.0125, 0.00625, 0.003125)


def build(h: float = 0.05, sfds: int = 1):
    """(rotor, system) of the paper rotor with element length ≤ h and SFDs at the first
    ``sfds`` supports (support 1 as bench_hb; supports 2, 3 with C = 1e-4 m)."""
    over = {"supports.support1.sfd": SFD, "mesh.max_element_length": h}
    for s in SUPPORTS[1:sfds]:
        over[f"supports.{s}.sfd"] = {**SFD, "C": 1.0e-4}
    model = load_model(ROOT / "studies" / "paper_rotor.yaml", over)
    rotor = assemble(model)
    return rotor, rotor_system(model, rotor)


def median_time(fn, repeat: int) -> tuple[float, object]:
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times)), out


def exponent(sizes, times, from_size) -> float:
    x, y = np.log(np.asarray(sizes, float)), np.log(np.asarray(times, float))
    keep = np.asarray(sizes) >= from_size
    return float(np.polyfit(x[keep], y[keep], 1)[0]) if keep.sum() >= 2 else float("nan")


def hb_run(rotor, system, H: int = 1):
    locs = {n: rotor.support_placement(n) for n in SUPPORTS}
    return lambda: frc(system, SPEEDS, locs, n_harmonics=H, stability="segments")


def part_hb(meshes, repeat) -> None:
    print("\nHB FRC (H = 1, stability) against DOFs")
    print(f"  {'DOFs':>6} {'points':>7} {'time [s]':>9} {'ms/point':>9} {'peak memory [MB]':>17}")
    sizes, times, runs = [], [], {}
    for h in meshes:
        rotor, system = build(h)
        run = runs[system.n_dof] = hb_run(rotor, system)
        run()  # first call: builds the law Functions
        t, res = median_time(run, repeat)
        tracemalloc.start()
        run()
        peak = tracemalloc.get_traced_memory()[1] / 1e6
        tracemalloc.stop()
        sizes.append(system.n_dof)
        times.append(t)
        per = t / len(res.speeds) * 1e3
        print(f"  {system.n_dof:>6} {len(res.speeds):>7} {t:>9.3f} {per:>9.2f} {peak:>17.1f}",
              flush=True)  # fmt: skip
    print(f"  fitted exponent (n ≥ 340): time ∝ n^{exponent(sizes, times, 340):.2f}")
    if 176 in sizes and sizes[-1] != 176:
        ratio = times[-1] / times[sizes.index(176)]
        print(f"  {sizes[-1]} DOFs / 176 DOFs: {ratio:.2f}× in the series above")
        # the series measures one size after the other while the shared machine's load drifts:
        # the ratio again from runs of the two sizes alternated, each the median of as many
        small, large = alternated(runs[176], runs[sizes[-1]], max(repeat, 5))
        print(f"  {sizes[-1]} DOFs / 176 DOFs alternated: {large:.3f} s / {small:.3f} s = "
              f"{large / small:.2f}× (medians of {max(repeat, 5)} each; target ≤ 2×)")  # fmt: skip


def alternated(first, second, repeat: int) -> tuple[float, float]:
    """Medians of ``repeat`` runs of ``first`` and of ``second``, run in turn."""
    times: tuple[list, list] = ([], [])
    for _ in range(repeat):
        for fn, out in zip((first, second), times, strict=True):
            t0 = time.perf_counter()
            fn()
            out.append(time.perf_counter() - t0)
    return float(np.median(times[0])), float(np.median(times[1]))


def part_harmonics(repeat) -> None:
    print("\nHB FRC (176 DOFs, stability) against harmonics H")
    print(f"  {'H':>3} {'first call [s]':>15} {'time [s]':>9} {'points':>7} {'ms/point':>9}")
    rotor, system = build(0.05)
    Hs, per_point = [], []
    for H in (1, 3, 5, 7, 9):
        run = hb_run(rotor, system, H)
        t0 = time.perf_counter()
        run()
        first = time.perf_counter() - t0
        t, res = median_time(run, repeat)
        Hs.append(H)
        per_point.append(t / len(res.speeds))
        print(f"  {H:>3} {first:>15.3f} {t:>9.3f} {len(res.speeds):>7} "
              f"{per_point[-1] * 1e3:>9.2f}", flush=True)  # fmt: skip
    print(f"  fitted exponent (H ≥ 3): time per point ∝ H^{exponent(Hs, per_point, 3):.2f}")


def part_elements(repeat) -> None:
    print("\nHB FRC (176 DOFs, H = 1, stability) against nonlinear elements")
    print(f"  {'SFDs':>5} {'k':>3} {'time [s]':>9} {'points':>7} {'ms/point':>9}")
    ks, per_point = [], []
    for sfds in (1, 2, 3):
        rotor, system = build(0.05, sfds)
        run = hb_run(rotor, system)
        run()
        t, res = median_time(run, repeat)
        ks.append(system.n_local)
        per_point.append(t / len(res.speeds))
        print(f"  {sfds:>5} {system.n_local:>3} {t:>9.3f} {len(res.speeds):>7} "
              f"{per_point[-1] * 1e3:>9.2f}", flush=True)  # fmt: skip
    print(f"  fitted exponent: time per point ∝ k^{exponent(ks, per_point, 0):.2f}")


def part_newmark(meshes, repeat) -> None:
    from rotordesign.integrate.newmark import Newmark

    print("\nNewmark step (interpreted kernels, 128 steps/rev at 3000 rpm) against DOFs")
    print(f"  {'DOFs':>6} {'µs/step':>9}")
    sizes, times = [], []
    speed, spr, revs = 3000 / RPM, 128, 20
    for h in meshes:
        _, system = build(h)
        nm = Newmark()
        dt = 2 * np.pi / speed / spr
        state = nm.init(system, speed, np.zeros(system.n_dof), np.zeros(system.n_dof))
        state, _ = nm.march(state, dt, spr)  # builds the kernels
        t, _ = median_time(lambda s=state, n=nm, d=dt: n.march(s, d, spr * revs), repeat)
        sizes.append(system.n_dof)
        times.append(t / (spr * revs))
        print(f"  {system.n_dof:>6} {times[-1] * 1e6:>9.1f}", flush=True)
    print(f"  fitted exponent (n ≥ 340): time per step ∝ n^{exponent(sizes, times, 340):.2f}")


def part_campbell(meshes, repeat) -> None:
    from rotordesign.analyses import modal

    print("\nCampbell (20 speeds 0–6000 rpm, 8 modes) and 3 damped critical speeds against DOFs")
    print(f"  {'DOFs':>6} {'Campbell [s]':>13} {'Ω = 0 [s]':>10} {'critical [s]':>13}")
    sizes, camp, crit = [], [], []
    speeds = np.linspace(0, 6000, 20) / RPM
    for h in meshes:
        rotor, _ = build(h)
        t_c, _ = median_time(lambda r=rotor: modal.campbell(r, speeds, n_modes=8), repeat)
        t_0, _ = median_time(lambda r=rotor: modal.natural_frequencies(r, 0.0, 12), repeat)
        t_k, _ = median_time(lambda r=rotor: modal.critical_speeds(r, (0, 10000), 3), repeat)
        sizes.append(rotor.n_dof)
        camp.append(t_c)
        crit.append(t_k)
        print(f"  {rotor.n_dof:>6} {t_c:>13.3f} {t_0:>10.3f} {t_k:>13.3f}", flush=True)
    print(f"  fitted exponents (n ≥ 340): Campbell ∝ n^{exponent(sizes, camp, 340):.2f}, "
          f"critical speeds ∝ n^{exponent(sizes, crit, 340):.2f}")  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="meshes up to 664 DOFs, one repeat")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--parts", default="hb,harmonics,elements,newmark,campbell")
    ap.add_argument("--campbell-max-dofs", type=int, default=1300,
                    help="largest model for the Campbell series")  # fmt: skip
    a = ap.parse_args()
    meshes = MESHES[:4] if a.quick else MESHES
    repeat = 1 if a.quick else a.repeat
    parts = set(a.parts.split(","))
    print(f"paper rotor, SFD C = {SFD['C']:g} m at support 1, 2000–5000 rpm; medians of {repeat}")
    if "hb" in parts:
        part_hb(meshes, repeat)
    if "harmonics" in parts:
        part_harmonics(repeat)
    if "elements" in parts:
        part_elements(repeat)
    if "newmark" in parts:
        part_newmark(meshes, repeat)
    if "campbell" in parts:
        small = [h for h in meshes if build(h)[1].n_dof <= a.campbell_max_dofs]
        part_campbell(small, repeat)


if __name__ == "__main__":
    main()
