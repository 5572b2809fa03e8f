"""Numeric assembly: RotorModel -> Rotor (sparse M, K, G, C and the DOF map) -> SecondOrderSystem.

Point elements (masses, supports, unbalances, SFDs) act through the Hermite shape functions
evaluated at their exact axial position (:func:`point_vectors`), so a feature that was merged
onto a nearby node keeps its true position and the symbolic assembly
(:mod:`rotordesign.model.symbolic`) uses the very same formula.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.sparse as sp

from rotordesign.model import elements as el
from rotordesign.model.config import LinearCoefficients, RotorModel, ShaftSection, Sleeve
from rotordesign.model.mesh import build_nodes, nearest_node, section_boundaries
from rotordesign.speed_table import SpeedTable
from rotordesign.system import Excitation, LinearElement, NonlinearElement, SecondOrderSystem

DOF_NAMES = ("v", "w", "tz", "ty")


@dataclass(frozen=True)
class Rotor:
    """An assembled rotor: node positions, element sections and global matrices (SI)."""

    model: RotorModel
    nodes: np.ndarray
    element_sections: tuple[ShaftSection, ...]
    M: sp.csc_matrix
    K: sp.csc_matrix  # shaft + linear supports and seals (those constant over speed)
    G: sp.csc_matrix  # gyroscopic, multiplied by Ω in the equations
    C: sp.csc_matrix  # structural damping + support and seal dampers (constant ones)

    @property
    def n_dof(self) -> int:
        return 4 * len(self.nodes)

    @property
    def n_elements(self) -> int:
        return len(self.nodes) - 1

    def dof(self, node: int, name: str) -> int:
        return 4 * node + DOF_NAMES.index(name)

    def node_at(self, x: float) -> int:
        return nearest_node(self.nodes, x)

    def placement(self, x: float) -> np.ndarray:
        """(n_dof, 2): local (v, w) at axial position x = placementᵀ q."""
        b_v, b_w, _, _ = point_vectors(self.nodes, x)
        return np.column_stack([b_v, b_w])

    def support_placement(self, name: str) -> np.ndarray:
        return self.placement(self.model.support(name).position)

    def location(self, name: str) -> float:
        """Axial position of a named support, mass, unbalance or seal."""
        model = self.model
        for group in (model.supports, model.masses, model.unbalances, model.seals):
            for item in group:
                if item.name == name:
                    return item.position
        raise KeyError(f"no support, mass, unbalance or seal named {name!r}")

    def mass_node(self, name: str) -> int:
        return self.node_at(self.model.mass(name).position)

    @cached_property
    def dof_labels(self) -> tuple[str, ...]:
        return tuple(f"n{i}.{d}" for i in range(len(self.nodes)) for d in DOF_NAMES)

    @property
    def total_mass(self) -> float:
        shaft = sum(
            s.material.rho * np.pi * (s.outer_radius**2 - s.inner_radius**2) * s.length
            for s in self.model.sections + self.model.sleeves
        )
        return shaft + sum(m.m for m in self.model.masses)


def locate(nodes: np.ndarray, x: float) -> tuple[int, float, float]:
    """Element index, ξ ∈ [0, 1] and length of the element containing x (right one on a node)."""
    if x < nodes[0] - 1e-12 or x > nodes[-1] + 1e-12:
        raise ValueError(f"position {x} m lies outside the shaft [{nodes[0]}, {nodes[-1]}] m")
    e = int(np.clip(np.searchsorted(nodes, x, side="right") - 1, 0, len(nodes) - 2))
    l = nodes[e + 1] - nodes[e]
    return e, (x - nodes[e]) / l, l


def point_vectors(nodes: np.ndarray, x: float):
    """Global vectors b_v, b_w (displacement) and s_v, s_w (slope) of a point at x."""
    e, xi, l = locate(nodes, x)
    n, dn = el.hermite(xi, l)
    dv, dw = el.plane_dofs(e)
    out = [np.zeros(4 * len(nodes)) for _ in range(4)]
    out[0][dv], out[1][dw], out[2][dv], out[3][dw] = n, n, dn, dn
    return tuple(out)


def element_sections(model: RotorModel, nodes: np.ndarray) -> tuple[ShaftSection, ...]:
    bounds = section_boundaries(model)
    mids = 0.5 * (nodes[:-1] + nodes[1:])
    idx = np.clip(np.searchsorted(bounds, mids) - 1, 0, len(model.sections) - 1)
    return tuple(model.sections[i] for i in idx)


def section_properties(s: ShaftSection | Sleeve) -> tuple[float, float, float, float]:
    """E, ρ, A, I of a tube."""
    A = np.pi * (s.outer_radius**2 - s.inner_radius**2)
    I = np.pi / 4 * (s.outer_radius**4 - s.inner_radius**4)
    return s.material.E, s.material.rho, A, I


def element_matrices(s: ShaftSection | Sleeve, l: float, beam: str):
    """Per-plane stiffness, mass and slope matrix S (rotary inertia ρI·S, gyroscopic 2ρI·S) of
    one element of tube ``s`` and length ``l``: Euler–Bernoulli, or Timoshenko with
    Φ = 12 EI / (κ G A l²) and Cowper's κ (:mod:`rotordesign.model.elements`)."""
    E, rho, A, I = section_properties(s)
    if beam == "euler-bernoulli":
        ke, S = el.beam_stiffness(E, I, l), el.beam_slope_matrix(l)
        return ke, el.beam_translational_mass(rho, A, l) + rho * I * S, S
    kappa = el.cowper_shear_coefficient(s.material.poisson_ratio(), s.inner_radius / s.outer_radius)
    phi = 12 * E * I / (kappa * s.material.shear_modulus() * A * l**2)
    S = el.timoshenko_slope_matrix(l, phi)
    ke = el.timoshenko_stiffness(E, I, l, phi)
    return ke, el.timoshenko_translational_mass(rho, A, l, phi) + rho * I * S, S


