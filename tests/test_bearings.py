"""Anisotropic, damped, cross-coupled bearings and seals, constant or over speed (issue 12)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from rotordesign.analyses.modal import natural_frequencies
from rotordesign.errors import InputError
from rotordesign.model.assembly import assemble, point_vectors, rotor_system
from rotordesign.model.yaml_io import load_model
from rotordesign.units import RPM

DATA = Path(__file__).parent / "data"
BAD = DATA / "bad_linear"
BAD_FILES = {
    "only_kvv": ("supports.s1.k_b", "missing"),
    "list_without_speeds": ("supports.s1.k_vv", "needs speed_rpm"),
    "shorthand_list_without_speeds": ("supports.s1.k_b", "needs speed_rpm"),
    "table_wrong_length": ("supports.s1.k_vv", "expected 3 values"),
    "speeds_not_increasing": ("supports.s1.speed_rpm", "strictly increasing"),
    "speeds_without_table": ("supports.s1.speed_rpm", "no coefficient is a list"),
    "unknown_interpolation": ("supports.s1.interpolation", "expected one of"),
    "speeds_in_rad_s": ("supports.s1.speeds", "unknown key"),
    "seal_with_sfd": ("seals.g1.sfd", "unknown key"),
    "seal_named_like_support": ("seals.s1", "duplicate name"),
    "seal_outside": ("seals.g1.position", "outside the shaft"),
    "table_bool_value": ("supports.s1.k_vv", "expected"),
    "beam_unknown": ("beam", "expected one of"),
    "timoshenko_without_shear_modulus": ("shaft[0].material", "needs the shear modulus G"),
    "poisson_out_of_range": ("material.poisson", "must lie in"),
    "sleeve_outside": ("sleeves[0]", "outside the shaft"),
    "sleeve_inner_ge_outer": ("sleeves[0].inner_radius", "must be less than outer_radius"),
}


def test_every_bad_file_is_in_the_table():
    assert {p.stem for p in BAD.glob("*.yaml")} == set(BAD_FILES)


@pytest.mark.parametrize("name", sorted(BAD_FILES))
def test_bad_bearing_file(name):
    path, words = BAD_FILES[name]
    with pytest.raises(InputError) as err:
        load_model(BAD / f"{name}.yaml")
    assert err.value.path == path
    assert words in err.value.reason
    assert "\n" not in str(err.value)


def as_isotropic(supports, direction: int) -> tuple:
    """Each support with k_b, c_b its direct coefficients in one direction (0: v, 1: w)."""
    out = []
    for s in supports:
        k, c = s.matrices()
        none = dict.fromkeys(("k_vv", "k_ww", "k_vw", "k_wv", "c_vv", "c_ww", "c_vw", "c_wv"))
        i = direction
        out.append(dataclasses.replace(s, **none, k_b=k[0, i, i], c_b=c[0, i, i]))
    return tuple(out)


def test_file_values_and_shorthand():
    """Reference: the numbers as written; a direct coefficient not given is k_b / c_b, a
    cross-coupled one 0; speed_rpm is stored in rad/s."""
    m = load_model(DATA / "good" / "anisotropic_rotor.yaml")
    k, c = m.support("left").matrices()
    np.testing.assert_array_equal(k[0], [[2e6, 0], [0, 4e6]])
    np.testing.assert_array_equal(c[0], [[300, 0], [0, 300]])
    k, c = m.support("right").matrices()
    np.testing.assert_array_equal(k[0], [[3e6, 4e5], [-4e5, 5e6]])
    np.testing.assert_array_equal(c[0], [[400, 20], [20, 600]])
    (seal,) = m.seals
    assert seal.tabulated and seal.speeds[-1] == pytest.approx(9000 / RPM)
    k, c = seal.matrices()
    assert k.shape == (4, 2, 2) and k[2, 0, 1] == 5e4 and k[3, 1, 0] == -9e4
    np.testing.assert_array_equal(c[:, 0, 0], 50.0)


def test_a_shorthand_table_is_the_table_of_both_direct_coefficients(tmp_path):
    """Reference: the same seal written with k_vv and k_ww (c_vv, c_ww) lists; a direct
    coefficient written beside the shorthand list keeps its own value."""
    base = "name: t\nmaterial: {E: 2.1e11, rho: 7850}\nshaft: [{length: 1.0, outer_radius: 0.02}]\n"
    base += "supports: {a: {position: 0.0, k_b: 1.0e7}, b: {position: 1.0, k_b: 1.0e7}}\n"
    seal = "seals: {g: {position: 0.5, speed_rpm: [0, 3000, 6000], %s}}\n"
    files = {
        "short": "k_b: [1.0e5, 2.0e5, 4.0e5], c_b: [10.0, 20.0, 30.0], k_ww: 7.0e5",
        "long": "k_vv: [1.0e5, 2.0e5, 4.0e5], k_ww: 7.0e5, c_vv: [10.0, 20.0, 30.0], "
        "c_ww: [10.0, 20.0, 30.0]",
    }
    mats = {}
    for name, text in files.items():
        (tmp_path / f"{name}.yaml").write_text(base + seal % text)
        (g,) = load_model(tmp_path / f"{name}.yaml").seals
        mats[name] = g.matrices()
    for a, b in zip(mats["short"], mats["long"], strict=True):
        np.testing.assert_array_equal(a, b)
    k, c = mats["short"]
    np.testing.assert_array_equal(k[:, 0, 0], [1e5, 2e5, 4e5])
    np.testing.assert_array_equal(k[:, 1, 1], 7e5)
    np.testing.assert_array_equal(c[:, 1, 1], [10.0, 20.0, 30.0])


def test_anisotropic_assembly_is_the_isotropic_one_per_plane():
    """Reference: two isotropic assemblies of the same rotor, one with k_b = k_vv, c_b = c_vv
    and one with k_ww, c_ww: the v-plane of K, C must be the first's, the w-plane the second's,
    and the v-w blocks B_v k_vw B_wᵀ + B_w k_wv B_vᵀ of the cross-coupled support."""
    m = load_model(DATA / "good" / "anisotropic_rotor.yaml")
    m = dataclasses.replace(m, seals=())
    rotor = assemble(m)

    def isotropic(direction: int):
        return assemble(dataclasses.replace(m, supports=as_isotropic(m.supports, direction)))

    v = np.flatnonzero(np.arange(rotor.n_dof) % 2 == 0)
    w = np.flatnonzero(np.arange(rotor.n_dof) % 2 == 1)
    for A, Av, Aw in ((rotor.K, isotropic(0).K, isotropic(1).K),
                      (rotor.C, isotropic(0).C, isotropic(1).C)):  # fmt: skip
        A, Av, Aw = A.toarray(), Av.toarray(), Aw.toarray()
        np.testing.assert_allclose(A[np.ix_(v, v)], Av[np.ix_(v, v)], rtol=1e-13, atol=1e-6)
        np.testing.assert_allclose(A[np.ix_(w, w)], Aw[np.ix_(w, w)], rtol=1e-13, atol=1e-6)
    b_v, b_w, _, _ = point_vectors(rotor.nodes, m.support("right").position)
    cross = 4e5 * np.outer(b_v, b_w) - 4e5 * np.outer(b_w, b_v)
    K = rotor.K.toarray()
    np.testing.assert_allclose(K[np.ix_(v, w)], cross[np.ix_(v, w)], atol=1e-6)
    np.testing.assert_allclose(K[np.ix_(w, v)], cross[np.ix_(w, v)], atol=1e-6)


def test_anisotropic_frequencies_at_rest_are_those_of_each_plane():
    """Reference: without cross-coupling and gyroscopic coupling at rest, the modes of an
    anisotropic rotor are the v-plane modes of the k_b = k_vv rotor and the w-plane modes of the
    k_b = k_ww rotor (each an independent isotropic assembly)."""
    m = load_model(DATA / "good" / "anisotropic_rotor.yaml")
    sup = tuple(dataclasses.replace(s, k_vw=None, k_wv=None, c_vv=0.0, c_ww=0.0, c_vw=None,
                                    c_wv=None, c_b=0.0) for s in m.supports)  # fmt: skip
    m = dataclasses.replace(m, supports=sup, seals=())
    got = sorted(x.hz for x in natural_frequencies(m, 0.0, n_modes=6))

    def plane(direction: int):
        iso = dataclasses.replace(m, supports=as_isotropic(m.supports, direction))
        return [x.hz for x in natural_frequencies(iso, 0.0, n_modes=6)][::2]  # each is double

    want = sorted(plane(0) + plane(1))[:6]
    np.testing.assert_allclose(got, want, rtol=1e-9)


def test_tabulated_seal_is_added_per_speed_and_nowhere_else():
    """Reference: the seal's table interpolated by hand at a knot (PCHIP passes through it) and
    the same rotor without the seal: K(Ω) − K_without = B k(Ω) Bᵀ; rotor.K holds no seal."""
    m = load_model(DATA / "good" / "anisotropic_rotor.yaml")
    without = assemble(dataclasses.replace(m, seals=()))
    system = rotor_system(m)
    scale = 1e-14 * np.abs(without.K).max()  # the meshes differ by round-off in the nodes
    np.testing.assert_allclose(system.K.toarray(), without.K.toarray(), atol=scale)
    (seal,) = system.speed_dependent
    assert seal.support == "labyrinth"
    B = seal.placement
    k6000 = np.array([[2.5e5, 5e4], [-5e4, 2.5e5]])
    K = system.stiffness(6000 / RPM).toarray()
    np.testing.assert_allclose(K - without.K.toarray(), B @ k6000 @ B.T, atol=scale)
    D = system.damping(6000 / RPM).toarray()
    D_ref = without.C.toarray() + 6000 / RPM * without.G.toarray() + 50.0 * B @ B.T
    np.testing.assert_allclose(D, D_ref, atol=1e-9)


# --- a table of one row, or of equal rows, is a constant bearing (trial D, e06) ----------------
def _compressor(brg_a: dict, brg_b: dict | None = None, seals: dict | None = None) -> dict:
    """The new user's compressor (trial D) without its SFD: brgA as given, brgB constant."""
    data = {
        "name": "compressor",
        "material": {"E": 2.07e11, "rho": 7850, "poisson": 0.29},
        "beam": "timoshenko",
        "shaft": [{"length": 0.10, "outer_radius": 0.035}, {"length": 0.15, "outer_radius": 0.04},
                  {"length": 0.55, "outer_radius": 0.045}, {"length": 0.15, "outer_radius": 0.04},
                  {"length": 0.15, "outer_radius": 0.035}],
        "mesh": {"max_element_length": 0.05},
        "masses": {"imp1": {"position": 0.40, "m": 14.0, "J_d": 0.09, "J_p": 0.16},
                   "imp2": {"position": 0.55, "m": 14.0, "J_d": 0.09, "J_p": 0.16},
                   "imp3": {"position": 0.70, "m": 14.0, "J_d": 0.09, "J_p": 0.16}},
        "supports": {"brgA": {"position": 0.10, **brg_a},
                     "brgB": {"position": 1.00, **(brg_b or {"k_b": 1.0e7, "c_b": 2.0e3})}},
        "damping": {"modal": {"zeta": 0.005}},
    }  # fmt: skip
    if seals:
        data["seals"] = seals
    return data


