"""A linear structure that is not held: K singular (a rigid-body motion no linear support resists).

The case (a new user's): one stiff bearing and an SFD on ``k_b: 0``. The film has no static
stiffness, so the rotor pivots freely about the bearing: D_0 = K is singular, HB's 0th harmonic
(the orbit's mean position) undetermined, and HB's Newton used to fail for no visible reason.
References: the null space of K known by construction (the pivot, a free translation), the
scaled condition number by SVD, Newmark steady states for the held variant (k_b = 1e3 N/m)."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
import scipy.sparse as sp
from _rotors import FILM, assert_hb_matches_newmark, jeffcott, pivot_rotor_yaml

from rotordesign.cli import main
from rotordesign.errors import InputError
from rotordesign.hb import HarmonicBalance, frc
from rotordesign.hb.receptance import (
    SINGULAR_RCOND,
    LinearStructure,
    UnheldStructure,
    require_held,
    stiffness_condition,
)
from rotordesign.model.assembly import assemble, rotor_system
from rotordesign.model.config import Damping, Support
from rotordesign.model.rest import RestError, check_held_statically
from rotordesign.model.yaml_io import load_model
from rotordesign.system import Excitation, ForceLaw, NonlinearElement, SecondOrderSystem
from rotordesign.units import RPM


def write_model(tmp_path, kb=0.0, mesh=0.04, damping="{modal: {zeta: 0.01}}", name="rotor"):
    text = pivot_rotor_yaml(kb, mesh) + f"damping: {damping}\n"
    path = tmp_path / f"{name}.yaml"
    path.write_text(text)
    return path


def pivot(kb: float = 0.0, mesh: float = 0.1, damping: Damping | None = None):
    """The test rotors' Jeffcott rotor on support a (1e6 N/m) and an SFD at b on ``k_b = kb``."""
    b = Support("b", 0.58, kb, c_b=0.0, sfd=FILM)
    model = jeffcott(mesh, b=b)
    if damping is not None:
        from dataclasses import replace

        model = replace(model, damping=damping)
    rotor = assemble(model)
    return model, rotor, rotor_system(model, rotor)


def scaled_rcond(K) -> float:
    """Reference: 1 / κ₁ of D K D (D = diag|K_ii|^(-1/2)) from the dense inverse."""
    K = sp.csc_matrix(K).toarray()
    d = 1 / np.sqrt(np.abs(np.diag(K)))
    S = d[:, None] * K * d[None, :]
    return 1 / (np.abs(S).sum(0).max() * np.abs(np.linalg.pinv(S)).sum(0).max())


# --- the check on K ------------------------------------------------------------------------


@pytest.mark.parametrize("mesh", [0.1, 0.005])  # dense (36 DOFs), banded (484 DOFs)
def test_unheld_rotor_names_the_sfd_support(mesh):
    """K's null space is the pivot about support a (the rigid tilt, in v and in w): it moves the
    SFD's journal at b, never a; the error names b and says what to do."""
    _, rotor, system = pivot(0.0, mesh)
    with pytest.raises(UnheldStructure) as err:
        require_held(system)
    e = err.value
    assert e.supports == ("b",) and e.rcond < SINGULAR_RCOND
    message = str(e)
    assert "not held" in message and "centring spring" in message and "k_b > 0" in message
    assert "moves support b" in message and "SFD carries no static load" in message
    # reference: K's null space by SVD (two vectors, the tilt about a in each plane)
    _, sv, Vt = np.linalg.svd(sp.csc_matrix(system.K).toarray())
    assert sv[-2] < 1e-14 * sv[0] and sv[-2] < 1e-5 * sv[-3]
    N = Vt[-2:].T
    at_a = np.linalg.norm(rotor.support_placement("a").T @ N)
    at_b = np.linalg.norm(rotor.support_placement("b").T @ N)
    assert at_a < 1e-6 * at_b


def test_held_variant_passes_the_check_and_the_estimate_is_the_svd_value():
    """k_b = 1e3 N/m holds it (κ ε ≈ 1e-4, well inside working precision); the estimate is
    LAPACK's Hager–Higham lower bound, within a factor 3 of the exact 1/κ₁ (here equal)."""
    _, _, system = pivot(1e3, 0.1)
    rcond = require_held(system)
    exact = scaled_rcond(system.K)
    assert exact / 3 <= rcond <= exact * (1 + 1e-4)  # the reference: ±κε
    assert rcond > 1e6 * SINGULAR_RCOND