def shaft_matrices(
    nodes: np.ndarray, sections, beam: str = "euler-bernoulli", sleeves: Sequence[Sleeve] = ()
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Dense shaft M, K, G (the mesh is small; sparse conversion happens once at the end), with
    each sleeve's tube added over the elements it covers."""
    n = 4 * len(nodes)
    M, K, G = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n))
    mids = 0.5 * (nodes[:-1] + nodes[1:])
    tubes = [(e, s) for e, s in enumerate(sections)]
    for sleeve in sleeves:
        inside = (mids > sleeve.start) & (mids < sleeve.start + sleeve.length)
        tubes += [(int(e), sleeve) for e in np.flatnonzero(inside)]
    for e, s in tubes:
        l = nodes[e + 1] - nodes[e]
        _, rho, _, I = section_properties(s)
        ke, me, S = element_matrices(s, l, beam)
        dv, dw = el.plane_dofs(e)
        for d in (dv, dw):
            K[np.ix_(d, d)] += ke
            M[np.ix_(d, d)] += me
        # gyroscopic coupling J_p = 2ρI per unit length: +J_p S at (v-plane, w-plane)
        G[np.ix_(dv, dw)] += 2 * rho * I * S
        G[np.ix_(dw, dv)] -= 2 * rho * I * S
    return M, K, G


def add_point_mass(M, G, vecs, m: float, J_d: float, J_p: float) -> None:
    b_v, b_w, s_v, s_w = vecs
    M += m * (np.outer(b_v, b_v) + np.outer(b_w, b_w)) + J_d * (
        np.outer(s_v, s_v) + np.outer(s_w, s_w)
    )
    G += J_p * (np.outer(s_v, s_w) - np.outer(s_w, s_v))


def add_point_spring(K, vecs, k: float) -> None:
    b_v, b_w, _, _ = vecs
    K += k * (np.outer(b_v, b_v) + np.outer(b_w, b_w))


def add_bearing(K, C, vecs, s: LinearCoefficients) -> None:
    """A support's or seal's stiffness and damping into K and C, unless they are tabulated over
    speed (those are :class:`LinearElement` s added per speed by the SecondOrderSystem)."""
    if s.isotropic:  # the shorthand k_b, c_b: as it always was (bit for bit)
        add_point_spring(K, vecs, s.k_b)
        add_point_spring(C, vecs, s.c_b)
    elif not s.tabulated:
        k, c = s.matrices()
        B = np.column_stack(vecs[:2])
        K += B @ k[0] @ B.T
        C += B @ c[0] @ B.T


def assemble(model: RotorModel) -> Rotor:
    """Assemble the linear rotor: shaft elements, point masses, supports, structural damping."""
    nodes = build_nodes(model)
    sections = element_sections(model, nodes)
    M, K, G = shaft_matrices(nodes, sections, model.beam, model.sleeves)
    K_shaft = K.copy()  # Rayleigh's K where damping.rayleigh.stiffness is "shaft" (ROSS's)
    C = np.zeros_like(M)
    for m in model.masses:
        add_point_mass(M, G, point_vectors(nodes, m.position), m.m, m.J_d, m.J_p)
    for s in model.supports + model.seals:
        add_bearing(K, C, point_vectors(nodes, s.position), s)
    C += structural_damping(model, M, K_shaft if model.damping.stiffness == "shaft" else K)
    csc = sp.csc_matrix
    return Rotor(model, nodes, sections, csc(M), csc(K), csc(G), csc(C))