CONSTANT_A = {"k_vv": 5.5e7, "k_ww": 1.0e8, "c_vv": 3.0e4, "c_ww": 4.5e4}


def test_a_one_row_table_is_the_constant_bearing():
    """The user's brgA written as a table of one row (speed_rpm: [8000]) gave a rotor without
    brgA (in neither K nor the speed-dependent elements: a rigid-body pair, ζ = 0.005 on every
    mode, a 2.5 Hz mode). Reference: the same coefficients written as numbers."""
    from rotordesign.model.yaml_io import model_from_mapping

    one_row = {"speed_rpm": [8000], **{k: [v] for k, v in CONSTANT_A.items()}}
    table = model_from_mapping(_compressor(one_row), "one_row.yaml")
    const = model_from_mapping(_compressor(CONSTANT_A), "const.yaml")
    speed = 8000 / RPM
    got, want = (natural_frequencies(m, speed, n_modes=8) for m in (table, const))
    assert len(got) == len(want) == 8
    np.testing.assert_allclose([m.hz for m in got], [m.hz for m in want], rtol=1e-12)
    np.testing.assert_allclose(
        [m.damping_ratio for m in got], [m.damping_ratio for m in want], rtol=1e-9
    )
    assert not table.support("brgA").tabulated


def _zeroed(item):
    """``item`` (a support or seal) at its position with no coefficients at all."""
    none = dict.fromkeys(("k_vv", "k_ww", "k_vw", "k_wv", "c_vv", "c_ww", "c_vw", "c_wv"))
    return dataclasses.replace(item, **none, k_b=0.0, c_b=0.0, speeds=())


