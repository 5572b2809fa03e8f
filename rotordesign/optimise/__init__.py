"""Design optimisation against the true peak amplitude: design space, peaks, Ipopt, baselines.

Public API::

    space = DesignSpace(model, [Variable("supports.support2.sfd.C", 1e-5, 3e-5), ...], locations)
    ev = PeakEvaluator(space, PeakSettings(speed_range=(w0, w1), n_harmonics=3), ("support2",))
    e = ev.evaluate(p)                     # true peaks + exact dA*/dp, max ε per SFD, τ_min
    problem = DesignProblem(ev, OptimiseSettings(eps_max=0.9), reference={"support2": a0})
    result = optimise(problem, p0)         # Ipopt (CasADi nlpsol, L-BFGS) on the epigraph
    results = multistart(problem, [p0, p1, ...])
    grid = grid_search(problem, n_per_variable=5)     # brute-force baseline
    check = verify(space, result.p, ev.settings, result.peaks)   # continuation + Newmark
"""

from rotordesign.optimise.design import DesignSpace, Variable
from rotordesign.optimise.grid import GridResult, grid_search
from rotordesign.optimise.ipopt import (
    DesignProblem,
    OptimisationResult,
    OptimiseSettings,
    feasible,
    multistart,
    optimise,
)
from rotordesign.optimise.peaks import Counter, Evaluation, Peak, PeakEvaluator, PeakSettings
from rotordesign.optimise.verify import Verification, verify

__all__ = [
    "Counter",
    "DesignProblem",
    "DesignSpace",
    "Evaluation",
    "GridResult",
    "OptimisationResult",
    "OptimiseSettings",
    "Peak",
    "PeakEvaluator",
    "PeakSettings",
    "Variable",
    "Verification",
    "feasible",
    "grid_search",
    "multistart",
    "optimise",
    "verify",
]