def structural_damping(model: RotorModel, M: np.ndarray, K: np.ndarray) -> np.ndarray:
    """Rayleigh αM + βK (K as given: with or without the bearings, ``damping.stiffness``), or
    modal ζ on the non-rotating modes: C = M Φ diag(2ζω) Φᵀ M."""
    d = model.damping
    if d.kind == "rayleigh":
        return d.alpha * M + d.beta * K
    if d.kind == "modal":
        from scipy.linalg import eigh

        w2, phi = eigh(K, M)  # mass-normalised: Φᵀ M Φ = I
        omega = np.sqrt(np.clip(w2, 0.0, None))
        return M @ phi @ np.diag(2 * d.zeta * omega) @ phi.T @ M
    return np.zeros_like(M)


def unbalance_excitation(rotor: Rotor) -> Excitation:
    from rotordesign.forces.unbalance import unbalance_vectors

    f_cos, f_sin = np.zeros(rotor.n_dof), np.zeros(rotor.n_dof)
    for u in rotor.model.unbalances:
        fc, fs = unbalance_vectors(rotor.n_dof, rotor.placement(u.position), u.me, u.phase)
        f_cos += fc
        f_sin += fs
    return Excitation(f_cos, f_sin, power=2)


def nonlinear_elements(
    rotor: Rotor, offsets: dict[str, tuple[float, float]] | None = None
) -> tuple[NonlinearElement, ...]:
    """The SFD and cubic-spring elements of every support that has them; ``offsets``: each
    SFD's housing centre [m] (support name → (v0, w0), see :mod:`.loads`; default on the axis)."""
    from rotordesign.forces import cubic_support_law, sfd_law_for

    out = []
    for s in rotor.model.supports:
        b = rotor.placement(s.position)
        if s.sfd is not None:
            o = (offsets or {}).get(s.name, (0.0, 0.0))
            law, p = sfd_law_for(s.sfd.mu, s.sfd.R, s.sfd.L, s.sfd.C, s.sfd.film, o,
                                 s.sfd.seal_factor)  # fmt: skip
            out.append(NonlinearElement(f"{s.name}.sfd", law, p, b, s.name))
        if s.k_bnl:
            law = cubic_support_law()
            out.append(NonlinearElement(f"{s.name}.cubic", law, [s.k_bnl], b, s.name))
    return tuple(out)


def linear_elements(rotor: Rotor) -> tuple[LinearElement, ...]:
    """The linear spring/damper of every support and seal; the constant ones are already in
    ``rotor.K`` and ``rotor.C``, the tabulated ones are not (they change with the speed)."""
    out = []
    for s in rotor.model.supports + rotor.model.seals:
        k, c = s.matrices()
        if s.tabulated:
            k, c = (SpeedTable(s.speeds, t, s.interpolation) for t in (k, c))
        else:
            k, c = k[0], c[0]
        out.append(LinearElement(f"{s.name}.linear", s.name, rotor.placement(s.position), k, c))
    return tuple(out)


def rotor_system(
    model: RotorModel, rotor: Rotor | None = None, nonlinear: bool = True
) -> SecondOrderSystem:
    """The rotor as the SecondOrderSystem all solvers take (unbalance load, nonlinear supports)."""
    rotor = rotor or assemble(model)
    system = SecondOrderSystem(
        M=rotor.M,
        C=rotor.C,
        G=rotor.G,
        K=rotor.K,
        excitation=unbalance_excitation(rotor),
        nonlinear=nonlinear_elements(rotor) if nonlinear else (),
        dof_labels=rotor.dof_labels,
        linear=linear_elements(rotor),
    )
    return _with_static_load(rotor, system, nonlinear)


def _with_static_load(rotor: Rotor, system: SecondOrderSystem, nonlinear: bool):
    """``system`` with gravity and the static loads, and each SFD's housing where the model
    says the journal rests (:mod:`rotordesign.model.loads`); unchanged for a weightless rotor
    whose dampers are on the axis."""
    from dataclasses import replace

    from rotordesign.model import loads
    from rotordesign.statics import static_equilibrium

    f_static = loads.static_load(rotor)
    on_axis = all(s.sfd is None or s.sfd.rest == "axis" for s in rotor.model.supports)
    if f_static is None and on_axis:
        return system
    system = replace(system, excitation=replace(system.excitation, f_static=f_static))
    if not nonlinear:
        return system
    # the films carry no static load, so their housings do not change the static deflection
    q0 = static_equilibrium(system, check=False) if loads.needs_statics(rotor.model) else None
    return replace(system, nonlinear=nonlinear_elements(rotor, loads.housing_offsets(rotor, q0)))