SFD = {"sfd": {"mu": 0.015, "R": 0.06, "L": 0.025, "C": 1.0e-4}}
# (brgA, brgB, seals), the item under test, its (k, c) at 6000 rpm written out by hand
EVERY_KIND = {
    "numbers": (CONSTANT_A, None, None, "brgA", [[5.5e7, 0], [0, 1e8]], [[3e4, 0], [0, 4.5e4]]),
    "one row": ({"speed_rpm": [8000], "k_vv": [5.5e7], "k_ww": [1.0e8], "c_vv": [3e4],
                 "c_ww": [4.5e4]}, None, None, "brgA", [[5.5e7, 0], [0, 1e8]],
                [[3e4, 0], [0, 4.5e4]]),
    "equal rows": ({"speed_rpm": [0, 6000, 12000], "k_vv": [5.5e7] * 3, "k_ww": 1.0e8,
                    "k_vw": [1e6] * 3, "c_b": [3e4] * 3}, None, None, "brgA",
                   [[5.5e7, 1e6], [0, 1e8]], [[3e4, 0], [0, 3e4]]),
    "k equal rows, c varying": ({"speed_rpm": [0, 6000, 12000], "k_b": [5.5e7] * 3,
                                 "c_vv": [1e4, 3e4, 4e4], "c_ww": 4.5e4}, None, None, "brgA",
                                [[5.5e7, 0], [0, 5.5e7]], [[3e4, 0], [0, 4.5e4]]),
    "varying": ({"speed_rpm": [0, 6000, 12000], "k_vv": [5e7, 5.5e7, 6e7], "k_ww": 1.0e8,
                 "c_b": 3e4}, None, None, "brgA", [[5.5e7, 0], [0, 1e8]], [[3e4, 0], [0, 3e4]]),
    "SFD support, k_b c_b one row": (CONSTANT_A, {"speed_rpm": [8000], "k_b": [1e7],
                                                  "c_b": [2e3], **SFD}, None, "brgB",
                                     [[1e7, 0], [0, 1e7]], [[2e3, 0], [0, 2e3]]),
    "SFD support, k_b equal rows": (CONSTANT_A, {"speed_rpm": [0, 9000], "k_b": [1e7, 1e7],
                                                 **SFD}, None, "brgB", [[1e7, 0], [0, 1e7]],
                                    [[0, 0], [0, 0]]),
    "seal one row": (CONSTANT_A, None, {"g": {"position": 0.55, "speed_rpm": [6000],
                                              "k_vw": [2e5], "k_wv": [-2e5], "c_b": [50.0]}},
                     "g", [[0, 2e5], [-2e5, 0]], [[50, 0], [0, 50]]),
    "seal equal rows": (CONSTANT_A, None, {"g": {"position": 0.55, "speed_rpm": [0, 9000],
                                                 "k_b": [1e5, 1e5], "c_vv": [50.0, 50.0]}},
                        "g", [[1e5, 0], [0, 1e5]], [[50, 0], [0, 0]]),
    "seal varying": (CONSTANT_A, None, {"g": {"position": 0.55, "speed_rpm": [0, 6000, 9000],
                                              "k_b": [1e5, 2e5, 4e5]}}, "g",
                     [[2e5, 0], [0, 2e5]], [[0, 0], [0, 0]]),
}  # fmt: skip


