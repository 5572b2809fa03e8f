"""What a designer bounds or minimises, as functions of one HB solution of design p.

* ``amplitude`` at a node (support or mass): the orbit radius max_τ |(v, w)(τ)| [m] — the shared
  amplitude definition (clearances at disks and seals), measured from the orbit's mean position
  when a static load (gravity) moves it off the axis (``HarmonicBalance.about_mean``), as the hb
  analysis and Newmark measure it: the static sag is not vibration;
* ``force`` at a support: max over the period of |F(τ)| [N], F the force the support passes to
  its casing, exactly as :mod:`rotordesign.forces.transmitted` defines and samples it
  (K u + C u̇ − Σ f over the support's elements, the force laws evaluated on the orbit, not
  truncated to the HB harmonics) — the number the hb analysis reports;
* ``eps`` at a support with an SFD: max over the period of the law's validity measure ε(u) [-].

Each is evaluated along a whole branch (to find its local maxima) and, at one point, with the
exact derivatives ∂/∂x, ∂/∂Ω, ∂/∂p that the peak refinement and the envelope-theorem peak
gradient need: the maximising instant τ* is refined by Newton (CasADi derivatives in τ), and at
τ* the value's derivatives are CasADi's (the casing force built from the transmitted-force
module on symbols) chained with the phasor sensitivities of
:class:`~rotordesign.optimise.sensitivity.PointSensitivity`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from types import SimpleNamespace

import casadi as ca
import numpy as np

from rotordesign.forces.transmitted import (
    LinearPart,
    Support,
    magnitude,
    periodic_force,
    rotor_supports,
    samples_from_phasors,
    supports_of,
)
from rotordesign.hb.fourier import basis_matrix
from rotordesign.hb.residual import HarmonicBalance, orbit_amplitudes
from rotordesign.optimise.design import DesignSpace, _kind
from rotordesign.optimise.sensitivity import Gradient, PointSensitivity

KINDS = {"amplitude": "m", "force": "N", "eps": "-"}


@dataclass(frozen=True)
class Output:
    kind: str  # amplitude | force | eps
    location: str  # node for amplitude, support for force and eps

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"output kind {self.kind!r}: choose one of {', '.join(KINDS)}")

    @property
    def name(self) -> str:
        return f"{self.kind}_{self.location}"

    @property
    def unit(self) -> str:
        return KINDS[self.kind]


def _periodic_max(sup: Support, U: np.ndarray, speeds: np.ndarray, n: int = 512) -> np.ndarray:
    """:func:`~rotordesign.forces.transmitted.periodic_force`'s max |F| at every branch point
    (U: (points, H+1, 2) support phasors): the same 512 samples a period, one casing-force call
    for the whole branch where the support's linear parts do not depend on the speed."""
    if not all(getattr(part, "constant", True) for part in sup.linear):
        pairs = zip(U, speeds, strict=True)
        return np.array([periodic_force(sup, Ui, w, n).max for Ui, w in pairs])
    h = np.arange(U.shape[1])
    E = np.exp(1j * np.outer(h, 2 * np.pi * np.arange(n) / n))  # (H+1, n)
    u = np.einsum("phi,hn->ipn", U, E).real.reshape(2, -1)
    v = np.einsum("phi,hn->ipn", U * (1j * h[None, :, None] * speeds[:, None, None]), E)
    F = sup.casing_force(u, v.real.reshape(2, -1), float(speeds[0]) if len(speeds) else 0.0)
    return magnitude(F).reshape(len(speeds), n).max(axis=1)


def parse(text: str | Output) -> Output:
    """``amplitude_c6``, ``force_support2``, ``eps_support2`` (or a bare node: its amplitude)."""
    if isinstance(text, Output):
        return text
    kind, sep, location = text.partition("_")
    return Output(kind, location) if sep and kind in KINDS else Output("amplitude", text)


