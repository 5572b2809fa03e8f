"""The design NLP, solved by Ipopt through CasADi's ``nlpsol``.

Variables: the design scaled to z ∈ [0, 1]ⁿ (p = lower + z (upper − lower)) and the epigraph
variable t. The peak evaluation (:mod:`.peaks` by continuation, or :mod:`.tracking` by following
the peaks: value + envelope-theorem gradient either way) is a :class:`casadi.Callback` with an
exact Jacobian, so Ipopt sees

    min t   s.t.   φ_j(p) / φ_j,ref − t ≤ 0    for every peak slot j of every objective output,
                   φ_k(p) / φ_k,max − 1 ≤ 0    for every peak slot k of every limited output
                                                (amplitude [m], transmitted force [N], ε ≤ ε_max),
                   δ − τ_min(p) ≤ 0             optional: no fold on the branch (no bistability),

with a limited-memory (L-BFGS) Hessian. The objective outputs are combined as an epigraph over
all their peaks, each normalised by its reference (the baseline design's peak), so an amplitude
and a force can be minimised together ("max of both ratios"). τ_min is the smallest speed
component of the unit scaled branch tangent: negative exactly when the branch folds over (two
stable solutions at some speed), and it crosses zero smoothly at the cusp where the bistable
region is born; its gradient is by central differences in z (2n extra evaluations, counted),
the only non-exact derivative.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from rotordesign.optimise.peaks import Evaluation


@dataclass(frozen=True)
class OptimiseSettings:
    eps_max: float = 0.9  # SFD validity margin: the short-bearing force law stiffens without bound
    no_bistability: bool = False
    bistability_margin: float = 0.02  # δ: required min speed component of the unit tangent
    max_iter: int = 25
    tol: float = 1e-5
    fd_step: float = 1e-3  # scaled design units, for the τ_min gradient only
    n_peaks: int = 2  # epigraph slots per output (continuation evaluator)
    max_wall_time: float = 3600.0  # [s] Ipopt stops here (guards line searches into failures)


@dataclass(frozen=True)
class OptimisationResult:
    p0: np.ndarray
    p: np.ndarray
    objective: float  # max over objective outputs of peak / reference peak
    peaks: dict[str, float]  # output name -> largest peak at the optimum ([m], [N], [-])
    peak_speeds: dict[str, float]  # [rad/s]
    min_tangent: float
    status: str
    success: bool
    feasible: bool  # limits, ε ≤ ε_max, branch complete, (no fold if required) at the optimum
    history: list[dict] = field(repr=False)
    evaluations: dict = field(default_factory=dict)
    wall_time: float = 0.0
    evaluation: Evaluation | None = field(default=None, repr=False)
    # Ipopt's multipliers of the box bounds of the scaled design z ∈ [0, 1]ⁿ at the optimum
    # (CasADi's lam_x: < 0 the lower bound pushes, > 0 the upper; ~0 off the bounds); empty
    # where no Ipopt run gave them
    bound_multipliers: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)

    @property
    def eps(self) -> dict[str, float]:
        """SFD support -> max ε over the range at the optimum."""
        return {k.removeprefix("eps_"): v for k, v in self.peaks.items() if k.startswith("eps_")}


class DesignProblem:
    """Objective, limits, scaling and caching between a peak evaluator and Ipopt.

    ``reference``: objective output name -> its normalising peak (the baseline's); ``limits``:
    output name -> upper bound on its peak in the output's unit. ε at every SFD is limited to
    ``settings.eps_max`` unless ``limits`` names it.
    """

    def __init__(self, evaluator, settings: OptimiseSettings, reference: dict,
                 limits: dict | None = None):  # fmt: skip
        self.ev, self.settings, self.reference = evaluator, settings, dict(reference)
        self.limits = {n: settings.eps_max for n in evaluator.names if n.startswith("eps_")}
        self.limits.update(limits or {})
        unknown = [n for n in (*self.reference, *self.limits) if n not in evaluator.names]
        if unknown:
            raise ValueError(f"outputs {unknown} are not evaluated ({', '.join(evaluator.names)})")
        if not self.reference:
            raise ValueError("give at least one objective output")
        space = evaluator.space
        self.lo, self.hi = space.lower, space.upper
        self.n = self.lo.size
        self._cache: dict[bytes, tuple[np.ndarray, np.ndarray, Evaluation]] = {}
        self.first_failure = ""  # the reason of the first evaluation that failed in Ipopt's calls

    def slots(self, name: str) -> int:
        slots = getattr(self.ev, "slots", None)
        return slots(name) if slots is not None else self.settings.n_peaks

    @property
    def n_objective(self) -> int:
        return sum(self.slots(n) for n in self.reference)

    @property
    def n_limits(self) -> int:
        return sum(self.slots(n) for n in self.limits)

    @property
    def n_out(self) -> int:
        return self.n_objective + self.n_limits + 1

    def design(self, z: np.ndarray) -> np.ndarray:
        return self.lo + np.asarray(z, dtype=float) * (self.hi - self.lo)

    def scaled(self, p: np.ndarray) -> np.ndarray:
        return (np.asarray(p, dtype=float) - self.lo) / (self.hi - self.lo)

    def objective(self, e: Evaluation) -> float:
        """The true objective at an evaluation: max over objective outputs of top / reference."""
        return max(e.top(n).value / ref for n, ref in self.reference.items())

    def values(self, e: Evaluation) -> np.ndarray:
        return self._pack(e)[0]

    def _pack(self, e: Evaluation, gradient: bool = False):
        """c(z) = [objective slots; limit slots; τ_min] and (optionally) ∂c/∂z."""
        vals, rows = [], []
        dp_dz = self.hi - self.lo
        for scales in (self.reference, self.limits):
            for name, ref in scales.items():
                pk = e.peaks[name][: self.slots(name)]
                pk = pk + [pk[0]] * (self.slots(name) - len(pk))  # duplicates are harmless
                vals += [q.value / ref for q in pk]
                rows += [q.gradient * dp_dz / ref for q in pk] if gradient else []
        vals.append(e.min_tangent)
        rows.append(np.zeros(self.n))
        return np.array(vals), (np.array(rows) if gradient else None)

    def evaluate(self, z: np.ndarray):
        key = np.asarray(z, dtype=float).tobytes()
        if key not in self._cache:
            e = self.ev.evaluate(self.design(z), gradient=True)
            c, J = self._pack(e, gradient=True)
            if self.settings.no_bistability:
                J[-1] = self._tangent_gradient(np.asarray(z, dtype=float))
            if len(self._cache) > 8:
                self._cache.pop(next(iter(self._cache)))
            self._cache[key] = (c, J, e)
        return self._cache[key]

    def guarded(self, z: np.ndarray, k: int) -> np.ndarray:
        """c(z) (k = 0) or ∂c/∂z (k = 1) for Ipopt's callbacks; where the evaluation fails (a
        branch that cannot be traced or followed there), NaN: Ipopt takes it for an evaluation
        error and steps back. Counted, and the first reason kept, for one line after the solve
        instead of a warning per failure."""
        try:
            return self.evaluate(z)[k]
        except (RuntimeError, ValueError, ArithmeticError, np.linalg.LinAlgError) as err:
            self.ev.counter.failed += 1
            self.first_failure = self.first_failure or f"at {self.design(z)}: {err}"
            return np.full((self.n_out,) if k == 0 else (self.n_out, self.n), np.nan)

    def _min_tangent(self, z: np.ndarray) -> float:
        only = getattr(self.ev, "min_tangent", None)
        p = self.design(z)
        return only(p) if only is not None else self.ev.evaluate(p, gradient=False).min_tangent

    def _tangent_gradient(self, z: np.ndarray) -> np.ndarray:
        h, g = self.settings.fd_step, np.zeros(self.n)
        for i in range(self.n):
            zp, zm = z.copy(), z.copy()
            zp[i], zm[i] = min(z[i] + h, 1.0), max(z[i] - h, 0.0)
            g[i] = (self._min_tangent(zp) - self._min_tangent(zm)) / (zp[i] - zm[i])
        return g


class _Peaks(ca.Callback):
    """c(z) for Ipopt; its Jacobian comes from the same cached evaluation."""

    def __init__(self, problem: DesignProblem):
        ca.Callback.__init__(self)
        self.problem = problem
        self.construct("peaks", {"enable_fd": False})

    def get_n_in(self):
        return 1

    def get_n_out(self):
        return 1

    def get_sparsity_in(self, i):
        return ca.Sparsity.dense(self.problem.n, 1)

    def get_sparsity_out(self, i):
        return ca.Sparsity.dense(self.problem.n_out, 1)

    def eval(self, arg):
        return [ca.DM(self.problem.guarded(np.asarray(arg[0]).ravel(), 0))]

    def has_jacobian(self):
        return True

    def get_jacobian(self, name, inames, onames, opts):
        self._jac = _PeaksJacobian(name, self.problem, opts)  # keep a reference alive
        return self._jac


class _PeaksJacobian(ca.Callback):
    def __init__(self, name, problem: DesignProblem, opts):
        ca.Callback.__init__(self)
        self.problem = problem
        self.construct(name, opts)

    def get_n_in(self):
        return 2

    def get_n_out(self):
        return 1

    def get_sparsity_in(self, i):
        p = self.problem
        return ca.Sparsity.dense(p.n, 1) if i == 0 else ca.Sparsity(p.n_out, 1)

    def get_sparsity_out(self, i):
        return ca.Sparsity.dense(self.problem.n_out, self.problem.n)

    def eval(self, arg):
        return [ca.DM(self.problem.guarded(np.asarray(arg[0]).ravel(), 1))]


def optimise(problem: DesignProblem, p0: np.ndarray, progress=print) -> OptimisationResult:
    """Solve the epigraph NLP from design p0 with Ipopt; returns the optimum and its history."""
    s, n = problem.settings, problem.n
    start, counts0 = time.perf_counter(), dict(problem.ev.counter.as_dict())
    peaks_fn = _Peaks(problem)
    w = ca.MX.sym("w", n + 1)
    z, t = w[:n], w[n]
    c = peaks_fn(z)
    no, nl = problem.n_objective, problem.n_limits
    g = [c[:no] - t, c[no : no + nl] - 1.0]
    if s.no_bistability:
        g.append(s.bistability_margin - c[no + nl])
    g = ca.vertcat(*g)
    opts = {
        "ipopt.hessian_approximation": "limited-memory",
        "ipopt.max_iter": s.max_iter,
        "ipopt.tol": s.tol,
        "ipopt.acceptable_tol": 10 * s.tol,
        "ipopt.max_wall_time": s.max_wall_time,
        "ipopt.print_level": 0,
        "print_time": False,
        "show_eval_warnings": False,  # failed evaluations: counted, one line after the solve
    }
    solver = ca.nlpsol("design", "ipopt", {"x": w, "f": t, "g": g}, opts)
    z0 = np.clip(problem.scaled(p0), 0.0, 1.0)
    c0 = problem.evaluate(z0)[0]
    t0 = float(c0[:no].max())
    progress(f"optimise: start at {problem.design(z0)}, objective {t0:.5f}")
    sol = solver(x0=np.append(z0, t0), lbx=np.append(np.zeros(n), -np.inf),
                 ubx=np.append(np.ones(n), np.inf), lbg=-np.inf, ubg=0.0)  # fmt: skip
    stats = solver.stats()
    it = stats.get("iterations", {})
    history = [
        {"iter": i, "objective": float(o), "inf_pr": float(pr), "inf_du": float(du)}
        for i, (o, pr, du) in enumerate(zip(it.get("obj", []), it.get("inf_pr", []),
                                             it.get("inf_du", []), strict=False))
    ]  # fmt: skip
    z_opt = np.clip(np.asarray(sol["x"]).ravel()[:n], 0.0, 1.0)
    lam = np.asarray(sol["lam_x"]).ravel()[:n].copy()
    _, _, e = problem.evaluate(z_opt)
    counts = {k: v - counts0[k] for k, v in problem.ev.counter.as_dict().items()}
    counts["ipopt_iterations"] = int(stats.get("iter_count", len(history)))
    if counts["failed_evaluations"]:
        progress(f"optimise: {counts['failed_evaluations']} evaluations failed (Ipopt stepped "
                 f"back from each); the first {problem.first_failure}")  # fmt: skip
    return result_at(problem, e, problem.design(z0), str(stats.get("return_status", "")),
                     bool(stats.get("success", False)), history, counts,
                     time.perf_counter() - start, lam)  # fmt: skip


def result_at(problem: DesignProblem, e: Evaluation, p0, status: str, success: bool,
              history: list, counts: dict, wall: float,
              bound_multipliers=None) -> OptimisationResult:  # fmt: skip
    """The :class:`OptimisationResult` that reports evaluation ``e`` as the optimum."""
    return OptimisationResult(
        p0=np.asarray(p0, dtype=float), p=e.p, objective=float(problem.objective(e)),
        peaks={n: e.top(n).value for n in problem.ev.names},
        peak_speeds={n: e.top(n).speed for n in problem.ev.names},
        min_tangent=e.min_tangent, status=status, success=success,
        feasible=feasible(problem, e), history=history, evaluations=counts, wall_time=wall,
        evaluation=e,
        bound_multipliers=np.zeros(0) if bound_multipliers is None
        else np.asarray(bound_multipliers, dtype=float),
    )  # fmt: skip


def feasible(problem: DesignProblem, e: Evaluation, tol: float = 1e-6) -> bool:
    s = problem.settings
    ok = e.status == "COMPLETED"
    ok = ok and all(e.top(n).value <= lim * (1 + tol) for n, lim in problem.limits.items())
    if s.no_bistability:
        ok = ok and e.min_tangent >= s.bistability_margin - tol
    return bool(ok)


def multistart(problem: DesignProblem, starts: list[np.ndarray], progress=print):
    """Ipopt from each start (designs p); the results, best first (feasible before infeasible).

    Ranked by feasibility and objective only, not by Ipopt's success flag: every objective is
    the traced branch's true peak at that design, so a feasible design from a run that stopped
    early (``success`` False, ``status`` says why) is still a real, better design; the caller
    reports its status beside it."""
    out = []
    for p0 in starts:
        try:
            out.append(optimise(problem, p0, progress))
        except RuntimeError as err:  # a start whose branch cannot be traced: reported, skipped
            progress(f"optimise: start {p0} failed: {err}")
    return sorted(out, key=lambda r: (not r.feasible, r.objective))
