"""Newmark-β reference integrator (SPEC §4), written for speed.

Public API::

    nm = Newmark(NewmarkOptions(newton="full", rtol=1e-10))
    state = nm.init(system, speed, q0, v0, t0=0.0)      # -> NewmarkState
    state = nm.step(state, dt)                          # one step
    state, y = nm.march(state, dt, n_steps, outputs)    # n steps, samples y = outputsᵀ q
    nm.order()  # 2

Average acceleration (δ = 1/2, β = 1/4). Writing a_{n+1} = a0 q − ã and v_{n+1} = a1 q − ṽ, the
step equation is ``A q = p + B f(Bᵀq, a1 Bᵀq − Bᵀṽ)`` with the *linear* effective stiffness
``A = K + a0 M + a1 (C + ΩG)`` and ``p = M ã + (C + ΩG) ṽ + f_ext(t_{n+1})``.

A is factorised once per (speed, Δt) — banded LAPACK LU for an FE shaft, otherwise
``scipy.sparse.linalg.splu`` — together with
``Z = A⁻¹B`` and ``S = BᵀZ`` (k×k, k = number of local nonlinear coordinates). Then
``q = A⁻¹p + Z g`` where g is the local nonlinear force, and Newton–Raphson runs on the k unknowns
``h(g) = g − f(u_lin + S g, ·) = 0``. Its Jacobian ``I − (∂f/∂u + a1 ∂f/∂v) S`` is the Woodbury
form of the consistent tangent ``K_t + a0 M + a1 C_t`` (∂F/∂q̇ included), so each Newton iteration
is exactly a full-system Newton iteration at the cost of a k×k solve; one sparse
back-substitution per step, no dense inverse. ``h`` is the full-system residual projected on the
nonlinear DOFs (the rest is solved exactly), so the residual tolerance is in newtons; the Python
path also accepts a Newton correction J⁻¹h below it (a very stiff damper, J ≫ 1, lifts the
round-off in h above any tolerance).

Call overhead (NOTES.md) is handled by two fused CasADi kernels per system, called through
``Function.buffer`` on numpy arrays bound once (:mod:`.newmark_kernels`): ``pre`` forms p,
SuperLU back-substitutes, ``post`` adds the harmonic load, runs two Newton updates from the linearly
extrapolated force and returns the new state with its residual and ε. Only when that residual
misses the tolerance (or ε ≥ 1 on the way) does the step rerun in Python: damped Newton (the
update halved until the iterate keeps ε < 1 and the residual decreases) from the extrapolated
force, then from the last two converged forces, the force that holds the local displacement
where it was, and zero; if none converges the step is retried as 2, 4, 8, 16 sub-steps.
``newton="modified"`` keeps each step's first tangent (the paper's modified NR) and always takes
the Python path. ``jit=True`` compiles the kernels to C.

Failures are explicit: :class:`~rotordesign.system.ModelValidityError` when a state given to
``init`` has ε ≥ 1; every accepted iterate keeps ε < 1 (the π-film force grows without bound as
ε → 1, so a converged step never reaches it), and a step whose Newton iteration fails, however it
fails (trial iterates at ε ≥ 1 included), raises :class:`NewmarkDivergence` (time, speed,
residual, why) — a trial iterate is never reported as the physics.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from rotordesign.integrate.newmark_kernels import Fused, newton_kernel, step_kernels
from rotordesign.linalg import banded_lu
from rotordesign.system import SecondOrderSystem

BETA, DELTA = 0.25, 0.5
MAX_SUBDIVISIONS = 4  # a step that fails is retried as 2, 4, 8, 16 sub-steps


class NewmarkDivergence(RuntimeError):
    """A Newmark step's Newton iteration failed to reach the residual tolerance (also with
    sub-steps); ``why`` says how."""

    def __init__(self, t: float, speed: float, residual: float, iterations: int, why: str):
        self.t, self.speed, self.residual, self.iterations = t, speed, residual, iterations
        self.why = why
        super().__init__(
            f"Newmark step to t = {t:.6g} s at {speed * 30 / np.pi:.1f} rpm did not converge: "
            f"{why} (residual {residual:.3g} N after {iterations} iterations); reduce Δt "
            "(more steps per revolution) or check the model"
        )


def _near_limit(system: SecondOrderSystem, q: np.ndarray, near: float = 0.9) -> str:
    """A note for a failed step whose last accepted state had an element close to its validity
    limit (an SFD's ε near 1): the orbit grew into the clearance — e.g. a self-excited, unbounded
    motion — which a shorter step does not cure; '' otherwise."""
    measures, found = system.measures(q), []
    for e in system.nonlinear:
        values = measures.get(e.name)
        if (
            values is not None
            and e.law.measure_limit
            and values.max() >= near * e.law.measure_limit
        ):
            found.append(f"{e.name} {e.law.measure_name} = {float(values.max()):.3f}")
    if not found:
        return ""
    return (
        f"; the last accepted step had {', '.join(found)}: the orbit has grown into the "
        "clearance (a growing, self-excited motion?), which a shorter step does not cure"
    )


@dataclass(frozen=True)
class NewmarkOptions:
    newton: str = "full"  # "full" (consistent tangent each iteration) | "modified"
    rtol: float = 1e-10  # ‖h‖∞ (or ‖J⁻¹h‖∞) ≤ rtol·(‖g‖∞ + load scale) + atol   [N]
    atol: float = 1e-12  # [N]
    max_iter: int = 25
    # compile the step kernels to C once per system (falls back to the interpreter without a C
    # compiler). Measured on the 176-DOF paper rotor: 127 → 51 µs per step, ≈ 5 s to compile
    jit: bool = False

    def __post_init__(self) -> None:
        if self.newton not in ("full", "modified"):
            raise ValueError(f"newton must be 'full' or 'modified', got {self.newton!r}")


@dataclass(frozen=True)
class NewmarkState:
    t: float
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    g: np.ndarray  # local nonlinear forces at (t, q, v)
    g_prev: np.ndarray  # ... one step earlier: 2g − g_prev predicts the next step's force
    iterations: int = 0  # Newton iterations of the last step (2 on the fused path)
    problem: _Problem | None = field(default=None, repr=False, compare=False)

    @property
    def speed(self) -> float:
        return self.problem.speed


def _factorise(A, max_band: int = 32):
    """Solver for the effective stiffness A: LAPACK banded LU when A is banded (an FE shaft with
    nodes in axial order: half-bandwidth 7), else SuperLU (modal damping makes A dense).

    Measured on the 176-DOF paper rotor: one banded back-substitution 31 µs, SuperLU 69 µs.
    """
    A = sp.coo_matrix(A)
    n = A.shape[0]
    kl = int(max(0, (A.row - A.col).max(initial=0)))
    ku = int(max(0, (A.col - A.row).max(initial=0)))
    if max(kl, ku) > max_band:
        return spla.splu(A.tocsc()).solve
    ab = np.zeros((2 * kl + ku + 1, n))
    np.add.at(ab, (kl + ku + A.row - A.col, A.col), A.data)
    return banded_lu(ab, kl, ku, "Newmark effective stiffness")


def _coefficients(dt: float) -> tuple[float, ...]:
    a0 = 1 / (BETA * dt**2)
    a1 = DELTA / (BETA * dt)
    a2 = 1 / (BETA * dt)
    a3 = 1 / (2 * BETA) - 1
    a4 = DELTA / BETA - 1
    a5 = dt * (DELTA / (2 * BETA) - 1)
    return a0, a1, a2, a3, a4, a5


@dataclass
class _Factor:
    """Everything that depends on (speed, Δt) only."""

    solve: object
    Z: np.ndarray  # A⁻¹B
    S: np.ndarray  # BᵀA⁻¹B, Fortran order for the CasADi buffer
    xc: np.ndarray  # A⁻¹ f_cos(Ω)
    xs: np.ndarray  # A⁻¹ f_sin(Ω)
    xstatic: np.ndarray | None
    coefficients: tuple[float, ...]  # a0 … a5
    dt: float


class _Problem:
    """A system at one speed: matrices, the fused Newton kernel and its buffers, factor cache."""

    def __init__(self, system: SecondOrderSystem, speed: float, options: NewmarkOptions):
        system = system.at_speed(speed)  # bearings tabulated over speed: frozen at this one
        self.system, self.speed, self.options = system, float(speed), options
        self.M = sp.csc_matrix(system.M)
        self.K = sp.csc_matrix(system.K)
        self.Cl = sp.csc_matrix(system.damping(speed))
        self.MC = sp.hstack([self.M, self.Cl]).tocsr()  # p = [M  C+ΩG] [ã; ṽ] in one product
        self.B = np.ascontiguousarray(system.placement)
        self.BT = np.ascontiguousarray(self.B.T)
        self.fc, self.fs = system.excitation.amplitude(self.speed)
        self.fstatic = system.excitation.f_static
        self.load_scale = float(
            max(np.abs(self.fc).max(initial=0), np.abs(self.fs).max(initial=0), 1e-300)
        )
        self.k = system.n_local
        self.factors: dict[float, _Factor] = {}
        self.eval = None  # the careful-path Newton kernel, built on first need

    def _build_kernel(self) -> None:
        k = self.k
        fn = newton_kernel(self.system)  # (g, ul, w, S, a1) -> (h, J⁻¹h, J, max ε/limit)
        self.kernel = fn  # keep alive: the buffer refers to it
        self.buf, self.eval = fn.buffer()
        self.g_in, self.ul_in, self.w_in = np.zeros(k), np.zeros(k), np.zeros(k)
        self.S_in, self.a1_in = np.zeros((k, k), order="F"), np.zeros(1)
        self.h_out, self.dg_out = np.zeros(k), np.zeros(k)
        self.J_out, self.m_out = np.zeros((k, k), order="F"), np.zeros(1)
        for i, arr in enumerate((self.g_in, self.ul_in, self.w_in, self.S_in, self.a1_in)):
            self.buf.set_arg(i, memoryview(arr.reshape(-1, order="A")))
        for i, arr in enumerate((self.h_out, self.dg_out, self.J_out, self.m_out)):
            self.buf.set_res(i, memoryview(arr.reshape(-1, order="A")))

    def factor(self, dt: float) -> _Factor:
        fac = self.factors.get(dt)
        if fac is None:
            a0, a1 = _coefficients(dt)[:2]
            solve = _factorise(self.K + a0 * self.M + a1 * self.Cl)
            Z = solve(self.B) if self.k else np.zeros((self.system.n_dof, 0))
            xstatic = None if self.fstatic is None else solve(np.asarray(self.fstatic, float))
            fac = _Factor(
                solve,
                Z,
                np.asfortranarray(self.BT @ Z),
                solve(self.fc),
                solve(self.fs),
                xstatic,
                _coefficients(dt),
                dt,
            )
            self.factors[dt] = fac
        return fac

    def local_force(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        if not self.k:
            return np.zeros(0)
        f = self.system.local_force(self.BT @ q, self.BT @ v)[0]
        return np.asarray(f).ravel()

    def where(self, t: float) -> str:
        return f"at t = {t:.6g} s, {self.speed * 30 / np.pi:.1f} rpm"

    def fused(self, kernels: tuple[ca.Function, ca.Function]) -> Fused:
        if not hasattr(self, "_fused"):
            self._fused = Fused(self.system.n_dof, self.k, kernels)
            self._fused.c[6] = self.speed
        return self._fused


class Newmark:
    """Newmark-β (average acceleration) with Newton–Raphson; see the module docstring."""

    def __init__(self, options: NewmarkOptions | None = None):
        self.options = options or NewmarkOptions()
        self._cache: dict[int, tuple] = {}
        self.jit_error = ""  # why JIT compilation fell back, if it did

    def order(self) -> int:
        return 2

    def _kernels(self, system: SecondOrderSystem) -> tuple[ca.Function, ca.Function]:
        """Step kernels, built (and JIT-compiled if asked) once per system, for every speed."""
        entry = self._cache.get(id(system))
        if entry is None or entry[0] is not system:
            try:
                kernels = step_kernels(system, self.options.jit)
            except RuntimeError as exc:  # no working C compiler: interpreted kernels instead
                self.jit_error = str(exc)
                kernels = step_kernels(system, False)
            entry = (system, kernels)
            self._cache[id(system)] = entry
        return entry[1]

    def init(
        self,
        system: SecondOrderSystem,
        speed: float,
        q0: np.ndarray,
        v0: np.ndarray,
        t0: float = 0.0,
    ) -> NewmarkState:
        """State at t0 with the acceleration from the equation of motion (M a = rhs)."""
        prob = _Problem(system, speed, self.options)
        q0 = np.asarray(q0, dtype=float).copy()
        v0 = np.asarray(v0, dtype=float).copy()
        system.check_validity(q0, prob.where(t0))
        g = prob.local_force(q0, v0)
        rhs = system.excitation(t0, prob.speed) + prob.B @ g - prob.Cl @ v0 - prob.K @ q0
        a0 = spla.splu(prob.M).solve(rhs)
        if not np.all(np.isfinite(a0)):
            raise NewmarkDivergence(t0, prob.speed, np.nan, 0, "non-finite initial acceleration")
        return NewmarkState(t0, q0, v0, a0, g, g, 0, prob)

    def step(self, state: NewmarkState, dt: float) -> NewmarkState:
        return self.march(state, dt, 1)[0]

    def march(
        self,
        state: NewmarkState,
        dt: float,
        n_steps: int,
        outputs: np.ndarray | None = None,
        velocities: bool = False,
    ) -> tuple[NewmarkState, np.ndarray]:
        """``n_steps`` steps; returns the final state and y[j] = outputsᵀ q(t0 + j dt), j=0..n
        (``velocities``: followed by the columns outputsᵀ q̇, e.g. for support forces)."""
        prob, fac = state.problem, state.problem.factor(dt)
        outT = np.ascontiguousarray((np.zeros((state.q.size, 0)) if outputs is None else outputs).T)
        m = outT.shape[0]
        y = np.empty((n_steps + 1, 2 * m if velocities else m))
        y[0, :m] = outT @ state.q
        if velocities:
            y[0, m:] = outT @ state.v
        if self.options.newton == "full":
            return self._march_fused(prob, fac, state, n_steps, outT, y, velocities)
        x = (state.t, state.q, state.v, state.a, state.g, state.g_prev, 0)
        for j in range(1, n_steps + 1):  # plain tuples inside the loop: no per-step objects
            x = self._advance(prob, fac, *x[:6])
            y[j, :m] = outT @ x[1]
            if velocities:
                y[j, m:] = outT @ x[2]
        return NewmarkState(*x, prob), y

    def _march_fused(self, prob, fac, state, n_steps, outT, y, velocities=False):
        """Per step: one fused call for the load, one back-substitution, one fused call for
        Newton and the update; the careful Python path only when that call did not converge."""
        fu = prob.fused(self._kernels(prob.system))
        fu.load_state(state)
        fu.load_factor(fac)
        opt, t, om = self.options, state.t, prob.speed
        for j in range(1, n_steps + 1):
            t1 = t + fac.dt
            fu.pre_eval()
            fu.y[:] = fac.solve(fu.p)
            if fac.xstatic is not None:
                fu.y += fac.xstatic
            fu.cs[0], fu.cs[1] = np.cos(om * t1), np.sin(om * t1)
            fu.post_eval()
            res, gmax, meas = fu.info
            if prob.k and not (res <= opt.rtol * (gmax + prob.load_scale) + opt.atol and meas < 1):
                x = self._advance(prob, fac, t, fu.q.copy(), fu.v.copy(), fu.a.copy(),
                                  fu.g.copy(), fu.g_prev.copy())  # fmt: skip
                fu.q1[:], fu.v1[:], fu.a1[:], fu.g1[:] = x[1], x[2], x[3], x[4]
            fu.advance()
            t = t1
            if velocities:
                y[j] = np.concatenate([outT @ fu.q, outT @ fu.v])
            else:
                y[j] = outT @ fu.q
        return NewmarkState(t, *fu.arrays(), 2, prob), y

    def _advance(self, prob, fac, t, q, v, a, g, g_prev):
        """One step of ``fac.dt`` in Python (sub-divided if Newton fails), else
        :class:`NewmarkDivergence` for the step ending at t + Δt."""
        try:
            return self._substep(prob, fac, t, q, v, a, g, g_prev, 0)
        except _NewtonFailure as fail:
            why = (f"{fail.why}, also in {2**MAX_SUBDIVISIONS} sub-steps (the first failing one "
                   f"ends at t = {fail.t:.6g} s)")  # fmt: skip
            t1 = t + fac.dt
            raise NewmarkDivergence(
                t1, prob.speed, fail.residual, fail.iterations, why + _near_limit(prob.system, q)
            ) from None

    def _substep(self, prob, fac, t, q, v, a, g, g_prev, level):
        a0, a1, a2, a3, a4, a5 = fac.coefficients
        qt = a0 * q + a2 * v + a3 * a
        vt = a1 * q + a4 * v + a5 * a
        t1 = t + fac.dt
        om = prob.speed * t1
        q_lin = fac.solve(prob.MC @ np.concatenate([qt, vt]))
        q_lin += np.cos(om) * fac.xc + np.sin(om) * fac.xs
        if fac.xstatic is not None:
            q_lin += fac.xstatic
        iters = 0
        if prob.k:
            try:
                g1, iters = self._newton(prob, fac, q_lin, vt, a1, g, g_prev, q)
            except _NewtonFailure as fail:
                if level == MAX_SUBDIVISIONS:
                    fail.t = t1
                    raise
                return self._subdivide(prob, fac, t, q, v, a, g, g_prev, level)
            q1 = q_lin + fac.Z @ g1
        else:
            g1, q1 = g, q_lin
        return t1, q1, a1 * q1 - vt, a0 * q1 - qt, g1, g, iters

    def _subdivide(self, prob, fac, t, q, v, a, g, g_prev, level):
        """The step as two steps of Δt/2 (factor cached per Δt). The first extrapolates the
        force over Δt/2 (g_prev at t − Δt/2 by interpolation); the result keeps g(t) as the
        previous force, so the next full step extrapolates over Δt as usual."""
        half = prob.factor(fac.dt / 2)
        x = (t, q, v, a, g, 0.5 * (g + g_prev))
        iters = 0
        for _ in range(2):
            x = self._substep(prob, half, *x[:6], level + 1)
            iters += x[6]
        return t + fac.dt, x[1], x[2], x[3], x[4], g, iters

    def _newton(self, prob, fac, q_lin, vt, a1, g, g_prev, q):
        """Damped Newton on h(g) = 0 from the first start inside the model range that converges
        (see :func:`_starts`); every accepted iterate keeps ε < 1. Raises
        :class:`_NewtonFailure` if no start works."""
        if prob.eval is None:
            prob._build_kernel()
        ul = prob.BT @ q_lin
        np.copyto(prob.ul_in, ul)
        np.copyto(prob.w_in, prob.BT @ vt)
        np.copyto(prob.S_in, fac.S)
        prob.a1_in[0] = a1
        tried, total, failure = [], 0, (np.nan, "no start inside the model range (ε < 1)")
        for i, g0 in enumerate(_starts(prob, fac, ul, q, g, g_prev)):
            if tried and any(np.array_equal(g0, other) for other in tried):
                continue
            tried.append(g0)
            res, ok = self._evaluate(prob, g0)
            if not ok:
                continue
            # the paper's modified Newton from the usual start; full damped Newton as fallback
            modified = self.options.newton == "modified" and i == 0
            g1, its, res, why = self._damped_newton(prob, g0, res, modified)
            total += its
            if why is None:
                return g1, total
            failure = (res, why)
        raise _NewtonFailure(failure[0], total, failure[1])

    def _damped_newton(self, prob, g, res, modified):
        """Newton from a valid g: (g, iterations, ‖h‖∞, None), or why it failed instead of None.

        Full Newton halves the update until the iterate stays in the model range and ‖h‖₂²
        decreases sufficiently (Armijo); modified Newton only needs the range."""
        opt = self.options
        J0, worst = None, 0.0
        merit = 0.0 if modified else float(prob.h_out @ prob.h_out)
        for it in range(opt.max_iter + 1):
            tol = opt.rtol * (np.abs(g).max() + prob.load_scale) + opt.atol
            # ‖h‖∞, or after an iteration the full Newton correction J⁻¹h (the error estimate
            # of g, also in newtons): a stiff damper (J ≫ 1) lifts round-off in h above any tol
            if res <= tol or (it and np.abs(prob.dg_out).max() <= tol):
                return g, it, res, None
            if it == opt.max_iter:
                break
            if modified:  # the tangent of the first iterate throughout
                J0 = prob.J_out.copy() if J0 is None else J0
                dg = np.linalg.solve(J0, prob.h_out)
            else:
                dg = prob.dg_out.copy()
            lam = 1.0
            for _ in range(20):
                g_try = g - dg
                res_try, ok = self._evaluate(prob, g_try)
                if ok and modified:
                    break
                if ok:
                    merit_try = float(prob.h_out @ prob.h_out)
                    if merit_try <= (1.0 - 1e-4 * lam) * merit:
                        break
                worst = max(worst, float(prob.m_out[0]))
                dg *= 0.5
                lam *= 0.5
            else:
                self._evaluate(prob, g)  # leave the kernel outputs at the last accepted iterate
                why = "line search found no smaller residual inside the model range"
                if worst >= 1.0:
                    why += f" (trial iterates reached ε/limit = {worst:.3g})"
                return g, it, res, why
            g, res = g_try, res_try
            merit = 0.0 if modified else merit_try
        return g, opt.max_iter, res, "Newton iteration limit"

    @staticmethod
    def _evaluate(prob, g) -> tuple[float, bool]:
        """(‖h‖∞, inside the model range and finite) at g; kernel outputs left at g."""
        np.copyto(prob.g_in, g)
        prob.eval()
        res = float(np.abs(prob.h_out).max())
        return res, bool(np.isfinite(res) and prob.m_out[0] < 1.0)


def _starts(prob, fac, ul, q, g, g_prev):
    """Newton starts, best first: the extrapolated force 2g − g_prev, the last two converged
    forces, the force that holds the local displacement where it was (u_lin + S g = Bᵀq, inside
    the model range whenever the last state was), zero (e.g. after a speed change)."""
    yield 2.0 * g - g_prev
    yield g
    yield g_prev
    try:
        yield np.linalg.solve(fac.S, prob.BT @ q - ul)
    except np.linalg.LinAlgError:
        pass
    yield np.zeros_like(g)


class _NewtonFailure(Exception):
    """Internal: a step's Newton iteration failed from every start (trial iterates only)."""

    def __init__(self, residual: float, iterations: int, why: str):
        self.residual, self.iterations, self.why = residual, iterations, why
        self.t = np.nan  # end of the (sub-)step that failed
        super().__init__(why)
