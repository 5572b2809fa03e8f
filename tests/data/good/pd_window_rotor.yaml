name: pd_window_rotor
description: >-
  A new user's rotor (1.2 m shaft, overhung disk, SFD on a soft centring spring at brgA, cubic
  support at brgB), loaded by gravity: its synchronous branch over 4500-9000 rpm (H = 7) loses
  stability by period doubling near 5400 rpm and regains it near 6300 rpm, then by
  Neimark-Sacker; tests/test_stability.py checks that the sampled labels find both
material: {name: steel, E: 2.05e11, rho: 7850}
shaft:
  - {length: 0.10, outer_radius: 0.020}
  - {length: 0.90, outer_radius: 0.025}
  - {length: 0.20, outer_radius: 0.020}
mesh: {max_element_length: 0.05}
masses:
  disk1: {position: 0.35, m: 8.0, J_d: 0.045, J_p: 0.09}
  disk2: {position: 0.70, m: 12.0, J_d: 0.085, J_p: 0.17}
  disk3: {position: 1.15, m: 5.0, J_d: 0.020, J_p: 0.040}
supports:
  brgA: {position: 0.05, k_b: 1.0e6, sfd: {mu: 0.02, R: 0.04, L: 0.012, C: 3.0e-4}}
  brgB: {position: 0.95, k_b: 5.0e7, c_b: 500.0, k_bnl: 1.0e13}
unbalance:
  u2: {at: disk2, me: 1.2e-3, phase_deg: 0}
  u3: {at: disk3, me: 1.0e-4, phase_deg: 90}
damping: {rayleigh: {alpha: 0.1, beta: 1.0e-6}}
gravity: {g: 9.81, direction_deg: -90}
