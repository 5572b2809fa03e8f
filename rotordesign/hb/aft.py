"""The numeric AFT: force laws mapped over the time samples, Fourier products in NumPy.

F_nl(X) = DFT f(IDFT X, Ω IDFT' X) with f the stacked force laws, and its Jacobian

    ∂F/∂X = Σ_j G[:, j] ⊗ (∂f/∂u_j E[j, :] + Ω ∂f/∂v_j E'[j, :]),

where E = IDFT (N × 2H+1), E' = E d/dτ, G = DFT and ∂f/∂u_j, ∂f/∂v_j are the laws' k × k
Jacobians at sample j (CasADi AD). The laws are evaluated by one CasADi Function mapped over the
N samples, built once per (laws, N) and shared by every HB; the DFT products are BLAS calls.
An unrolled SX expression of the whole AFT (the first version) grew as N · H² · k² and cost
294 000 instructions and 5 s to build at H = 7 on the paper rotor; this costs ~12 000 law
instructions and a few small matrix products per call, and milliseconds to build.

Per call the fixed cost dominates for small models (each NumPy call costs 1–5 µs on the 2-core
machine), so :meth:`SampledAFT.parts` makes five: [E; E'] X into the law's input buffers, the
law (which takes Ω and scales V = Ω V̂ itself), G [f, ∂f/∂v V̂] and [GE, GE'] [∂f/∂u; Ω ∂f/∂v]
read straight from its output buffers, and the (c, d, a, b) gather (none for k = 1). Measured
(issue 15): the Duffing H = 7 residual at a kept speed 77 → 38 µs, the paper rotor's 96 → 63 µs.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from rotordesign.casadi_calls import sx_expanded
from rotordesign.hb.fourier import FourierBasis
from rotordesign.system import SecondOrderSystem

_CACHE: dict[tuple, tuple] = {}  # (law ids, N, kind) → (laws, Function): laws kept alive


def _laws(system: SecondOrderSystem) -> tuple:
    return tuple((e.law.function, e.params.size, e.law.n_local) for e in system.nonlinear)


def law_samples(system: SecondOrderSystem, n: int, kind: str) -> ca.Function:
    """The stacked force laws mapped over n samples, (U, V, P) with U, V (k × n), P the stacked
    parameters (not repeated). ``kind``: "f" → f (k × n); "jac" → f, ∂f/∂u, ∂f/∂v (k × n·k, the
    samples' k × k blocks side by side); "param" → ∂f/∂P (k × n·n_p). "residual" takes
    (U, V̂, P, Ω) with V = Ω V̂ (V̂ = E' X) and gives f, ∂f/∂v V̂ (k × n), ∂f/∂u, Ω ∂f/∂v
    (k × n·k): what :meth:`SampledAFT.parts` needs with no NumPy scaling after the call. Built once
    per laws and n."""
    laws = _laws(system)
    key = (tuple((id(f), m) for f, m, _ in laws), n, kind)
    hit = _CACHE.get(key)
    if hit is not None and all(a is b for (a, _, _), (b, _, _) in zip(hit[0], laws, strict=True)):
        return hit[1]
    k, n_p = system.n_local, sum(m for _, m, _ in laws)
    u, v, p = ca.SX.sym("u", k), ca.SX.sym("v", k), ca.SX.sym("p", n_p)
    parts, i, j = [], 0, 0
    for f, m, kl in laws:
        parts.append(f(u[i : i + kl], v[i : i + kl], p[j : j + m]))
        i, j = i + kl, j + m
    force = ca.vertcat(*parts)
    ins, repeated = [u, v, p], [False, False, True]
    if kind == "residual":  # v = Ω v̂: the law sees V = Ω V̂; Ω and P are not mapped
        vh, w = ca.SX.sym("vh", k), ca.SX.sym("w")
        force = ca.substitute(force, v, w * vh)
        dv = ca.substitute(ca.jacobian(ca.vertcat(*parts), v), v, w * vh)
        outs = [force, dv @ vh, ca.jacobian(force, u), w * dv]
        ins, repeated = [u, vh, p, w], [False, False, True, True]
    else:
        outs = {
            "f": [force],
            "jac": [force, ca.jacobian(force, u), ca.jacobian(force, v)],
            "param": [ca.jacobian(force, p)],
        }[kind]
    sample = ca.Function("law_sample", ins, [ca.densify(o) for o in outs], {"cse": True})
    mapped = sx_expanded(sample.map(n, repeated, [False] * len(outs)))
    if len(_CACHE) > 64:
        _CACHE.clear()
    _CACHE[key] = (laws, mapped)
    return mapped


class SampledAFT:
    """F_nl(X, Ω) and its derivatives for the stacked nonlinear elements of ``system``.

    Called a few hundred times per branch, so the samples are written straight into the law
    Function's input buffers and its outputs read in place (column-major k × N·k is, read
    row-major, N × k·k: one row per sample, no copy); the Jacobian's (c, d, a, b) → (c·k + a,
    d·k + b) reordering is one gather with a precomputed index."""

    def __init__(self, system: SecondOrderSystem, basis: FourierBasis):
        self.system, self.basis, self.k = system, basis, system.n_local
        self.n_time, self.n_coef = basis.n_time, basis.n_coef
        k, N, nc = self.k, self.n_time, self.n_coef
        E, G = basis.idft, basis.dft
        Ed = E @ basis.d_tau
        self.E, self.Ed, self.G = E, Ed, np.ascontiguousarray(G)
        # (GE)ᵀ[c·nc + d, j] = G[c, j] E[j, d]: the sample terms of the Jacobian, one matmul
        self.GE_T = np.ascontiguousarray(np.einsum("cj,jd->cdj", G, E).reshape(nc * nc, N))
        self.GEd_T = np.ascontiguousarray(np.einsum("cj,jd->cdj", G, Ed).reshape(nc * nc, N))
        # Mu[c·nc + d, b·k + a] → J[c·k + a, d·k + b]
        c, a, d, b = np.meshgrid(*(np.arange(m) for m in (nc, k, nc, k)), indexing="ij")
        self._gather = ((c * nc + d) * k * k + b * k + a).reshape(nc * k, nc * k)
        self._calls: dict[str, tuple] = {}
        # parts: [E; E'] X in one product, [GE, GE'] [∂f/∂u; Ω ∂f/∂v] in one product, and for
        # k = 1 the gather is the identity (a reshape)
        self._EEd = np.ascontiguousarray(np.vstack([E, Ed]))
        self._GEs_T = np.ascontiguousarray(np.hstack([self.GE_T, self.GEd_T]))
        self._identity_gather = k == 1
        self._parts: tuple | None = None

    def _call(self, kind: str, x: np.ndarray, speed: float, P: np.ndarray):
        """The law Function's outputs (views of its buffers, valid until the next call)."""
        hit = self._calls.get(kind)
        if hit is None:
            f = law_samples(self.system, self.n_time, kind)
            args = [np.zeros(f.nnz_in(i)) for i in range(f.n_in())]
            res = [np.zeros(f.nnz_out(i)) for i in range(f.n_out())]
            buf, trigger = f.buffer()
            for i, arr in enumerate(args):
                buf.set_arg(i, memoryview(arr))
            for i, arr in enumerate(res):
                buf.set_res(i, memoryview(arr))
            shape = (self.n_time, self.k)  # column-major k × N = row-major N × k
            hit = self._calls[kind] = (
                buf,
                trigger,
                args[0].reshape(shape),
                args[1].reshape(shape),
                args[2],
                res,
            )
        _, trigger, u, v, p, res = hit
        coef = x.reshape(self.n_coef, self.k)
        np.matmul(self.E, coef, out=u)
        np.matmul(self.Ed, coef, out=v)
        v *= speed
        p[:] = P
        trigger()
        return res

    def forces(self, x: np.ndarray, speed: float, P: np.ndarray) -> np.ndarray:
        """F_nl (n_unknowns,)."""
        f = self._call("f", x, speed, P)[0].reshape(self.n_time, self.k)
        return (self.G @ f).ravel()

    def coefficients(self, x: np.ndarray, speed: float, P: np.ndarray):
        """(F, ∂F/∂X, ∂F/∂Ω)."""
        FF, J = self.parts(x, speed, P)
        return FF[0], J, FF[1]

    def _parts_buffers(self) -> tuple:
        """The "residual" law Function's buffers, laid out so that one product reads them: its
        inputs U, V̂ are the two halves of one (2N, k) array (row-major N × k = column-major
        k × N), its outputs f, ∂f/∂v V̂ the halves of one (2, N, k) array and ∂f/∂u, Ω ∂f/∂v the
        halves of one (2N, k·k) array."""
        if self._parts is None:
            k, N = self.k, self.n_time
            f = law_samples(self.system, N, "residual")
            uv, p, w = np.zeros((2 * N, k)), np.zeros(f.nnz_in(2)), np.zeros(1)
            ff, jj = np.zeros((2, N, k)), np.zeros((2 * N, k * k))
            buf, trigger = f.buffer()
            flat_uv, flat_ff, flat_jj = uv.reshape(-1), ff.reshape(-1), jj.reshape(-1)
            for i, arr in enumerate((flat_uv[: N * k], flat_uv[N * k :], p, w)):
                buf.set_arg(i, memoryview(arr))
            for i, arr in enumerate(
                (flat_ff[: N * k], flat_ff[N * k :], flat_jj[: N * k * k], flat_jj[N * k * k :])
            ):
                buf.set_res(i, memoryview(arr))
            self._parts = (buf, trigger, uv, p, w, ff, jj)
        return self._parts

    def parts(self, x: np.ndarray, speed: float, P: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """([F; ∂F/∂Ω] (2 × n, rows contiguous), ∂F/∂X (n × n)) in a handful of NumPy calls: the
        residual's fixed cost per call is what a small model's continuation pays (issue 15).
        ∂F/∂Ω = G (∂f/∂v · E' X) since V = Ω E' X."""
        _, trigger, uv, p, w, ff, jj = self._parts_buffers()
        np.dot(self._EEd, x.reshape(self.n_coef, self.k), out=uv)  # dot: less overhead than @
        p[:] = P
        w[0] = speed
        trigger()
        n = self.n_coef * self.k
        FF = np.matmul(self.G, ff).reshape(2, n)
        J = self._GEs_T.dot(jj)  # (nc·nc, k·k), [c·nc + d, b·k + a]
        J = J.reshape(n, n) if self._identity_gather else J.ravel()[self._gather]
        return FF, J

    def stacked(self, x: np.ndarray, speed: float, P: np.ndarray) -> np.ndarray:
        """[F, ∂F/∂Ω, ∂F/∂X] side by side (n × n + 2)."""
        FF, J = self.parts(x, speed, P)
        return np.column_stack([FF.T, J])

    def param_jacobian(self, x: np.ndarray, speed: float, P: np.ndarray) -> np.ndarray:
        """∂F_nl/∂P (n_unknowns × n_params)."""
        k, N, n_p = self.k, self.n_time, P.size
        # column-major k × N·n_p: [a, j·n_p + p] at (j·n_p + p)·k + a → row-major (N, n_p, k)
        jp = self._call("param", x, speed, P)[0].reshape(N, n_p, k)
        return np.tensordot(self.G, jp, axes=(1, 0)).transpose(0, 2, 1).reshape(-1, n_p)