@pytest.mark.parametrize("path", ["dense", "banded", "sparse"])
def test_condition_estimate_on_every_lu_path(path):
    """The three LUs of the check (dense ≤ 60 DOFs, band, SuperLU for a wide pattern: here the
    banded K under a random symmetric permutation) against the SVD value, held and not held."""
    mesh = 0.1 if path == "dense" else 0.02
    for kb, held in ((1e3, True), (0.0, False)):
        K = sp.csc_matrix(pivot(kb, mesh)[2].K)
        if path == "sparse":
            p = np.random.default_rng(3).permutation(K.shape[0])
            K = K[p][:, p]
        rcond = stiffness_condition(K)[0]
        exact = scaled_rcond(K)
        assert (rcond >= SINGULAR_RCOND) == held, (path, kb, rcond)
        if held:
            assert exact / 3 <= rcond <= exact * (1 + 1e-4), (path, rcond, exact)  # ref: ±κε


def duffing_pair(k_ground: float) -> SecondOrderSystem:
    """Two unit masses joined by a linear spring k = 1 and a cubic one (k3 = 0.1, between
    them); ``k_ground`` ties mass 1 to the ground. Without it K = [[1, −1], [−1, 1]]: the free
    translation (1, 1) is its null vector."""
    u, v, p = ca.SX.sym("u", 1), ca.SX.sym("v", 1), ca.SX.sym("p", 1)
    law = ForceLaw("cubic", ca.Function("f", [u, v, p], [-p * u**3]), ("k3",))
    B = np.array([[1.0], [-1.0]])
    K = np.array([[1.0 + k_ground, -1.0], [-1.0, 1.0]])
    return SecondOrderSystem(np.eye(2), 0.05 * np.eye(2), np.zeros((2, 2)), K,
                             Excitation(np.array([0.18, 0.0]), np.zeros(2), power=0),
                             (NonlinearElement("spring", law, np.array([0.1]), B),))  # fmt: skip


def test_duffing_pair_with_a_free_translation_raises_on_the_dense_path():
    """Dense path (RealOperators builds K into its own matrix, never asking for D_0's LU):
    HarmonicBalance says so when it is built; the grounded pair (k = 1) is solved."""
    with pytest.raises(UnheldStructure, match="not held") as err:
        HarmonicBalance(duffing_pair(0.0), 3)
    assert err.value.supports == ()  # the spring between the masses does not move: unnamed
    hb = HarmonicBalance(duffing_pair(1.0), 3)
    x = hb.solve(1.0)
    assert np.abs(hb.residual(x, 1.0)[0]).max() < 1e-10


@pytest.mark.parametrize(
    "mesh, damping, path",
    [
        (0.1, None, "dense LU"),
        (0.005, None, "banded LU, the two bending planes split"),
        (0.02, Damping("modal", zeta=0.01), "sparse LU"),
    ],
)
def test_hb_and_its_frc_fail_with_the_reason(mesh, damping, path):
    """Every solver path: the FRC stops with UnheldStructure (not a LinAlgError, which the
    continuation correctors would take for a failed step), never "Newton did not converge"."""
    _, rotor, system = pivot(0.0, mesh, damping)
    assert LinearStructure(system).path == path
    locs = {"b": rotor.support_placement("b")}
    with pytest.raises(UnheldStructure, match="moves support b"):
        frc(system, (2000 / RPM, 3000 / RPM), locs, n_harmonics=1)


def test_linear_unbalance_response_of_an_unheld_rotor_still_runs():
    """The linear response (h = 1 only, D_1 is regular) never needs K⁻¹: LinearSolves goes
    through the same LinearStructure, which factors K only when D_0 is asked for."""
    from rotordesign.analyses.frequency_response import unbalance_response

    model, rotor, _ = pivot(0.0, 0.1)
    response = unbalance_response(rotor, np.array([2000.0, 3000.0]) / RPM)
    assert np.all(np.isfinite(response.Q)) and np.abs(response.Q).max() > 0


def test_held_variant_hb_matches_newmark():
    """k_b = 1e3 N/m: HB (H = 3) at two speeds against Newmark steady states (128 steps/rev),
    the amplitudes at both supports within 1 %."""
    _, rotor, system = pivot(1e3, 0.1)
    assert_hb_matches_newmark(system, rotor, ("a", "b"), (2500.0, 3500.0), 3)


