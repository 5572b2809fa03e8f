"""CasADi-symbolic assembly: M, K, G, C as functions of design parameters.

The mesh is fixed (built once from the baseline model). A designed point element — a support or a
mass whose position is a design variable — acts through the Hermite shape functions evaluated at
its symbolic position inside whichever element contains it, so the matrices are smooth (C¹) in the
position and the optimiser can move a support continuously across the mesh.

Design parameter names are dotted model paths:
``supports.<name>.position``, ``supports.<name>.k_b``, ``masses.<name>.position``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import casadi as ca
import numpy as np

from rotordesign.model import elements as el
from rotordesign.model.assembly import (
    Rotor,
    add_bearing,
    add_point_mass,
    assemble,
    point_vectors,
    shaft_matrices,
    structural_damping,
)
from rotordesign.model.config import RotorModel

DESIGNABLE = {("supports", "position"), ("supports", "k_b"), ("masses", "position")}


@dataclass(frozen=True)
class SymbolicRotor:
    """``matrices(p) -> (M, K, G, C)`` and ``placement(name, p)`` for the design vector p."""

    rotor: Rotor  # baseline (fixes the mesh)
    design: tuple[str, ...]
    p: ca.SX
    M: ca.SX
    K: ca.SX
    G: ca.SX
    C: ca.SX
    placements: dict[str, ca.SX]  # support name -> (n_dof, 2) symbolic placement

    @property
    def baseline(self) -> np.ndarray:
        return np.array([baseline_value(self.rotor.model, name) for name in self.design])

    def function(self) -> ca.Function:
        return ca.Function("rotor_matrices", [self.p], [self.M, self.K, self.G, self.C],
                           ["p"], ["M", "K", "G", "C"])  # fmt: skip


def parse(name: str) -> tuple[str, str, str]:
    parts = name.split(".")
    if len(parts) != 3 or (parts[0], parts[2]) not in DESIGNABLE:
        raise ValueError(
            f"design parameter {name!r} is not one of supports.<name>.position, "
            "supports.<name>.k_b, masses.<name>.position"
        )
    return parts[0], parts[1], parts[2]


def baseline_value(model: RotorModel, name: str) -> float:
    group, item, field = parse(name)
    obj = model.support(item) if group == "supports" else model.mass(item)
    return float(getattr(obj, field))


def symbolic_point_vectors(nodes: np.ndarray, x: ca.SX):
    """b_v, b_w, s_v, s_w at a symbolic position x: Σ over elements of [x in e]·N(ξ_e)."""
    n = 4 * len(nodes)
    out = [ca.SX.zeros(n) for _ in range(4)]
    last = len(nodes) - 2
    for e in range(len(nodes) - 1):
        xi_node, xj_node = nodes[e], nodes[e + 1]
        l = xj_node - xi_node
        inside = (x >= xi_node) * ((x < xj_node) if e < last else (x <= xj_node))
        N, dN = el.hermite((x - xi_node) / l, l)
        dv, dw = el.plane_dofs(e)
        for k in range(4):
            out[0][int(dv[k])] += inside * N[k]
            out[1][int(dw[k])] += inside * N[k]
            out[2][int(dv[k])] += inside * dN[k]
            out[3][int(dw[k])] += inside * dN[k]
    return tuple(out)


def _outer(a: ca.SX, b: ca.SX) -> ca.SX:
    return ca.mtimes(a, b.T)


def symbolic_rotor(model: RotorModel, design: Sequence[str], rotor: Rotor | None = None):
    """Build the symbolic matrices of ``model`` with ``design`` parameters free."""
    rotor = rotor or assemble(model)
    design = tuple(design)
    for name in design:
        parse(name)
    for item in model.supports + model.seals:
        if item.tabulated:  # the designed system would lose them (not in K, C)
            raise ValueError(
                f"{item.name}: coefficients tabulated over speed are not supported by the "
                "design (symbolic) assembly yet; use constant k_vv, ... for optimisation"
            )
    p = ca.SX.sym("p", len(design))
    sym = {name: p[i] for i, name in enumerate(design)}
    nodes = rotor.nodes

    def value(group: str, item: str, field: str, default: float):
        return sym.get(f"{group}.{item}.{field}", default)

    # fixed parts numerically, designed point elements symbolically
    M0, K0, G0 = shaft_matrices(nodes, rotor.element_sections, model.beam, model.sleeves)
    C0 = np.zeros_like(M0)
    M, K, G, C = ca.SX(0), ca.SX(0), ca.SX(0), ca.SX(0)
    for m in model.masses:
        x = value("masses", m.name, "position", m.position)
        if isinstance(x, float):
            add_point_mass(M0, G0, point_vectors(nodes, x), m.m, m.J_d, m.J_p)
        else:
            b_v, b_w, s_v, s_w = symbolic_point_vectors(nodes, x)
            M += m.m * (_outer(b_v, b_v) + _outer(b_w, b_w))
            M += m.J_d * (_outer(s_v, s_v) + _outer(s_w, s_w))
            G += m.J_p * (_outer(s_v, s_w) - _outer(s_w, s_v))
    placements = {}
    for s in model.seals:
        add_bearing(K0, C0, point_vectors(nodes, s.position), s)
    for s in model.supports:
        x = value("supports", s.name, "position", s.position)
        k = value("supports", s.name, "k_b", s.k_b)
        if isinstance(x, float) and isinstance(k, float):
            vecs = point_vectors(nodes, x)
            add_bearing(K0, C0, vecs, s)
            placements[s.name] = ca.SX(np.column_stack(vecs[:2]))
            continue
        if isinstance(x, float):
            b_v, b_w = (ca.SX(v) for v in point_vectors(nodes, x)[:2])
        else:
            b_v, b_w, _, _ = symbolic_point_vectors(nodes, x)
        B = ca.horzcat(b_v, b_w)
        if s.isotropic:
            K += k * (_outer(b_v, b_v) + _outer(b_w, b_w))
            C += s.c_b * (_outer(b_v, b_v) + _outer(b_w, b_w))
        elif isinstance(k, float):  # anisotropic, only its position designed
            k_, c_ = s.matrices()
            K += ca.mtimes([B, ca.DM(k_[0]), B.T])
            C += ca.mtimes([B, ca.DM(c_[0]), B.T])
        else:
            raise ValueError(
                f"supports.{s.name}.k_b: a design variable only of an isotropic support "
                "(this one gives k_vv, ...)"
            )
        placements[s.name] = B
    M = ca.SX(ca.sparsify(ca.DM(M0))) + M
    K = ca.SX(ca.sparsify(ca.DM(K0))) + K
    G = ca.SX(ca.sparsify(ca.DM(G0))) + G
    d = model.damping
    if d.kind == "rayleigh" and d.stiffness == "shaft":  # the shaft's K: no design variable in it
        K_shaft = shaft_matrices(nodes, rotor.element_sections, model.beam, model.sleeves)[1]
        C = C + d.alpha * M + d.beta * ca.SX(ca.sparsify(ca.DM(K_shaft)))
    elif d.kind == "rayleigh":
        C = C + d.alpha * M + d.beta * K
    elif d.kind == "modal":
        # modal damping needs an eigen-decomposition: kept at the baseline design (stated)
        C = C + ca.SX(structural_damping(model, rotor.M.toarray(), rotor.K.toarray()))
    C = ca.SX(ca.sparsify(ca.DM(C0))) + C
    return SymbolicRotor(rotor, design, p, M, K, G, C, placements)
