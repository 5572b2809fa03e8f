"""Small rotors shared by the design-output tests (forces, summaries, API checks)."""

from rotordesign.model.config import (
    SFD,
    Damping,
    Material,
    MeshControl,
    PointMass,
    RotorModel,
    ShaftSection,
    Support,
    Unbalance,
)

MU, R, L, C = 0.03, 0.025, 0.005, 1.0e-4  # the Jeffcott rotors' SFD (bistable near 3700 rpm)
FILM = SFD(MU, R, L, C)


def jeffcott(mesh: float = 0.1, b: Support | None = None, **support_a) -> RotorModel:
    """A 12 kg disk at mid-span of a flexible, massive 0.6 m shaft; support a (1e6 N/m, plus
    ``support_a``: an SFD, a cubic spring, a damper), support b (2e6 N/m, 150 N s/m, or ``b``);
    stiffness-proportional Rayleigh damping (its β K_b is support damping)."""
    return RotorModel(
        "jeffcott",
        (ShaftSection(0.6, 0.02, material=Material(2.1e11, 7850.0)),),
        (Support("a", 0.02, 1e6, **support_a), b or Support("b", 0.58, 2e6, c_b=150.0)),
        (PointMass("disk", 0.3, 12.0, 0.04, 0.07),),
        (Unbalance("u", 0.3, 2e-4, phase=0.3),),
        damping=Damping("rayleigh", 0.0, 2e-5),
        mesh=MeshControl(mesh),
    )


# A new user's rotor (the trial that found the unheld-rotor bugs): a 1.2 m shaft, a disk at
# mid-span and an overhung one, a stiff ball bearing at brgA, an SFD on a centring spring k_b at
# brgB. With k_b = 0 the linear analyses (the film left out) see it pivot about brgA.
PIVOT_ROTOR = """\
name: pivot
material: {E: 2.05e11, rho: 7850}
shaft:
  - {length: 1.2, outer_radius: 0.03}
mesh: {max_element_length: MESH}
masses:
  disk1: {position: 0.50, m: 25.0, J_d: 0.2025, J_p: 0.405}
  disk2: {position: 1.15, m: 12.0, J_d: 0.0588, J_p: 0.1176}
supports:
  brgA: {position: 0.10, k_b: 1.0e8, c_b: 200.0}
  brgB:
    position: 0.90
    k_b: KB
    sfd: {mu: 0.015, R: 0.05, L: 0.02, C: 1.5e-4}
unbalance:
  u1: {at: disk1, me: 2.0e-4}
"""


def pivot_rotor_yaml(kb: float = 0.0, mesh: float = 0.04) -> str:
    """:data:`PIVOT_ROTOR` with brgB's k_b and the mesh length filled in."""
    return PIVOT_ROTOR.replace("MESH", str(mesh)).replace("KB", str(kb))


def assert_hb_matches_newmark(system, rotor, names, speeds_rpm, n_harmonics: int, rtol=1e-2):
    """HB (``n_harmonics``) against Newmark steady states started on the HB orbit
    (rotordesign.integrate, 128 steps/rev): the amplitudes at the supports ``names`` within
    ``rtol`` at each speed [rpm]."""
    import numpy as np

    from rotordesign.hb import HarmonicBalance, orbit_amplitude
    from rotordesign.integrate.steady_state import steady_state

    outputs = np.hstack([rotor.support_placement(n) for n in names])
    hb = HarmonicBalance(system, n_harmonics)
    for rpm in speeds_rpm:
        w = rpm * np.pi / 30
        x = hb.solve(w)
        q0, v0 = hb.initial_state(x, w)
        ss = steady_state(system, w, outputs, q0=q0, v0=v0)
        assert ss.converged, rpm
        amp = [orbit_amplitude(hb.response(x, w, rotor.support_placement(n))) for n in names]
        assert np.allclose(ss.amplitudes, amp, rtol=rtol), rpm