@pytest.mark.parametrize("kind", sorted(EVERY_KIND))
def test_every_bearing_and_seal_is_in_K_and_C_or_added_per_speed_exactly_once(kind):
    """Reference: the same rotor with the item's coefficients zeroed (same mesh), and its 2×2
    k, c at 6000 rpm written out by hand (a table knot: PCHIP passes through it):
    K(Ω) − K_without = B k Bᵀ and D(Ω) − D_without = B c Bᵀ, so the item counts once — not
    twice (in K and per speed), not never (the one-row table did). A table whose rows differ
    is added per speed, any other is in K and C."""
    from rotordesign.model.yaml_io import model_from_mapping

    brg_a, brg_b, seals, name, k, c = EVERY_KIND[kind]
    data = _compressor(brg_a, brg_b, seals)
    data["damping"] = "none"  # modal damping would follow K: compare the elements alone
    m = model_from_mapping(data, f"{kind}.yaml")
    items = {s.name: s for s in m.supports + m.seals}
    if name in {s.name for s in m.seals}:
        without = dataclasses.replace(m, seals=tuple(_zeroed(s) for s in m.seals))
    else:
        without = dataclasses.replace(
            m, supports=tuple(_zeroed(s) if s.name == name else s for s in m.supports)
        )
    system, bare = rotor_system(m, nonlinear=False), rotor_system(without, nonlinear=False)
    speed = 6000 / RPM
    B = np.column_stack(point_vectors(assemble(m).nodes, items[name].position)[:2])
    K, K0 = (s.stiffness(speed).toarray() for s in (system, bare))
    D, D0 = (s.damping(speed).toarray() for s in (system, bare))
    scale = 1e-13 * np.abs(K0).max()
    np.testing.assert_allclose(K - K0, B @ np.array(k) @ B.T, atol=scale)
    np.testing.assert_allclose(D - D0, B @ np.array(c) @ B.T, atol=1e-13 * np.abs(D0).max())
    varying = kind in ("varying", "seal varying", "k equal rows, c varying")
    assert items[name].tabulated == varying
    assert [e.support for e in system.speed_dependent] == ([name] if varying else [])
