"""Linear elements to ground (supports, bearings, seals) and speed tables (issue 12, BRIEF C.1)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import scipy.sparse as sp

from rotordesign.model.assembly import assemble, rotor_system
from rotordesign.model.config import SFD, Material, MeshControl, RotorModel, ShaftSection, Support
from rotordesign.speed_table import SpeedTable
from rotordesign.system import LinearElement


def model(**changes) -> RotorModel:
    base = dict(
        name="t",
        sections=(ShaftSection(0.8, 0.02, material=Material(2.1e11, 7850.0)),),
        supports=(
            Support("s1", 0.1037, 1e6, c_b=30.0, sfd=SFD(0.03, 0.025, 0.005, 6e-5)),
            Support("s2", 0.7, 4e7, k_bnl=1e9),
        ),
        mesh=MeshControl(max_element_length=0.1),
    )
    base.update(changes)
    return RotorModel(**base)


def test_pchip_table_passes_through_its_values_and_extrapolates_from_the_end_slopes():
    """Reference: the interpolation rule ROSS states (PCHIP inside, linear from the end slope
    outside): the knots are reproduced, a monotone table does not overshoot, the extrapolation
    is the straight line with the end derivative, and the derivative is the finite difference."""
    speeds = np.array([100.0, 200.0, 400.0, 800.0])
    values = np.array([1e6, 1.5e6, 1.6e6, 3e6])
    table = SpeedTable(speeds, values)
    for s, v in zip(speeds, values, strict=True):
        assert table(s) == pytest.approx(v, rel=1e-14)
    fine = np.linspace(100.0, 800.0, 701)
    inside = np.array([table(s) for s in fine])
    assert np.all(np.diff(inside) >= -1e-9)  # monotone data, monotone interpolant
    slope_hi = table.derivative(800.0)
    assert table(900.0) == pytest.approx(3e6 + 100.0 * slope_hi, rel=1e-12)
    assert table(50.0) == pytest.approx(1e6 - 50.0 * table.derivative(100.0), rel=1e-12)
    for s in (150.0, 333.0, 799.0, 1000.0, 10.0):
        fd = (table(s + 1e-3) - table(s - 1e-3)) / 2e-3
        assert table.derivative(s) == pytest.approx(fd, rel=1e-6)


def test_linear_and_constant_tables():
    """Reference: the straight line through two points, and a one-entry table is constant."""
    two = SpeedTable([0.0, 10.0], [[1.0, 2.0], [3.0, 6.0]])
    np.testing.assert_allclose(two(5.0), [2.0, 4.0])
    np.testing.assert_allclose(two(20.0), [5.0, 10.0])
    np.testing.assert_allclose(two.derivative(3.0), [0.2, 0.4])
    lin = SpeedTable([0.0, 1.0, 3.0], [0.0, 1.0, 5.0], interpolation="linear")
    assert lin(2.0) == pytest.approx(3.0) and lin(4.0) == pytest.approx(7.0)
    const = SpeedTable.const(np.eye(2))
    assert const.constant and np.array_equal(const(123.0), np.eye(2))
    with pytest.raises(ValueError, match="strictly increasing"):
        SpeedTable([1.0, 1.0], [1.0, 2.0])


@pytest.mark.parametrize("interpolation", ["pchip", "linear"])
def test_a_table_of_equal_rows_is_constant(interpolation):
    """Reference: the row itself, bit for bit, at every speed in and outside the table, and a
    zero Ω-derivative; one row differing makes it speed-dependent (one test, rows_equal, for
    the SpeedTable and the model's ``tabulated``)."""
    row = np.array([[5.5e7, 1e6], [-1e6, 1e8]])
    for n in (1, 2, 3, 5):
        table = SpeedTable(np.linspace(100.0, 900.0, n), np.repeat(row[None], n, 0), interpolation)
        assert table.constant
        for speed in (0.0, 100.0, 333.3, 900.0, 2000.0):
            assert np.array_equal(table(speed), row)
            assert np.array_equal(table.derivative(speed), np.zeros((2, 2)))
    values = np.repeat(row[None], 3, 0)
    values[2, 0, 1] *= 1 + 1e-15
    assert not SpeedTable([0.0, 1.0, 2.0], values, interpolation).constant


def test_rotor_system_support_elements_are_the_supports_stiffness_and_damping():
    """Reference: an independent assembly of the same rotor with every k_b, c_b set to zero —
    K − Σ B k Bᵀ and C − Σ B c Bᵀ must equal its matrices."""
    m = model()
    system = rotor_system(m)
    bare = assemble(
        dataclasses.replace(
            m, supports=tuple(dataclasses.replace(s, k_b=0.0, c_b=0.0) for s in m.supports)
        )
    )
    assert [(e.name, e.support) for e in system.linear] == [
        ("s1.linear", "s1"),
        ("s2.linear", "s2"),
    ]
    assert [(e.name, e.support) for e in system.nonlinear] == [("s1.sfd", "s1"), ("s2.cubic", "s2")]
    K_el = sum(e.to_global(e.stiffness(0.0), system.K) for e in system.linear)
    C_el = sum(e.to_global(e.damping(0.0), system.C) for e in system.linear)
    np.testing.assert_allclose((system.K - K_el).toarray(), bare.K.toarray(), atol=1e-6)
    np.testing.assert_allclose((system.C - C_el).toarray(), bare.C.toarray(), atol=1e-12)
    # constant elements are in K, C already: stiffness/damping add nothing
    assert system.speed_dependent == ()
    assert system.stiffness(300.0) is system.K
    D = system.damping(300.0) - (system.C + 300.0 * system.G)
    assert abs(D).max() == 0.0


def test_speed_dependent_element_is_added_at_each_speed():
    """Reference: the same system with the tabulated coefficients written in as constants at
    that speed (interpolated by hand: the table is linear between its two points)."""
    system = rotor_system(model())
    B = system.linear[0].placement
    k = SpeedTable([100.0, 300.0], [[[1e6, 2e5], [-2e5, 3e6]], [[2e6, 4e5], [-4e5, 5e6]]])
    c = SpeedTable([100.0, 300.0], [[[100.0, 0.0], [0.0, 200.0]], [[300.0, 10.0], [5.0, 400.0]]])
    bearing = LinearElement("b", "s1", B, k, c)
    assert not bearing.constant
    with_table = dataclasses.replace(system, linear=(*system.linear, bearing))
    k200 = np.array([[1.5e6, 3e5], [-3e5, 4e6]])
    c200 = np.array([[200.0, 5.0], [2.5, 300.0]])
    K_ref = system.K.toarray() + B @ k200 @ B.T
    C_ref = system.C.toarray() + 200.0 * system.G.toarray() + B @ c200 @ B.T
    np.testing.assert_allclose(sp.csc_matrix(with_table.stiffness(200.0)).toarray(), K_ref)
    np.testing.assert_allclose(sp.csc_matrix(with_table.damping(200.0)).toarray(), C_ref)
    # dense matrices stay dense
    dense = dataclasses.replace(with_table, K=system.K.toarray(), C=system.C.toarray(),
                                G=system.G.toarray())  # fmt: skip
    np.testing.assert_allclose(dense.stiffness(200.0), K_ref)


def test_linear_element_checks_its_shapes():
    B = np.zeros((8, 2))
    with pytest.raises(ValueError, match="must be 2×2"):
        LinearElement("b", "s", B, np.eye(3), np.eye(2))
    with pytest.raises(ValueError, match="placement"):
        LinearElement("b", "s", np.zeros((8, 3)), np.eye(2), np.eye(2))
