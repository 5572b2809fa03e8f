"""Benchmark: Ipopt on the true peak against a brute-force grid, same design space, same run.

    python benchmarks/bench_optimise.py [--paper] [--grid N]

Default: the stand-in rotor tests/data/optimise_rotor.yaml (56 DOFs, SFD at s2), variables gap C
and position of s2, 1500–9000 rpm, H = 1 (its orbits are circular, so H = 1 is exact), grid N×N
(N = 6). ``--paper``: studies/paper_rotor.yaml with an SFD at support 2, variables C and k_bnl at
support 2, 2000–5500 rpm (as the study), H = 3. Prints wall time, continuation runs and HB
residual + Jacobian calls of each, and the objectives (peak / baseline peak).
"""

from __future__ import annotations

import os

# one BLAS thread: on a small shared machine OpenBLAS threads fighting other processes made the
# 56×56 complex solves of one HB residual 10× slower (measured here: 0.10 s against 0.009 s)
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from rotordesign.continuation import Settings  # noqa: E402
from rotordesign.model.yaml_io import load_model  # noqa: E402
from rotordesign.optimise import (  # noqa: E402
    DesignProblem,
    DesignSpace,
    OptimiseSettings,
    PeakEvaluator,
    PeakSettings,
    Variable,
    grid_search,
    optimise,
)

ROOT = Path(__file__).resolve().parents[1]
RPM = 30.0 / np.pi


def setup(paper: bool):
    if paper:
        sfd = {"mu": 0.02976, "R": 0.025, "L": 0.005, "C": 1.6e-5}
        model = load_model(ROOT / "studies/paper_rotor.yaml", {"supports.support2.sfd": sfd})
        var = [Variable("supports.support2.sfd.C", 1.2e-5, 4e-5),
               Variable("supports.support2.k_bnl", 0.0, 1e9)]  # fmt: skip
        return model, var, ("support2",), (2000.0, 5500.0), 3
    model = load_model(ROOT / "tests/data/optimise_rotor.yaml")
    var = [
        Variable("supports.s2.sfd.C", 1.5e-5, 1e-4, 8e-5),
        Variable("supports.s2.position", 0.55, 0.7),
    ]
    return model, var, ("d2",), (1500.0, 9000.0), 1


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--paper", action="store_true")
    ap.add_argument("--grid", type=int, default=6)
    args = ap.parse_args()
    model, var, nodes, rpm, H = setup(args.paper)
    sfds = tuple(s.name for s in model.supports if s.sfd is not None)
    space = DesignSpace(model, var, tuple(dict.fromkeys(nodes + sfds)))
    ps = PeakSettings(
        (rpm[0] / RPM, rpm[1] / RPM), H, continuation=Settings(step=0.05, step_max=0.2)
    )
    ev = PeakEvaluator(space, ps, nodes)
    p0 = space.baseline()
    ref = {n: ev.evaluate(p0, False).peaks[n][0].amplitude for n in nodes}
    problem = DesignProblem(ev, OptimiseSettings(), ref)
    t = time.perf_counter()
    r = optimise(problem, p0, progress=lambda _: None)
    t_opt = time.perf_counter() - t
    g = grid_search(problem, args.grid, progress=lambda _: None)
    pg, og = g.best
    print(f"model {model.name}: {space.rotor.n_dof} DOFs, H = {H}, {rpm[0]:g}–{rpm[1]:g} rpm")
    print(f"{'method':<14}{'wall [s]':>10}{'continuations':>15}{'HB R+J':>8}  objective  design")
    print(f"{'Ipopt':<14}{t_opt:>10.1f}{r.evaluations['continuation_runs']:>15}"
          f"{r.evaluations['hb_residual_calls']:>8}  {r.objective:.5f}    {r.p}")  # fmt: skip
    print(f"{f'grid {args.grid}^{len(var)}':<14}{g.wall_time:>10.1f}"
          f"{g.evaluations['continuation_runs']:>15}{g.evaluations['hb_residual_calls']:>8}"
          f"  {og:.5f}    {pg}")  # fmt: skip
    print(f"Ipopt at least as good as the grid: {r.objective <= og + 1e-9} ({r.status})")


if __name__ == "__main__":
    main()
