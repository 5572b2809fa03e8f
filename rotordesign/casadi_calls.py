"""Fast repeated calls of small CasADi Functions: buffered, mapped over samples, cached.

HB continuation calls the AFT Function a few hundred times per branch and the force laws'
validity measures and Jacobians at hundreds of time samples, so per-call overhead matters more
than the arithmetic: a plain CasADi call from Python costs ~50–150 µs, the buffer API ~5 µs; a
``Map`` over 256 samples of a short law costs ~50 µs, the same map expanded into one SX Function
~10 µs; building and expanding a map costs ~1 ms, so it is built once per law and sample count.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

_CACHE: dict[tuple, tuple] = {}  # (kind, id(f), n) → (f, result): f kept alive and compared


def _cached(kind: str, f: ca.Function, n: int, build):
    hit = _CACHE.get((kind, id(f), n))
    if hit is None or hit[0] is not f:
        if len(_CACHE) > 128:
            _CACHE.clear()
        hit = _CACHE[kind, id(f), n] = (f, build())
    return hit[1]


def sx_expanded(f: ca.Function) -> ca.Function:
    """``f`` as one SX Function where possible (a user's MX-only law stays as it is)."""
    try:
        return f.expand()
    except RuntimeError:
        return f


def mapped(f: ca.Function, n: int) -> ca.Function:
    """``f.map(n)`` expanded, built once per (f, n)."""
    return _cached("map", f, n, lambda: sx_expanded(f.map(n)))


def buffered_map(f: ca.Function, n: int) -> Buffered:
    """:func:`mapped` called through its buffer API, built once per (f, n): a force law sampled
    over a period at point after point of a branch (the casing forces of each support: ~260 →
    ~20 µs a call for the SFD film at 128 samples). Not re-entrant (one buffer per (f, n))."""
    return _cached("buffered map", f, n, lambda: Buffered(mapped(f, n)))


def law_jacobians(f: ca.Function, n: int) -> ca.Function:
    """For a force law ``f(u[k], v[k], p) -> force[k]``: ``(u, v, p) -> (∂f/∂u, ∂f/∂v)`` mapped
    over n samples (u, v: k × n; p: one column, repeated), built once per (f, n)."""

    def build():
        u, v = ca.SX.sym("u", f.size1_in(0)), ca.SX.sym("v", f.size1_in(1))
        p = ca.SX.sym("p", f.size1_in(2))
        force = f(u, v, p)
        jac = ca.Function(
            "law_jacobians", [u, v, p], [ca.jacobian(force, u), ca.jacobian(force, v)]
        )
        return sx_expanded(jac.map(n))

    return _cached("jac", f, n, build)


class Buffered:
    """A CasADi Function called through its buffer API (~5 µs instead of ~50–150 µs per call).

    Outputs are fresh numpy copies (dense, column-major reshaped), so callers may keep them.
    """

    def __init__(self, f: ca.Function):
        self.f = f
        self.args = [np.zeros(f.nnz_in(i)) for i in range(f.n_in())]
        self.res = [np.zeros(f.nnz_out(i)) for i in range(f.n_out())]
        self.shapes = [(f.size1_out(i), f.size2_out(i)) for i in range(f.n_out())]
        # column-major 2-D views of the input buffers: a matrix argument is copied in one go
        self.views = [a.reshape(f.size1_in(i), f.size2_in(i), order="F") for i, a in
                      enumerate(self.args)]  # fmt: skip
        self.buf, self.trigger = f.buffer()
        for i, a in enumerate(self.args):
            self.buf.set_arg(i, memoryview(a))
        for i, r in enumerate(self.res):
            self.buf.set_res(i, memoryview(r))

    def __call__(self, *args, n_out: int | None = None):
        """Outputs (the first ``n_out`` only, if given) for the inputs ``args``."""
        for a, view, v in zip(self.args, self.views, args, strict=True):
            if np.ndim(v) <= 1:
                a[:] = v
            else:
                view[...] = v
        self.trigger()
        pairs = zip(self.res[:n_out], self.shapes[:n_out], strict=True)
        return [r.reshape(s, order="F").copy() for r, s in pairs]
