# A study over the cheap test-only analysis tests/_fake_analysis.py (needs tests/ on sys.path).
study: fake_grid
description: static deflection for a grid of support stiffnesses
model: small_rotor.yaml
overrides:
  supports.left.sfd: {mu: 0.03, R: 0.025, L: 0.005, C: 5.0e-5}
grid:
  product:
    supports.left.k_b: [1.0e6, 2.0e6, 4.0e6]
  zip:
    supports.right.k_b: [1.0e6, 3.0e6]
    masses.disk.m: [10.0, 20.0]
analysis:
  type: python:_fake_analysis
  speeds_rpm: [1000, 2000]
outputs: {nodes: [left, disk], figures: false}
