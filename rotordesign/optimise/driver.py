"""Ipopt on followed peaks, bracketed by two continuations: one to start, one to check.

    result = optimise_tracked(evaluator, settings, reference, limits, p0)

1. A continuation at the start design finds every peak of every output (upper branches of
   bistable bands included: the branch is traced through its folds) — these are followed.
2. Ipopt runs on the :class:`~.tracking.PeakTracker`: each evaluation solves the augmented peak
   systems from the nearest solved design, with exact envelope-theorem gradients; no continuation.
3. A continuation at the optimum checks it: every objective output's largest peak must equal
   the followed one (relative ``check_tol``), and so must every limited output's that is within
   2 % of its limit or above it (relative to the limit), and τ_min where no-bistability is
   required. If a peak that was not followed has grown above them (a new resonance entered the
   range, a shoulder became a peak) or the followed peak was lost, the check's peaks become the
   new tracks and Ipopt starts again from the optimum — at most ``max_rounds`` times; the result
   then says so. The closing continuation is the evaluation reported, so every number is a
   continuation's, not only the tracker's.
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from rotordesign.optimise.ipopt import DesignProblem, OptimiseSettings, optimise, result_at
from rotordesign.optimise.peaks import Evaluation, PeakEvaluator
from rotordesign.optimise.tracking import PeakTracker


def disagreement(problem: DesignProblem, tracked: Evaluation, check: Evaluation) -> tuple:
    """(largest relative difference, output) between the followed and the traced peaks where it
    matters: every objective output, each limited output near or above its limit (within 2 %),
    and τ_min where no bistability is required."""
    worst, where = 0.0, ""
    for name in (*problem.reference, *problem.limits):
        a, b = tracked.top(name).value, check.top(name).value
        if name in problem.reference:
            d = abs(a - b) / max(abs(b), 1e-300)
        else:
            limit = problem.limits[name]
            d = abs(a - b) / limit if max(a, b) >= 0.98 * limit else 0.0
        if d > worst:
            worst, where = d, name
    s = problem.settings
    if s.no_bistability and np.isfinite(tracked.min_tangent):
        a, b = tracked.min_tangent, check.min_tangent
        d = abs(a - b) if min(a, b) <= s.bistability_margin + 0.02 else 0.0  # near active only
        if d > worst:
            worst, where = d, "min_tangent"
    return worst, where


def optimise_tracked(
    evaluator: PeakEvaluator,
    settings: OptimiseSettings,
    reference: dict,
    limits: dict | None = None,
    p0: np.ndarray | None = None,
    start: Evaluation | None = None,
    max_rounds: int = 3,
    check_tol: float = 1e-6,
    progress=print,
    count_start: bool = False,
):
    """Ipopt from p0 (or from ``start``, a continuation evaluation with gradients, e.g. the
    baseline's) on followed peaks; returns the :class:`~.ipopt.OptimisationResult` whose
    evaluation is the closing continuation, with ``evaluations["rounds"]`` Ipopt runs.
    ``count_start``: count a given start's continuation as this run's (it was run for it);
    a warm start from an earlier run's check (a Pareto point) is not counted again."""
    t0, counts0 = time.perf_counter(), dict(evaluator.counter.as_dict())
    if start is None:
        start = evaluator.evaluate(np.asarray(p0, dtype=float), gradient=True)
    p_first = start.p
    history, status, success, rounds, iterations = [], "", False, 0, 0
    while True:
        rounds += 1
        tracker = PeakTracker(evaluator, start, tangent=settings.no_bistability)
        problem = DesignProblem(tracker, settings, reference, limits)
        res = optimise(problem, start.p, progress)
        history += [{**h, "round": rounds} for h in res.history]
        status, success = res.status, res.success
        iterations += res.evaluations["ipopt_iterations"]
        check = evaluator.evaluate(res.p, gradient=True)  # the closing continuation
        worst, where = disagreement(problem, res.evaluation, check)
        if worst <= check_tol:
            break
        progress(f"optimise: the closing continuation differs from the followed peaks by "
                 f"{worst:.2e} ({where}); round {rounds + 1} starts from the optimum with the "
                 f"continuation's peaks")  # fmt: skip
        if rounds >= max_rounds or check.status != "COMPLETED":
            status = f"{status}; closing check differs by {worst:.2e} at {where}"
            break
        start = check
    counts = {k: v - counts0[k] for k, v in evaluator.counter.as_dict().items()}
    counts["continuation_runs"] += int(count_start)
    counts["ipopt_iterations"] = iterations
    counts["rounds"] = rounds
    final = DesignProblem(evaluator, settings, reference, limits)
    out = result_at(final, check, p_first, status, success, history, counts,
                    time.perf_counter() - t0, res.bound_multipliers)  # fmt: skip
    return replace(out, evaluations={**counts, "closing_check_rel_diff": worst})
