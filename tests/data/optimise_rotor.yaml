# Stand-in rotor for the optimisation tests (the paper rotor is calibrated elsewhere).
# A 1 m steel shaft, radius 20 mm, on three supports: a soft one at the front, an SFD on a soft
# centring spring (2e6 N/m) at mid-span, so that a too-small gap locks the damper and the peak
# rises again (an interior optimum in C), and a stiff one near the rear; two disks and an
# overhung disk excite bending.
# Coarse mesh (0.1 m elements) keeps the HB residual small (tests must run in seconds).
# Assumptions: Rayleigh damping alpha = 2 1/s, beta = 2e-5 s; unbalance 2e-4 kg m at disk d2.
name: optimise_standin
description: three-support stand-in rotor with an SFD at support s2 (test model)
material: {name: steel, E: 2.1e11, rho: 7850}
shaft:
  - {length: 1.0, outer_radius: 0.02}
mesh: {max_element_length: 0.1, merge_tolerance: 0.003}
masses:
  d1: {position: 0.25, m: 6.0, J_d: 0.02, J_p: 0.04}
  d2: {position: 0.45, m: 6.0, J_d: 0.02, J_p: 0.04}
  d3: {position: 0.95, m: 4.0, J_d: 0.015, J_p: 0.03}
supports:
  s1: {position: 0.02, k_b: 1.0e6}
  s2: {position: 0.60, k_b: 2.0e6, sfd: {mu: 0.02976, R: 0.025, L: 0.01, C: 1.0e-4}}
  s3: {position: 0.80, k_b: 1.0e7}
unbalance:
  u1: {at: d2, me: 2.0e-4, phase_deg: 0}
damping: {rayleigh: {alpha: 2.0, beta: 2.0e-5}}
