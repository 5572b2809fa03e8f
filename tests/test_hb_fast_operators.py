"""The HB receptance's per-call fast paths (issue 15) against the per-harmonic complex solves.

Reference in every test: the same HarmonicBalance with its fast path switched off, i.e.
LinearStructure.harmonic / harmonics (one complex LU of D_h per harmonic: numpy's dense solve,
or the plane-split banded LU with full right-hand sides) assembled into the real operators by
``_real_blocks``, and its recorded transfers Pᵀ D_h⁻¹ [B F_h] for the response.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from rotordesign.hb.residual import HarmonicBalance
from rotordesign.model.assembly import assemble, rotor_system
from rotordesign.model.yaml_io import load_model
from rotordesign.system import Excitation, ForceLaw, NonlinearElement, SecondOrderSystem

RPM = 30 / np.pi
SFD = {"mu": 0.02976, "R": 0.025, "L": 0.005, "C": 5.45e-5}


def _reference(hb: HarmonicBalance) -> HarmonicBalance:
    ref = HarmonicBalance(hb.system, hb.n_harmonics, hb.basis.n_time)
    ref._real_path = ref._plane_path = False
    return ref


def _close(a, b, rtol=1e-12):
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape
    assert np.max(np.abs(a - b), initial=0.0) <= rtol * max(np.max(np.abs(b), initial=0.0), 1e-300)


def _compare(hb, ref, speeds, scale, P):
    rng = np.random.default_rng(3)
    hb.record_outputs(P)
    ref.record_outputs(P)
    X = rng.normal(size=(len(speeds), hb.n_unknowns)) * scale
    for x, w in zip(X, speeds, strict=True):
        for got, want in zip(hb.receptance(w), ref.receptance(w), strict=True):
            _close(got, want)
        for got, want in zip(hb.residual(x, w), ref.residual(x, w), strict=True):
            _close(got, want)
        # recorded transfers: the fast path keeps a few rows of its reduced solve, the reference
        # Pᵀ D_h⁻¹ [B F_h] of its full one
        assert all(hb.linear.transfer(h, w) is not None for h in range(hb.n_harmonics + 1))
        _close(hb.responses(x[None], np.array([w]), P)[0], ref.responses(x[None], [w], P)[0])
        _close(hb.receptance(w, derivative=False)[1], ref.receptance(w)[1])
    # all points at once (the batched recovery of the fast paths' records)
    _close(hb.responses(X, np.array(speeds), P), ref.responses(X, speeds, P))


def _cubic_damper_law():
    u, v, p = ca.SX.sym("u", 1), ca.SX.sym("v", 1), ca.SX.sym("p", 2)
    f = ca.Function("f", [u, v, p], [-p[0] * u**3 - p[1] * v * u**2])
    return ForceLaw("cubic_damper", f, ("k3", "c3"))


def test_real_operators_equal_the_complex_harmonic_solves():
    """2-DOF gyroscopic system, unbalance ∝ Ω², a static load, one grounded and one relative
    element (a placement that is not a DOF selection), H = 4: n (2H + 1) = 18 ≤ REAL_LIMIT."""
    law = _cubic_damper_law()
    K = np.array([[2.0, -1.0], [-1.0, 1.5]])
    G = np.array([[0.0, 0.1], [-0.1, 0.0]])
    exc = Excitation(np.array([0.1, 0.0]), np.array([0.0, 0.05]), 2, np.array([0.02, -0.01]))
    elements = (
        NonlinearElement("c", law, [0.3, 0.1], np.array([[1.0], [0.0]])),
        NonlinearElement("d", law, [0.2, 0.05], np.array([[1.0], [-1.0]])),
    )
    system = SecondOrderSystem(np.diag([1.0, 0.7]), 0.03 * K, G, K, exc, elements)
    hb = HarmonicBalance(system, 4)
    assert hb._real_path
    _compare(hb, _reference(hb), [0.7, 1.4], 0.3, np.array([[1.0, 0.5], [0.0, 2.0]]))


def test_real_operators_of_the_duffing_oscillator():
    """1-DOF Duffing of benchmarks/bench_duffing.py, H = 7, N = 29, load independent of Ω."""
    u, v, p = ca.SX.sym("u", 1), ca.SX.sym("v", 1), ca.SX.sym("p", 1)
    law = ForceLaw("cubic1", ca.Function("f", [u, v, p], [-p * u**3]), ("k3",))
    system = SecondOrderSystem(
        np.eye(1), 0.05 * np.eye(1), np.zeros((1, 1)), np.eye(1),
        Excitation(np.array([0.18]), np.array([0.0]), power=0),
        (NonlinearElement("duffing", law, [0.1], np.eye(1)),),
    )  # fmt: skip
    hb = HarmonicBalance(system, 7, 29)
    assert hb._real_path
    _compare(hb, _reference(hb), [0.5, 1.1, 1.6], 1.0, np.eye(1))


@pytest.mark.parametrize("H", [1, 3])
def test_plane_operators_equal_the_plane_split_solves(H):
    """Paper rotor with the SFD at support 1 and a cubic bearing at support 2 (two elements,
    r = 2 touched plane-1 DOFs), outputs at the three supports."""
    model = load_model("studies/paper_rotor.yaml", {"supports.support1.sfd": SFD,
                                                    "supports.support2.k_bnl": 1e14})  # fmt: skip
    rotor = assemble(model)
    system = rotor_system(model, rotor)
    hb = HarmonicBalance(system, H)
    assert hb._plane_path and hb.receptance_path.startswith("banded LU, the two bending")
    P = np.hstack([rotor.support_placement(n) for n in ("support1", "support2", "support3")])
    _compare(hb, _reference(hb), [2500 / RPM, 4200 / RPM], 3e-6, P)  # ε < 1: finite forces


def test_no_harmonics_and_no_elements_take_the_generic_path():
    """H = 0 (only the static balance) and a rotor without nonlinear elements: no fast path,
    residuals as the reference (regression: the plane path failed on H = 0)."""
    import dataclasses

    model = load_model("studies/paper_rotor.yaml", {"supports.support1.sfd": SFD})
    system = rotor_system(model, assemble(model))
    for hb, x in (
        (HarmonicBalance(system, 0), np.full(2, 1e-7)),
        (HarmonicBalance(dataclasses.replace(system, nonlinear=()), 1), np.zeros(0)),
    ):
        assert not (hb._plane_path or hb._real_path)
        for got, want in zip(hb.residual(x, 3000 / RPM), _reference(hb).residual(x, 3000 / RPM),
                             strict=True):  # fmt: skip
            _close(got, want)


def test_real_operators_report_a_singular_dynamic_stiffness():
    """Undamped 1-DOF at exactly its natural frequency (D_1 = 0): a LinAlgError, as the
    complex solve raised."""
    u, v, p = ca.SX.sym("u", 1), ca.SX.sym("v", 1), ca.SX.sym("p", 1)
    law = ForceLaw("cubic1", ca.Function("f", [u, v, p], [-p * u**3]), ("k3",))
    system = SecondOrderSystem(
        np.eye(1), np.zeros((1, 1)), np.zeros((1, 1)), np.eye(1),
        Excitation(np.array([1.0]), np.array([0.0]), power=0),
        (NonlinearElement("duffing", law, [0.1], np.eye(1)),),
    )  # fmt: skip
    hb = HarmonicBalance(system, 3)
    with pytest.raises(np.linalg.LinAlgError, match="singular"):
        hb.receptance(1.0)
