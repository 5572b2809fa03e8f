"""The two-plane split of an isotropic rotor (rotordesign.hb.planes) in the banded receptances.

References: the dense numpy solves of tests/test_receptance_fast.py (``reference``: refined
``np.linalg.solve`` of D_h = K − (hΩ)² M + i hΩ (C + Ω G), closed-form Ω-derivatives, and a
fourth-order central difference), and ``solve_refined`` for plain solves D_h x = b, D_hᵀ x = b.
"""

import dataclasses

import numpy as np
import pytest
import scipy.sparse as sp
from test_receptance_fast import (  # noqa: F401  (paper: a pytest fixture)
    assert_matches_reference,
    dense,
    paper,
    relative,
    solve_refined,
)

from rotordesign.hb.fast_operators import PlaneOperators
from rotordesign.hb.planes import plane_split, split_entries
from rotordesign.hb.receptance import LinearStructure, SplitBandedLU
from rotordesign.units import RPM

SPEEDS_RPM = (1000.0, 2000.0, 3100.0, 6000.0)


def check_solves(system, lin, h, w, rtol=5e-10):
    """D_h⁻¹ R and D_h⁻ᵀ R (several columns and one vector) from ``solver_h`` against
    ``solve_refined`` of the dense D_h, D_hᵀ."""
    K, M, C, G = dense(system)
    D = K - (h * w) ** 2 * M + 1j * h * w * (C + w * G)
    R = np.random.default_rng(h).standard_normal((system.n_dof, 3)) + 0.5j
    fac = lin.solver_h(h, w) if h else lin._static
    assert relative(fac.solve(R.copy(order="F")), solve_refined(D, R)) < rtol
    assert relative(fac.solve(R.copy(order="F"), trans=1), solve_refined(D.T, R)) < rtol
    assert relative(fac(R[:, 0].copy()), solve_refined(D, R[:, :1])[:, 0]) < rtol


def flipped_rotations(system):
    """The paper rotor with the sign of every ``ty`` DOF flipped (T K T etc., T = diag(±1)): the
    same rotor in another convention, whose split needs S = −1 on the rotations."""
    t = np.array([-1.0 if label.endswith(".ty") else 1.0 for label in system.dof_labels])
    T = sp.diags(t)
    mats = {m: sp.csc_matrix(T @ getattr(system, m) @ T) for m in "KMCG"}
    exc = system.excitation
    exc = dataclasses.replace(exc, f_cos=t * exc.f_cos, f_sin=t * exc.f_sin)
    return dataclasses.replace(system, **mats, excitation=exc)


@pytest.mark.parametrize("h", [1, 2, 3])
def test_paper_rotor_is_split_and_equals_dense_solve(paper, h):  # noqa: F811
    """Paper rotor (SFD at support 1): the split is found (88 + 88 DOFs, half-bandwidth 3), and
    H_h, U_h, their Ω-derivatives equal the dense reference to 5e-10 (closed form) and 1e-6
    (central difference), as the unsplit banded path does in test_receptance_fast.py; solves
    with D_h and D_hᵀ (and the static K, h = 0) equal refined dense solves to 5e-10."""
    system, B = paper
    lin = LinearStructure(system)
    assert lin.split is not None and lin.band == 7 and lin.half_band == 3
    assert lin.split.p1.size == lin.split.p2.size == system.n_dof // 2
    assert isinstance(lin._static, SplitBandedLU)
    check_solves(system, lin, 0, 0.0)
    for rpm in SPEEDS_RPM:
        w = rpm / RPM
        assert_matches_reference(system, lin, h, w, B, rtol=5e-10)
        assert isinstance(lin.solver_h(h, w), SplitBandedLU)
        check_solves(system, lin, h, w)


def test_sign_convention_is_found(paper):  # noqa: F811
    """With every ``ty`` flipped the split needs S = +1 on translations, −1 on rotations (the
    paper rotor itself: S = +1); receptances still equal the dense reference to 5e-10."""
    system, B = paper
    assert np.all(LinearStructure(system).split.sign == 1.0)
    flipped = flipped_rotations(system)
    lin = LinearStructure(flipped)
    assert lin.split is not None
    names = [flipped.dof_labels[i].rpartition(".")[2] for i in lin.split.p1]
    assert np.all(lin.split.sign == np.where(np.array(names) == "v", 1.0, -1.0))
    for rpm in (2000.0, 6000.0):
        assert_matches_reference(flipped, lin, 1, rpm / RPM, B, rtol=5e-10)
        check_solves(flipped, lin, 2, rpm / RPM)


def test_anisotropic_support_is_not_split(paper):  # noqa: F811
    """One extra stiffness (1e6 N/m) on a single "w" DOF breaks K2 = S K1 S: no split, and the
    unsplit banded path still equals the dense reference (5e-10 / 1e-6) for h = 1, 2."""
    system, B = paper
    i = system.dof_labels.index("n3.w")
    K = sp.lil_matrix(system.K)
    K[i, i] += 1e6
    aniso = dataclasses.replace(system, K=sp.csc_matrix(K))
    assert plane_split(aniso.K, aniso.M, aniso.C, aniso.G, aniso.dof_labels) is None
    lin = LinearStructure(aniso)
    assert lin.split is None and lin.band == 7
    for h in (1, 2):
        for rpm in (2000.0, 4000.0):
            assert_matches_reference(aniso, lin, h, rpm / RPM, B, rtol=5e-10)
            check_solves(aniso, lin, h, rpm / RPM)


