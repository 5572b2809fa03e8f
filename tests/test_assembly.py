"""Assembly (numeric and CasADi-symbolic) against independent references (issue 2, item 3)."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from rotordesign.model import elements as el
from rotordesign.model.assembly import assemble, point_vectors
from rotordesign.model.config import (
    Damping,
    Material,
    MeshControl,
    PointMass,
    RotorModel,
    ShaftSection,
    Support,
)
from rotordesign.model.symbolic import symbolic_rotor

STEEL = Material(2.1e11, 7850.0)
ALU = Material(7.0e10, 2700.0)


def rotor_model(**changes) -> RotorModel:
    """Two sections (one hollow, another material); features off the mesh grid so that
    supports and masses sit *inside* elements (merged within the 3 mm tolerance)."""
    base = dict(
        name="t",
        sections=(
            ShaftSection(0.5, 0.02, material=STEEL),
            ShaftSection(0.3, 0.025, inner_radius=0.01, material=ALU),
        ),
        supports=(
            Support("s1", 0.3040, 1e6, c_b=30.0),  # merged: 1.9 mm right of m1's node
            Support("s2", 0.5015, 4e7),  # merged: 1.5 mm right of the section change
        ),
        masses=(
            PointMass("m1", 0.3021, 4.0, 0.02, 0.035),
            PointMass("m2", 0.8, 2.0, 0.004, 0.007),  # exactly on the last node
        ),
        damping=Damping("rayleigh", alpha=2.0, beta=3e-5),
        mesh=MeshControl(max_element_length=0.1, merge_tolerance=3e-3),
    )
    base.update(changes)
    return RotorModel(**base)


def dense(A) -> np.ndarray:
    return np.asarray(A.toarray() if hasattr(A, "toarray") else A)


def test_features_within_tolerance_sit_inside_elements():
    """Reference: the mesh rule itself — a check that the other tests probe interior points."""
    rotor = assemble(rotor_model())
    assert np.min(np.abs(rotor.nodes - 0.3040)) > 1e-3
    assert np.min(np.abs(rotor.nodes - 0.5015)) > 1e-3
    assert np.min(np.abs(rotor.nodes - 0.8)) == 0.0


def test_mass_matrix_reproduces_rigid_body_inertia():
    """Reference: hand-computed total mass and moment of inertia about x = 0 of the rigid
    rotor (shaft tubes ρA·l, ∫ρA x² + ρI dx; point masses m, m x² + J_d)."""
    model = rotor_model()
    rotor = assemble(model)
    n = len(rotor.nodes)
    translate = np.zeros(rotor.n_dof)
    translate[0::4] = 1.0  # v = 1 everywhere
    tilt = np.zeros(rotor.n_dof)
    tilt[0::4], tilt[2::4] = rotor.nodes, 1.0  # v = x, θz = 1
    M = dense(rotor.M)
    mass, inertia, x0 = 0.0, 0.0, 0.0
    for s in model.sections:
        A = np.pi * (s.outer_radius**2 - s.inner_radius**2)
        I = np.pi / 4 * (s.outer_radius**4 - s.inner_radius**4)
        x1 = x0 + s.length
        mass += s.material.rho * A * s.length
        inertia += s.material.rho * (A * (x1**3 - x0**3) / 3 + I * s.length)
        x0 = x1
    for m in model.masses:
        mass += m.m
        inertia += m.m * m.position**2 + m.J_d
    assert translate @ M @ translate == pytest.approx(mass, rel=1e-12)
    assert tilt @ M @ tilt == pytest.approx(inertia, rel=1e-12)
    assert rotor.total_mass == pytest.approx(mass, rel=1e-12)
    assert n == rotor.n_dof // 4


def test_matrix_structure_and_rayleigh_damping():
    """Reference: the SPEC §1 structure — M, K symmetric, G skew, K·(rigid translation) = the
    support forces only, C = αM + βK + support dampers."""
    model = rotor_model()
    rotor = assemble(model)
    M, K, G, C = (dense(A) for A in (rotor.M, rotor.K, rotor.G, rotor.C))
    np.testing.assert_allclose(M, M.T, atol=1e-12 * abs(M).max())
    np.testing.assert_allclose(K, K.T, atol=1e-12 * abs(K).max())
    np.testing.assert_allclose(G, -G.T, atol=1e-14 * abs(G).max())
    translate = np.zeros(rotor.n_dof)
    translate[0::4] = 1.0
    support_force = sum(s.k_b * point_vectors(rotor.nodes, s.position)[0] for s in model.supports)
    np.testing.assert_allclose(K @ translate, support_force, atol=1e-9 * abs(K).max())
    b = point_vectors(rotor.nodes, 0.3040)
    dampers = 30.0 * (np.outer(b[0], b[0]) + np.outer(b[1], b[1]))
    np.testing.assert_allclose(C, 2.0 * M + 3e-5 * K + dampers, atol=1e-12 * abs(C).max())


DESIGN = (
    "supports.s1.position",
    "supports.s1.k_b",
    "supports.s2.position",
    "masses.m1.position",
)


def test_symbolic_assembly_equals_numeric_assembly():
    """Reference: the numeric sparse assembly (separate code path) at the baseline design,
    with every designed feature inside an element; agreement to 1e-12 relative."""
    model = rotor_model()
    sym = symbolic_rotor(model, DESIGN)
    numeric = assemble(model)
    out = sym.function()(sym.baseline)
    for name, got in zip(("M", "K", "G", "C"), out, strict=True):
        want = dense(getattr(numeric, name))
        err = np.abs(np.asarray(ca.DM(got)) - want).max() / np.abs(want).max()
        assert err < 1e-12, (name, err)


@pytest.mark.parametrize("name", ["supports.s1.position", "supports.s2.position"])
def test_stiffness_derivative_wrt_support_position_matches_finite_difference(name):
    """Reference: central difference of the *numeric* assembly with the support moved by ±h
    (the mesh stays fixed: the move is within the merge tolerance), and the analytic
    dK/dx = k (s bᵀ + b sᵀ) per plane, s = N'(x) the slope row."""
    model = rotor_model()
    sym = symbolic_rotor(model, DESIGN)
    i = DESIGN.index(name)
    p = ca.SX.sym("p", len(DESIGN))
    K = ca.substitute(sym.K, sym.p, p)
    dK = ca.Function("dK", [p], [ca.jacobian(ca.vec(K), p[i])])
    n = sym.rotor.n_dof
    ad = np.asarray(dK(sym.baseline)).reshape(n, n, order="F")

    support = name.split(".")[1]
    s = model.support(support)
    h = 1e-6

    def K_at(x):
        moved = tuple(
            Support(t.name, x, t.k_b, c_b=t.c_b) if t.name == support else t for t in model.supports
        )
        r = assemble(rotor_model(supports=moved))
        assert len(r.nodes) == len(sym.rotor.nodes)
        return dense(r.K)

    fd = (K_at(s.position + h) - K_at(s.position - h)) / (2 * h)
    scale = np.abs(ad).max()
    assert np.abs(ad - fd).max() < 1e-6 * scale
    b_v, b_w, s_v, s_w = point_vectors(sym.rotor.nodes, s.position)
    exact = s.k_b * sum(np.outer(a, b) + np.outer(b, a) for a, b in ((s_v, b_v), (s_w, b_w)))
    assert np.abs(ad - exact).max() < 1e-12 * scale


