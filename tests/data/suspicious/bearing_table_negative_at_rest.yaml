# Implausible: a bearing table from 3000 rpm that extrapolates to a negative stiffness at rest.
# A small two-bearing rotor with one disk, used by the YAML, CLI and study tests.
# Every number is SI. Assumptions: steel shaft, disk inertias of a 0.2 m x 0.05 m steel disk.
name: small_rotor
description: 0.5 m steel shaft on two soft bearings, one disk at mid-span
material: {name: steel, E: 2.1e11, rho: 7850}
shaft:
  - {length: 0.25, outer_radius: 0.01}
  - {length: 0.25, outer_radius: 0.01, inner_radius: 0.002}
mesh: {max_element_length: 0.05}
masses:
  disk: {position: 0.25, m: 12.3, J_d: 0.0333, J_p: 0.0616}
supports:
  left: {position: 0.0, k_b: 1e6}
  right: {position: 0.5, k_b: 1.0e6, c_b: 50.0, speed_rpm: [3000, 6000], k_vv: [1.0e6, 3.0e6]}
unbalance:
  u1: {at: disk, me: 1.0e-4, phase_deg: 90}
damping: {rayleigh: {alpha: 1.0, beta: 1.0e-5}}
