# A new user's rotor (trial of 2026-12-24): Jeffcott-like, SFD at the left bearing, cubic at the right.
name: trial_rotor
description: 0.6 m steel shaft, central disk, SFD at left bearing, cubic stiffness at right
material: {name: steel, E: 2.1e11, rho: 7850}
shaft:
  - {length: 0.6, outer_radius: 0.015}
mesh: {max_element_length: 0.03}
masses:
  disk: {position: 0.30, m: 5.0, J_d: 0.012, J_p: 0.024}
supports:
  left: {position: 0.02, k_b: 1.0e6, sfd: {mu: 0.02, R: 0.025, L: 0.008, C: 1.0e-4}}
  right: {position: 0.58, k_b: 5.0e6, k_bnl: 1.0e12}
unbalance:
  u1: {at: disk, me: 5.0e-5, phase_deg: 0}
damping: {rayleigh: {alpha: 1.0, beta: 1.0e-5}}
