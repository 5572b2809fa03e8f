"""The shared amplitude definition: max over a period of the orbit radius, batched."""

import numpy as np

from rotordesign.hb import orbit_amplitude
from rotordesign.hb.residual import orbit_amplitudes


def test_batch_equals_brute_force_sampling_and_the_single_orbit_call():
    """Reference: the radius sampled at 2·10⁵ instants (error ≲ 1e-9 relative at the maximum,
    a quadratic one). Random multi-harmonic orbits (H = 3, two directions), strided input."""
    rng = np.random.default_rng(1)
    P = rng.normal(size=(40, 4, 6)) + 1j * rng.normal(size=(40, 4, 6))
    sub = P[:, :, 2:4]  # one location out of three, as frc slices it
    tau = np.linspace(0, 2 * np.pi, 200_001)
    E = np.exp(1j * np.outer(tau, np.arange(4)))
    ref = np.array([np.sqrt(((E @ p).real ** 2).sum(axis=1).max()) for p in sub])
    batch = orbit_amplitudes(sub)
    assert np.max(np.abs(batch - ref) / ref) < 1e-9
    assert all(abs(orbit_amplitude(p) - b) <= 1e-14 * b for p, b in zip(sub, batch, strict=True))


def test_circular_orbit_radius_is_the_phasor_modulus():
    """Forward circular whirl v + i w = r e^{iτ}: amplitude r exactly (closed form)."""
    r = 2.5e-5
    P = np.array([[0.0, 0.0], [r, -1j * r]])  # v = r cos τ, w = r sin τ
    assert abs(orbit_amplitude(P) - r) < 1e-20
