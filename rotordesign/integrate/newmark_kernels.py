"""The fused CasADi kernels of the Newmark step (see :mod:`rotordesign.integrate.newmark`).

Call overhead dominates small problems (NOTES.md), so a whole step is two CasADi Functions called
through ``Function.buffer`` on numpy arrays bound once: ``pre`` forms the effective load, the
linear back-substitution runs outside, ``post`` adds the harmonic load, runs two Newton updates on
the local nonlinear forces and returns the new state with its residual and ε.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import scipy.sparse as sp

from rotordesign.system import SecondOrderSystem


def step_kernels(system: SecondOrderSystem, jit: bool = False) -> tuple[ca.Function, ca.Function]:
    """The speed-independent whole-step kernels of :class:`_Fused` for one system.

    ``pre(q, v, a, c) -> p = M ã + (C + ΩG) ṽ`` with c = (a0 … a5, Ω); ``post(y, q, v, a, g,
    g_prev, Z, S, xc, xs, cs, c) -> (q1, v1, a1, g1, info)``: harmonic load, two unrolled
    Newton updates from the extrapolated force, ``info = (‖h‖∞, ‖g‖∞, max ε/limit)``, update.
    """
    n, k = system.n_dof, system.n_local
    sym = ca.SX.sym
    q, v, a, c = sym("q", n), sym("v", n), sym("a", n), sym("c", 7)
    qt = c[0] * q + c[2] * v + c[3] * a
    vt = c[1] * q + c[4] * v + c[5] * a
    dm = lambda m: ca.DM(sp.csc_matrix(m))  # noqa: E731  (sparse constants)
    p = dm(system.M) @ qt + dm(system.C) @ vt + c[6] * (dm(system.G) @ vt)
    y, g, gp, Z, S = sym("y", n), sym("g", k), sym("gp", k), sym("Z", n, k), sym("S", k, k)
    xc, xs, cs = sym("xc", n), sym("xs", n), sym("cs", 2)
    q_lin = y + cs[0] * xc + cs[1] * xs
    if k:
        update = newton_update(system)
        BT = dm(system.placement.T)
        ul, w = BT @ q_lin, BT @ vt
        g_it, worst = 2 * g - gp, ca.SX(0)
        for _ in range(2):
            g_it, _, m_it = update(g_it, ul, w, S, c[1])
            worst = ca.fmax(worst, m_it)
        _, h_end, m_end = update(g_it, ul, w, S, c[1])
        info = ca.vertcat(ca.mmax(ca.fabs(h_end)), ca.mmax(ca.fabs(g_it)), ca.fmax(worst, m_end))
        q1 = q_lin + Z @ g_it
    else:
        g_it, info, q1 = g, ca.SX.zeros(3), q_lin
    opts = {"jit": True, "compiler": "shell", "jit_options": {"flags": ["-O1"]}} if jit else {}
    pre = ca.Function("newmark_pre", [q, v, a, c], [p], opts)
    outs = [q1, c[1] * q1 - vt, c[0] * q1 - qt, g_it, info]
    post = ca.Function("newmark_post", [y, q, v, a, g, gp, Z, S, xc, xs, cs, c], outs, opts)
    return pre, post


def newton_kernel(system: SecondOrderSystem) -> ca.Function:
    """(g, u_lin, w, S, a1) -> (h, J⁻¹h, J, max ε/limit) for h(g) = g − f(u_lin + S g, a1 u − w).

    The k×k Newton solve is fused in (symbolic, k ≤ a few): no LAPACK call per iteration.
    """
    k = system.n_local
    g, ul, w = ca.SX.sym("g", k), ca.SX.sym("ul", k), ca.SX.sym("w", k)
    S, a1 = ca.SX.sym("S", k, k), ca.SX.sym("a1")
    u = ul + S @ g
    h = g - system.nonlinear_expression(u, a1 * u - w)
    meas = [ca.SX(0)]
    for e, sl in zip(system.nonlinear, system.local_slices(), strict=True):
        if e.law.measure is not None:
            meas.append(e.law.measure(u[sl], e.params) / e.law.measure_limit)
    J = ca.densify(ca.jacobian(h, g))
    outs = [h, ca.solve(J, h), J, ca.mmax(ca.vertcat(*meas))]
    return ca.Function("newmark_newton", [g, ul, w, S, a1], outs)


def newton_update(system: SecondOrderSystem) -> ca.Function:
    """(g, u_lin, w, S, a1) -> (g − J⁻¹h, h, max ε/limit): one Newton update."""
    kern = newton_kernel(system)
    args = kern.sx_in()
    h, dg, _, meas = kern(*args)
    return ca.Function("newton_update", args, [args[0] - dg, h, meas])


class Fused:
    """Whole-step CasADi kernels with numpy buffers bound once (call overhead ≈ 1 µs).

    ``pre(q, v, a, c) -> p = M ã + (C+ΩG) ṽ``; then ``y = A⁻¹ p`` (SuperLU, outside); then
    ``post(y, q, v, a, g, g_prev, Z, S, xc, xs, cs, c) -> (q1, v1, a1, g1, info)`` does the
    harmonic load, two unrolled Newton updates on the k local forces from the extrapolated
    predictor, the residual/validity measures ``info = (‖h‖∞, ‖g‖∞, max ε/limit)`` and the
    Newmark update.
    """

    def __init__(self, n: int, k: int, kernels: tuple[ca.Function, ca.Function]):
        self.pre_fn, self.post_fn = kernels
        z = np.zeros
        self.q, self.v, self.a, self.c, self.p, self.y = z(n), z(n), z(n), z(7), z(n), z(n)
        self.g, self.g_prev, self.Z, self.S = z(k), z(k), z((n, k), order="F"), z((k, k), order="F")
        self.xc, self.xs, self.cs = z(n), z(n), z(2)
        self.q1, self.v1, self.a1, self.g1, self.info = z(n), z(n), z(n), z(k), z(3)
        self._pre_buf, self.pre_eval = self.pre_fn.buffer()
        self._post_buf, self.post_eval = self.post_fn.buffer()
        for i, arr in enumerate((self.q, self.v, self.a, self.c)):
            self._pre_buf.set_arg(i, memoryview(arr))
        self._pre_buf.set_res(0, memoryview(self.p))
        ins = (self.y, self.q, self.v, self.a, self.g, self.g_prev, self.Z, self.S, self.xc,
               self.xs, self.cs, self.c)  # fmt: skip
        for i, arr in enumerate(ins):
            self._post_buf.set_arg(i, memoryview(arr.reshape(-1, order="A")))
        for i, arr in enumerate((self.q1, self.v1, self.a1, self.g1, self.info)):
            self._post_buf.set_res(i, memoryview(arr))

    def load_state(self, st) -> None:  # a NewmarkState
        self.q[:], self.v[:], self.a[:], self.g[:], self.g_prev[:] = (
            st.q,
            st.v,
            st.a,
            st.g,
            st.g_prev,
        )

    def load_factor(self, fac) -> None:  # a newmark._Factor
        self.c[:6] = fac.coefficients
        self.Z[:], self.S[:], self.xc[:], self.xs[:] = fac.Z, fac.S, fac.xc, fac.xs

    def advance(self) -> None:
        self.g_prev[:] = self.g
        self.q[:], self.v[:], self.a[:], self.g[:] = self.q1, self.v1, self.a1, self.g1

    def arrays(self) -> tuple[np.ndarray, ...]:
        """Copies of the current (q, v, a, g, g_prev)."""
        return tuple(np.copy(x) for x in (self.q, self.v, self.a, self.g, self.g_prev))