# --- the model check: hb studies, not modal ones ------------------------------------------------


def test_model_check_names_the_support(tmp_path):
    model = load_model(write_model(tmp_path))
    with pytest.raises(RestError) as err:
        check_held_statically(model, "harmonic balance")
    assert err.value.path == "supports.brgB" and err.value.file.endswith("rotor.yaml")
    assert "only brgA has stiffness" in err.value.reason
    assert "give brgB a centring spring (k_b > 0" in err.value.reason
    check_held_statically(load_model(write_model(tmp_path, kb=1e3)), "harmonic balance")


def test_check_of_the_model_file_says_it_is_not_held(tmp_path, capsys):
    """`rotordesign check` of the model itself (no analysis yet) is OK — modal analysis accepts
    it — and says in one line that the supports do not hold it and what refuses it; a held
    variant has no such line."""
    assert main(["check", str(write_model(tmp_path))]) == 0
    out = capsys.readouterr().out
    (line,) = [x for x in out.splitlines() if x.startswith("held:")]
    assert "only brgA has stiffness, at one axial position (a pivot)" in line
    assert "hb / fold_map / api684 / optimise refuse the model" in line
    assert main(["check", str(write_model(tmp_path, kb=1e3, name="held"))]) == 0
    assert "held:" not in capsys.readouterr().out


def write_study(tmp_path, analysis: str, kb=0.0, grid: str = "") -> str:
    write_model(tmp_path, kb)
    path = tmp_path / "study.yaml"
    path.write_text(
        f"study: s\nmodel: rotor.yaml\nanalysis: {analysis}\n{grid}outputs: {{nodes: [brgB]}}\n"
    )
    return str(path)


HB = "{type: hb, speed_range_rpm: [1000, 8000], n_harmonics: 1}"


def test_check_of_an_hb_study_is_an_input_error_with_file_and_field(tmp_path, capsys):
    study = write_study(tmp_path, HB)
    assert main(["check", study]) == 2
    out, err = capsys.readouterr()
    assert err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith(f"error: {tmp_path / 'rotor.yaml'}: supports.brgB: ")
    assert "harmonic balance needs the rotor held" in err
    assert main(["run", "--out", str(tmp_path / "out"), "--jobs", "1", study]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "supports.brgB" in err


@pytest.mark.parametrize(
    "analysis",
    [
        "{type: campbell, speed_range_rpm: [0, 8000], n_speeds: 5}",
        "{type: unbalance, speed_range_rpm: [1000, 8000], n_speeds: 5}",
        "{type: time, speeds_rpm: [3000]}",
    ],
)
def test_analyses_that_do_not_need_k_inverse_accept_the_rotor(tmp_path, analysis):
    assert main(["check", write_study(tmp_path, analysis)]) == 0


def test_grid_case_that_frees_the_rotor_is_named(tmp_path):
    from rotordesign.study.schema import load_study

    grid = "grid: {product: {supports.brgB.k_b: [1.0e3, 0]}}\n"
    with pytest.raises(InputError) as err:
        load_study(write_study(tmp_path, HB, kb=1e3, grid=grid))
    assert err.value.path == "supports.brgB" and "(grid case k_b=0)" in err.value.reason


def test_bearings_tabulated_over_speed_check_k_at_each_speed():
    """SpeedDependentStructure factors D_0 = K(Ω) per speed: the same check there. The rotor of
    tests/test_structures_nonlinear.py with its SFD support's springs removed pivots about the
    tabulated (cross-coupled) bearing."""
    from pathlib import Path

    from rotordesign.hb.speed_receptance import SpeedDependentStructure

    data = Path(__file__).parent / "data" / "good" / "sfd_on_anisotropic_timoshenko.yaml"
    free = {"supports.left.k_vv": 0.0, "supports.left.k_ww": 0.0}
    model = load_model(data, free)
    with pytest.raises(RestError) as err:
        check_held_statically(model, "harmonic balance")
    assert err.value.path == "supports.left"
    system = rotor_system(model)
    lin = SpeedDependentStructure(system)
    B = system.placement
    lin.harmonic(1, 3000 / RPM, B, False)  # D_1 is regular
    with pytest.raises(UnheldStructure, match="moves support left"):
        lin.harmonic(0, 3000 / RPM, B, False)
    held = SpeedDependentStructure(rotor_system(load_model(data)))
    held.harmonic(0, 3000 / RPM, B, False)