class Outputs:
    """The outputs of one design space: values along a branch, exact gradients at a point."""

    def __init__(self, space: DesignSpace, outputs: Sequence[Output]):
        self.space, self.outputs = space, tuple(outputs)
        supports = {s.name: s for s in space.model.supports}
        self._element_index, start = {}, 0  # element name -> (local slice, param offset, law)
        k0 = 0
        for ename, _, law, params in space.element_table:
            self._element_index[ename] = (slice(k0, k0 + law.n_local), start, law)
            k0, start = k0 + law.n_local, start + params.size
        for o in self.outputs:
            if o.kind != "amplitude" and o.location not in supports:
                raise ValueError(f"output {o.name}: {o.location!r} is not a support")
            if o.kind == "eps" and supports[o.location].sfd is None:
                raise ValueError(f"output {o.name}: support {o.location} has no SFD")
            if o.kind != "eps" and o.location not in space.locations:
                raise ValueError(f"output {o.name}: {o.location!r} is not a design-space location")
        self._fns: dict[tuple, ca.Function] = {}
        self._supports: tuple | None = None  # (system, {name: Support}) of the last design seen

    def support(self, system, name: str) -> Support:
        """The transmitted-force module's :class:`Support` ``name`` of a design's system."""
        if self._supports is None or self._supports[0] is not system:
            groups = rotor_supports(self.space.model, system)
            self._supports = (system, {g.name: g for g in groups})
        return self._supports[1][name]

    # --- along a branch ---------------------------------------------------------------------------
    def along(self, hb: HarmonicBalance, p, X: np.ndarray, speeds: np.ndarray, names=None) -> dict:
        """Output name -> values at every branch point (X: (n_points, n_x), speeds [rad/s]);
        ``names``: only these outputs."""
        chosen = [o for o in self.outputs if names is None or o.name in names]
        out, located = {}, [o for o in chosen if o.kind != "eps"]
        if located:
            pl = self.space.placements(p)
            R = hb.responses(X, speeds, np.hstack([pl[o.location] for o in located]))
            for j, o in enumerate(located):
                U = R[:, :, 2 * j : 2 * j + 2]  # (points, H+1, 2) phasors at the location
                if o.kind == "amplitude":  # about the orbit's mean under a static load, as hb
                    out[o.name] = orbit_amplitudes(U, about_mean=hb.about_mean)
                else:
                    out[o.name] = _periodic_max(self.support(hb.system, o.location), U, speeds)
        for o in chosen:
            if o.kind == "eps":
                element = f"{o.location}.sfd"
                out[o.name] = np.array([hb.max_measures(x)[element] for x in X])
        return out

    # --- at one point, with derivatives -----------------------------------------------------------
    def gradient(self, ps: PointSensitivity, p, output: Output, derivs=None) -> Gradient:
        if output.kind == "amplitude":
            P = self.space.placements(p)[output.location]
            return ps.amplitude(P, output.location, derivs)
        if output.kind == "force":
            return self._force_gradient(ps, p, output.location, derivs)
        return self._measure_gradient(ps, f"{output.location}.sfd", derivs)

    def _force_gradient(self, ps: PointSensitivity, p, support: str, derivs) -> Gradient:
        """max_τ |F(τ)| of the casing force at ``support``, τ* refined by Newton on d|F|²/dτ, and
        its derivatives at τ* through the support phasors U_h (exact, envelope theorem)."""
        hb, w = ps.hb, ps.w
        sup = self.support(hb.system, support)
        P = self.space.placements(p)[support]
        U = ps.q @ P  # (H+1, 2)
        K = sum((np.asarray(part.stiffness(w)) for part in sup.linear), np.zeros((2, 2)))
        C = sum((np.asarray(part.damping(w)) for part in sup.linear), np.zeros((2, 2)))
        Pe = np.concatenate([e.params for e in sup.elements] or [np.zeros(0)])
        f = self._force_function(sup, hb.n_harmonics)
        n = 512  # as periodic_force samples it
        u, v = samples_from_phasors(U, w, n)
        t = 2 * np.pi * float(np.argmax(magnitude(sup.casing_force(u, v, w)))) / n
        args = lambda tau: (U.real, U.imag, w, tau, K, C, Pe)  # noqa: E731
        for _ in range(20):
            phi, d1, d2 = (float(np.asarray(r).ravel()[0]) for r in f(*args(t))[:3])
            if d2 >= 0 or abs(d1) <= 1e-15 * max(phi, 1e-300):
                break
            t -= d1 / d2
        phi, _, _, dUr, dUi, dW, dK, dC, dPe = (np.asarray(r) for r in f(*args(t)))
        A = float(np.sqrt(max(phi.ravel()[0], 0.0)))
        half = 0.5 / max(A, 1e-300)  # d|F| = d|F|² / (2|F|)
        dUr, dUi = half * dUr.reshape(2, -1).T, half * dUi.reshape(2, -1).T  # (H+1, 2)
        Ux, Uw, Up = ps.phasor_derivatives(P, support, derivs)
        G = dUr - 1j * dUi  # dA = Re Σ_h G_h · dU_h  (Re(G dU) = dUr·Re dU + dUi·Im dU)
        dx = np.einsum("hi,hik->k", G, Ux).real
        dw = float(np.einsum("hi,hi->", G, Uw).real + half * float(dW.ravel()[0]))
        dp = np.einsum("hi,hik->k", G, Up).real if derivs else np.zeros(0)
        offsets = self._support_param_offsets(sup)
        for i, d in enumerate(derivs or ()):
            if d.param is not None and d.param in offsets:
                dp[i] += half * float(dPe.ravel()[offsets[d.param]])
        for i, (dKi, dCi) in enumerate(self._link_derivatives(p, support, derivs)):
            if dKi is not None:
                dp[i] += half * float(np.sum(dK.reshape(2, 2, order="F") * dKi))
                dp[i] += half * float(np.sum(dC.reshape(2, 2, order="F") * dCi))
        return Gradient(A, t, dx, dw, dp)

    def _support_param_offsets(self, sup: Support) -> dict[int, int]:
        """Stacked design-space parameter index -> index into the support's own parameters."""
        out, local = {}, 0
        for e in sup.elements:
            _, start, law = self._element_index[e.name]
            for j in range(len(law.param_names)):
                out[start + j] = local + j
            local += len(law.param_names)
        return out

    def _link_derivatives(self, p, support: str, derivs) -> list:
        """Per design variable, (∂K_s, ∂C_s) of the support's linear parts, or (None, None): only
        its own k_b changes them (the parts are affine in k_b, so a unit difference is exact)."""
        out = []
        for i, name in enumerate(self.space.names if derivs is not None else ()):
            sup, field = _kind(name)
            if sup != support or field != "k_b":
                out.append((None, None))
                continue
            parts = []
            for step in (0.0, 1.0):
                q = np.array(p, dtype=float)
                q[i] += step
                beta = self.space.model.damping
                beta = beta.beta if beta.kind == "rayleigh" else 0.0
                system = SimpleNamespace(linear=self.space.linear_elements(q), nonlinear=())
                g = {s.name: s for s in supports_of(system, beta)}[support]
                parts.append((sum(np.asarray(x.stiffness(0.0)) for x in g.linear),
                              sum(np.asarray(x.damping(0.0)) for x in g.linear)))  # fmt: skip
            out.append((parts[1][0] - parts[0][0], parts[1][1] - parts[0][1]))
        return out

    def _force_function(self, sup: Support, H: int) -> ca.Function:
        """(Re U, Im U, Ω, τ, K, C, P) -> |F(τ)|², its first two τ-derivatives and its gradients
        in Re U, Im U, Ω, K, C, P: the transmitted-force module's casing force on symbols."""
        key = ("force", sup.name, H, tuple(e.name for e in sup.elements))
        if key not in self._fns:
            Ur, Ui = ca.SX.sym("Ur", H + 1, 2), ca.SX.sym("Ui", H + 1, 2)
            w, t = ca.SX.sym("w"), ca.SX.sym("t")
            K, C = ca.SX.sym("K", 2, 2), ca.SX.sym("C", 2, 2)
            sizes = [e.params.size for e in sup.elements]
            P = ca.SX.sym("P", sum(sizes))
            params = ca.vertsplit(P, list(np.cumsum([0, *sizes]))) if sizes else []
            h = ca.DM(np.arange(H + 1))
            c, s = ca.cos(h * t), ca.sin(h * t)
            u = (ca.mtimes(c.T, Ur) - ca.mtimes(s.T, Ui)).T  # Re Σ U_h e^{ihτ}
            ud = (w * (-ca.mtimes((h * s).T, Ur) - ca.mtimes((h * c).T, Ui))).T
            proxy = Support(sup.name, sup.placement, (LinearPart(K, C),), sup.elements)
            F = proxy.casing_force(u, ud, w, params if sizes else None)
            phi = ca.sumsqr(F)
            d1 = ca.jacobian(phi, t)
            self._fns[key] = ca.Function(
                "casing_force_orbit", [Ur, Ui, w, t, K, C, P],
                [phi, d1, ca.jacobian(d1, t), *(ca.jacobian(phi, ca.vec(a))
                                                for a in (Ur, Ui, w, K, C, P))],
            )  # fmt: skip
        return self._fns[key]

    def _measure_gradient(self, ps: PointSensitivity, element: str, derivs) -> Gradient:
        """max_τ m(u(τ), P) of the element's validity measure, refined by Newton on dm/dτ, with
        ∂/∂x (u(τ) = E(τ) X is the HB unknown itself) and ∂/∂P at the maximising τ*."""
        hb = ps.hb
        sl, p0, law = self._element_index[element]
        nc, k = hb.basis.n_coef, hb.k
        Xe = ps.x.reshape(nc, k)[:, sl]
        P = hb.params[p0 : p0 + len(law.param_names)]
        f = self._measure_function(element, hb.n_harmonics, law)
        tau = 2 * np.pi * np.arange(64) / 64
        u = basis_matrix(hb.n_harmonics, tau) @ Xe
        vals = np.asarray(law.measure.map(tau.size)(u.T, np.tile(P[:, None], (1, tau.size))))
        t = float(tau[int(np.argmax(vals))])
        for _ in range(20):
            m, m1, m2, _, _ = f(Xe.ravel(order="F"), t, P)
            m1, m2 = float(m1), float(m2)
            if m2 >= 0 or abs(m1) <= 1e-15 * max(abs(float(m)), 1e-300):
                break
            t -= m1 / m2
        m, _, _, dX, dP = (np.asarray(v) for v in f(Xe.ravel(order="F"), t, P))
        dx = np.zeros((nc, k))
        dx[:, sl] = dX.reshape(nc, -1, order="F")
        dp = np.zeros(len(derivs or ()))
        for i, d in enumerate(derivs or ()):
            if d.param is not None and p0 <= d.param < p0 + P.size:
                dp[i] = float(dP.ravel()[d.param - p0])
        return Gradient(float(m.ravel()[0]), t, dx.ravel(), 0.0, dp)

    def _measure_function(self, element: str, H: int, law) -> ca.Function:
        key = ("measure", element, H)
        if key not in self._fns:
            k = law.n_local
            X = ca.SX.sym("X", 2 * H + 1, k)
            t, P = ca.SX.sym("t"), ca.SX.sym("P", len(law.param_names))
            e = ca.horzcat(1, *[v for h in range(1, H + 1) for v in (ca.cos(h * t), ca.sin(h * t))])
            m = law.measure(ca.mtimes(e, X).T, P)
            m1 = ca.jacobian(m, t)
            self._fns[key] = ca.Function(
                "measure_orbit", [ca.vec(X), t, P],
                [m, m1, ca.jacobian(m1, t), ca.jacobian(m, ca.vec(X)), ca.jacobian(m, P)],
            )  # fmt: skip
        return self._fns[key]