def test_other_broken_conditions_are_not_split(paper):  # noqa: F811
    """No split when a cross-plane damping term couples v and w at one node, or when G has an
    in-plane entry (the reference is the conditions of rotordesign.hb.planes, checked directly)."""
    system, _ = paper
    labels = system.dof_labels
    v, w = labels.index("n5.v"), labels.index("n5.w")
    assert plane_split(system.K, system.M, system.C, system.G, labels) is not None
    C = sp.lil_matrix(system.C)
    C[v, w] = C[w, v] = 10.0
    assert plane_split(system.K, system.M, C, system.G, labels) is None
    G = sp.lil_matrix(system.G)
    tz = labels.index("n5.tz")
    G[v, tz], G[tz, v] = 1e-3, -1e-3
    assert plane_split(system.K, system.M, system.C, G, labels) is None


@pytest.mark.parametrize("labels", [(), None])
def test_system_without_labels_is_not_split(paper, labels):  # noqa: F811
    """The paper rotor's matrices without dof_labels (empty or None): no split, and the banded
    path equals the dense reference (5e-10 / 1e-6) at h = 1."""
    system, B = paper
    bare = dataclasses.replace(system, dof_labels=labels)
    lin = LinearStructure(bare)
    assert lin.split is None and lin.band == 7
    assert_matches_reference(bare, lin, 1, 3100.0 / RPM, B, rtol=5e-10)


def test_recover_recording_and_design_derivative_match_unsplit(paper):  # noqa: F811
    """recover (a 1-D solve), recorded transfers (kept in the plane basis) and design_derivative
    through the split equal the same calls on the unsplit banded path (the paper rotor without
    labels, itself checked against dense solves above) to 1e-9."""
    system, B = paper
    lin, ref = LinearStructure(system), LinearStructure(dataclasses.replace(system, dof_labels=()))
    assert lin.split is not None and ref.split is None
    rng = np.random.default_rng(1)
    P = rng.standard_normal((system.n_dof, 3))
    fnl = rng.standard_normal(B.shape[1]) + 1j * rng.standard_normal(B.shape[1])
    dK = sp.random(system.n_dof, system.n_dof, density=0.02, random_state=2) * 1e6
    w = 2500.0 / RPM
    for h in (1, 2):
        expected = ref.recover(h, w, B, fnl, P)
        assert relative(lin.recover(h, w, B, fnl, P), expected) < 1e-9
        lin.record_outputs(P)
        lin.harmonic(h, w, B, True)
        assert relative(lin.recover(h, w, B, fnl, lin._outputs), expected) < 1e-9
        lin.record_outputs(None)
        got = lin.design_derivative(h, w, B, dK, None, None, None, None)
        want = ref.design_derivative(h, w, B, dK, None, None, None, None)
        for a, b in zip(got, want, strict=True):
            assert relative(a, b) < 1e-9


def test_entry_order_does_not_matter(paper):  # noqa: F811
    """split_entries on the paper rotor's COO entries in a random order (so the blocks' entries
    are matched by key, not position) finds the same split as plane_split on the matrices."""
    system, _ = paper
    expected = plane_split(system.K, system.M, system.C, system.G, system.dof_labels)
    rng = np.random.default_rng(3)
    entries = []
    for X in (system.K, system.M, system.C, system.G):
        X = sp.coo_matrix(X)
        order = rng.permutation(X.nnz)
        entries.append((X.row[order], X.col[order], X.data[order]))
    got = split_entries(entries, system.dof_labels, system.n_dof)
    assert got is not None
    for name in ("p1", "p2", "sign"):
        np.testing.assert_array_equal(getattr(got, name), getattr(expected, name))


def test_real_band_combination_equals_complex(paper, monkeypatch):  # noqa: F811
    """Large halves (``SPLIT_REAL``) combine the bands of D_h in real arithmetic: forced on the
    paper rotor, the LU factors equal the complex combination's to 1e-15 with the same
    pivots, and H_h, U_h, their Ω-derivatives equal the dense reference to 5e-10 / 1e-6."""
    from rotordesign.hb import receptance

    system, B = paper
    lin = LinearStructure(system)
    w = 2700.0 / RPM
    complex_lu = lin._split_lu(1, w).lu
    monkeypatch.setattr(receptance, "SPLIT_REAL", 0)
    real_lu = lin._split_lu(1, w).lu
    np.testing.assert_array_equal(real_lu.piv, complex_lu.piv)
    assert relative(real_lu.lu, complex_lu.lu) < 1e-15
    assert_matches_reference(system, LinearStructure(system), 1, w, B, rtol=5e-10)


def test_unsymmetric_halves_take_the_general_plane_path(paper):  # noqa: F811
    """A damper coupling n3.v → n4.v one way only (and its mirror n3.w → n4.w, so the planes
    stay alike and the split is found) makes C1 unsymmetric: ``half_symmetric`` (read off the
    band storage) is False, so the fast plane operators, which need symmetric halves, are not
    used, and the receptances equal the dense reference to 5e-10 / 1e-6, h = 1, 2."""
    system, B = paper
    labels = system.dof_labels
    C = sp.lil_matrix(system.C)
    for a, b in (("n3.v", "n4.v"), ("n3.w", "n4.w")):
        C[labels.index(a), labels.index(b)] += 150.0
    skew = dataclasses.replace(system, C=sp.csc_matrix(C))
    lin = LinearStructure(skew)
    assert lin.split is not None and not lin.half_symmetric
    assert not PlaneOperators.serves(lin, 1, B.shape[1])
    assert LinearStructure(system).half_symmetric
    for h in (1, 2):
        assert_matches_reference(skew, lin, h, 3100.0 / RPM, B, rtol=5e-10)
