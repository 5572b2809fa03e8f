"""The design NLP, solved by Ipopt through CasADi's ``nlpsol``.

Variables: the design scaled to z ∈ [0, 1]ⁿ (p = lower + z (upper − lower)) and the epigraph
variable t. The peak evaluation (continuation + peak refinement + envelope-theorem gradient,
:mod:`.peaks`) is a :class:`casadi.Callback` with an exact Jacobian, so Ipopt sees

    min t   s.t.   A_j(p) / A_j,ref − t ≤ 0     for every peak slot j (true, refined peaks),
                   ε_s(p) − ε_max ≤ 0           for every SFD s (max ε over the whole range),
                   δ − τ_min(p) ≤ 0             optional: no fold on the branch (no bistability),

with a limited-memory (L-BFGS) Hessian. τ_min is the smallest speed component of the unit scaled
branch tangent: negative exactly when the branch folds over (two stable solutions at some speed),
and it crosses zero smoothly at the cusp where the bistable region is born; its gradient is by
central differences in z (2n extra continuations, counted), the only non-exact derivative.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from rotordesign.optimise.peaks import Evaluation, PeakEvaluator


@dataclass(frozen=True)
class OptimiseSettings:
    eps_max: float = 0.9  # SFD validity margin: the short-bearing force law stiffens without bound
    no_bistability: bool = False
    bistability_margin: float = 0.02  # δ: required min speed component of the unit tangent
    max_iter: int = 25
    tol: float = 1e-5
    fd_step: float = 1e-3  # scaled design units, for the τ_min gradient only
    n_peaks: int = 2  # epigraph slots per location
    max_wall_time: float = (
        3600.0  # [s] Ipopt stops here (guards line searches into failing designs)
    )


@dataclass(frozen=True)
class OptimisationResult:
    p0: np.ndarray
    p: np.ndarray
    objective: float  # max over locations of peak / reference peak
    peaks: dict[str, float]  # location -> largest peak amplitude at the optimum [m]
    peak_speeds: dict[str, float]  # [rad/s]
    eps: dict[str, float]
    min_tangent: float
    status: str
    success: bool
    feasible: bool  # ε ≤ ε_max, branch complete, (no fold if required) at the returned design
    history: list[dict] = field(repr=False)
    evaluations: dict = field(default_factory=dict)
    wall_time: float = 0.0


class DesignProblem:
    """Scaling, peak slots and caching between the evaluator and Ipopt."""

    def __init__(self, evaluator: PeakEvaluator, settings: OptimiseSettings, reference: dict):
        self.ev, self.settings, self.reference = evaluator, settings, dict(reference)
        space = evaluator.space
        self.lo, self.hi = space.lower, space.upper
        self.n = self.lo.size
        self._cache: dict[bytes, tuple[np.ndarray, np.ndarray, Evaluation]] = {}

    @property
    def n_slots(self) -> int:
        return self.settings.n_peaks * len(self.ev.locations)

    @property
    def n_out(self) -> int:
        return self.n_slots + len(self.ev.sfds) + 1

    def design(self, z: np.ndarray) -> np.ndarray:
        return self.lo + np.asarray(z, dtype=float) * (self.hi - self.lo)

    def scaled(self, p: np.ndarray) -> np.ndarray:
        return (np.asarray(p, dtype=float) - self.lo) / (self.hi - self.lo)

    def values(self, e: Evaluation) -> np.ndarray:
        return self._pack(e)[0]

    def _pack(self, e: Evaluation, gradient: bool = False):
        """Constraint functions c(z) = [slots; ε per SFD; τ_min] and (optionally) ∂c/∂z."""
        vals, rows = [], []
        dp_dz = self.hi - self.lo
        for loc in self.ev.locations:
            ref = self.reference[loc]
            pk = e.peaks[loc][: self.settings.n_peaks]
            pk = pk + [pk[0]] * (self.settings.n_peaks - len(pk))  # duplicates are harmless
            vals += [q.amplitude / ref for q in pk]
            rows += [q.gradient * dp_dz / ref for q in pk] if gradient else []
        for _, support in self.ev.sfds:
            value, g = e.eps[support]
            vals.append(value)
            rows += [g * dp_dz] if gradient else []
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

    def _tangent_gradient(self, z: np.ndarray) -> np.ndarray:
        h, g = self.settings.fd_step, np.zeros(self.n)
        for i in range(self.n):
            zp, zm = z.copy(), z.copy()
            zp[i], zm[i] = min(z[i] + h, 1.0), max(z[i] - h, 0.0)
            tp = self.ev.evaluate(self.design(zp), gradient=False).min_tangent
            tm = self.ev.evaluate(self.design(zm), gradient=False).min_tangent
            g[i] = (tp - tm) / (zp[i] - zm[i])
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
        return [ca.DM(self.problem.evaluate(np.asarray(arg[0]).ravel())[0])]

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
        return [ca.DM(self.problem.evaluate(np.asarray(arg[0]).ravel())[1])]


def optimise(problem: DesignProblem, p0: np.ndarray, progress=print) -> OptimisationResult:
    """Solve the epigraph NLP from design p0 with Ipopt; returns the optimum and its history."""
    s, n = problem.settings, problem.n
    start, counts0 = time.perf_counter(), dict(problem.ev.counter.as_dict())
    peaks_fn = _Peaks(problem)
    w = ca.MX.sym("w", n + 1)
    z, t = w[:n], w[n]
    c = peaks_fn(z)
    ns, ne = problem.n_slots, len(problem.ev.sfds)
    g = [c[:ns] - t, c[ns : ns + ne] - s.eps_max]
    if s.no_bistability:
        g.append(s.bistability_margin - c[ns + ne])
    g = ca.vertcat(*g)
    opts = {
        "ipopt.hessian_approximation": "limited-memory",
        "ipopt.max_iter": s.max_iter,
        "ipopt.tol": s.tol,
        "ipopt.acceptable_tol": 10 * s.tol,
        "ipopt.max_wall_time": s.max_wall_time,
        "ipopt.print_level": 0,
        "print_time": False,
    }
    solver = ca.nlpsol("design", "ipopt", {"x": w, "f": t, "g": g}, opts)
    z0 = np.clip(problem.scaled(p0), 0.0, 1.0)
    c0 = problem.evaluate(z0)[0]
    t0 = float(c0[:ns].max())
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
    _, _, e = problem.evaluate(z_opt)
    counts = {k: v - counts0[k] for k, v in problem.ev.counter.as_dict().items()}
    counts["ipopt_iterations"] = int(stats.get("iter_count", len(history)))
    obj = max(e.peaks[loc][0].amplitude / problem.reference[loc] for loc in problem.ev.locations)
    return OptimisationResult(
        p0=problem.design(z0), p=problem.design(z_opt), objective=float(obj),
        peaks={loc: e.peaks[loc][0].amplitude for loc in problem.ev.locations},
        peak_speeds={loc: e.peaks[loc][0].speed for loc in problem.ev.locations},
        eps={k: v[0] for k, v in e.eps.items()}, min_tangent=e.min_tangent,
        status=str(stats.get("return_status", "")), success=bool(stats.get("success", False)),
        feasible=feasible(problem, e),
        history=history, evaluations=counts, wall_time=time.perf_counter() - start,
    )  # fmt: skip


def feasible(problem: DesignProblem, e: Evaluation, tol: float = 1e-6) -> bool:
    s = problem.settings
    ok = all(v[0] <= s.eps_max + tol for v in e.eps.values()) and e.status == "COMPLETED"
    if s.no_bistability:
        ok = ok and e.min_tangent >= s.bistability_margin - tol
    return ok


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