def test_point_mass_on_a_node_equals_the_nodal_element():
    """Reference: SPEC §1 nodal disk: diag(m, m, J_d, J_d) at the node's [v, w, θz, θy] and
    ±J_p coupling θz–θy in G — for the numeric assembly and the symbolic one evaluated with the
    mass position exactly on an interior node (and on the last node)."""
    m, J_d, J_p = 3.0, 0.02, 0.05
    bare = rotor_model(masses=())
    base = assemble(bare)
    for node in (3, len(base.nodes) - 1):
        x = float(base.nodes[node])
        d = 4 * node
        M_nodal, G_nodal = np.zeros((base.n_dof,) * 2), np.zeros((base.n_dof,) * 2)
        M_nodal[d : d + 4, d : d + 4] = np.diag([m, m, J_d, J_d])
        G_nodal[d + 2, d + 3], G_nodal[d + 3, d + 2] = J_p, -J_p
        model = rotor_model(masses=(PointMass("pm", x, m, J_d, J_p),))
        with_mass = assemble(model)
        np.testing.assert_allclose(dense(with_mass.M) - dense(base.M), M_nodal, atol=1e-13)
        np.testing.assert_allclose(dense(with_mass.G) - dense(base.G), G_nodal, atol=1e-15)
        # symbolic: mass designed, evaluated exactly at the node
        model_off = rotor_model(masses=(PointMass("pm", x - 0.01, m, J_d, J_p),))
        sym = symbolic_rotor(model_off, ["masses.pm.position"], rotor=base)
        M_s, _, G_s, _ = (np.asarray(ca.DM(A)) for A in sym.function()(x))
        np.testing.assert_allclose(M_s - dense(base.M), M_nodal, atol=1e-13)
        np.testing.assert_allclose(G_s - dense(base.G), G_nodal, atol=1e-15)


def test_hermite_shape_functions_interpolate_cubics_exactly():
    """Reference: Hermite cubics reproduce any cubic v(x) from its end values and slopes."""
    coeffs = np.array([0.3, -1.2, 0.7, 2.5])
    l, x0 = 0.37, 0.1

    def v(x):
        return np.polyval(coeffs, x)

    def dv(x):
        return np.polyval(np.polyder(coeffs), x)

    dofs = np.array([v(x0), dv(x0), v(x0 + l), dv(x0 + l)])
    for xi in (0.0, 0.21, 0.5, 0.93, 1.0):
        n, dn = el.hermite(xi, l)
        assert np.dot(n, dofs) == pytest.approx(v(x0 + xi * l), rel=1e-13)
        assert np.dot(dn, dofs) == pytest.approx(dv(x0 + xi * l), rel=1e-12)
