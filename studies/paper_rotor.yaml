# The rotor of Dong et al., Appl. Sci. 2025, 15, 3032 (SPEC §5), reconstructed.
#
# GIVEN by the paper: solid steel-like shaft, L = 2 m, r = 0.025 m; supports at 0.02 L, 0.55 L,
# 0.825 L with k_b = 1e6, 1e7, 1e7 N/m; eight concentrated masses (six compressor stages, two
# turbine stages); unbalance at the 6th mass; first three forward critical speeds (Table 1).
#
# CHOSEN here (the paper omits them) -- every number below that is not in the list above:
# * material: steel, E = 2.1e11 Pa, rho = 7850 kg/m3 (the usual values; the paper names none).
# * layout (engineering judgement, SPEC §5): compressor stages c1..c6 between supports 1 and 2,
#   numbered from the front (x = 0), a two-stage turbine t1, t2 overhung beyond support 3. The
#   stage positions come from a multistart least-squares search (same targets) with stage k of
#   the compressor confined to [0.07 + (k-1)/6, 0.07 + k/6] m, t1 to [1.67, 1.84] m and t2 to
#   [1.85, 1.995] m; they were rounded to 5 mm and are not refitted by the calibration.
#   The modes this gives are SPEC §5's: 1st front end on the soft support 1, 2nd overhung
#   turbine, 3rd bending of the support 1-2 span (which the unbalance at c6 excites).
# * inertias: each stage is a thin disk of outer radius R, J_p = m R²/2, J_d = J_p/2, with one R
#   per group -- fitted: compressor R = 0.200 m (the upper bound allowed, a large fan-like first
#   stage), turbine R = 0.104 m. Masses are bounded to 1-12 kg (compressor), 2-25 kg (turbine)
#   and weakly pulled towards their group mean (the targets alone do not fix eight masses).
# * stage masses, R, damping and unbalance: fitted by `python -m rotordesign.calibrate
#   studies/paper_rotor.yaml` (rotordesign/calibrate.py) to Table 1 (paper code) and to the
#   linear peak levels/order of §5.1 (see results/paper/README.md for paper vs ours).
# * damping: stiffness-proportional Rayleigh, C = beta K (alpha = 0). The paper only says that
#   "a damping mechanism was selected" to remove spurious (high) frequencies in its Newmark runs;
#   beta K damps high modes most, which is exactly that purpose, and every fit drove alpha to 0.
#   The fitted beta = 2.5e-4 s gives zeta = 2.7 / 5.0 / 5.6 % on the three critical modes.
# * unbalance: u6 at c6, phase 0; its magnitude me is fitted (the linear response scales with it)
#   to the paper's gap choices C1 >= 5.45e-5, C2 ~ 1.6e-5, C3 >= 9.5e-6 m just above the peaks.
# * mesh: elements <= 50 mm (the critical speeds change < 0.001 % on refinement to 12.5 mm);
#   features within 3 mm share a node.
name: paper_rotor
description: >-
  Reconstructed rotor of Dong et al. (2025): 2 m solid shaft, three supports, six compressor
  stages between supports 1 and 2, two overhung turbine stages; stage masses, inertias, damping
  and unbalance calibrated to the paper's critical speeds and linear peaks (rotordesign/calibrate.py).
material: {name: steel, E: 2.1e11, rho: 7850}
shaft:
  - {length: 2.0, outer_radius: 0.025}
mesh: {max_element_length: 0.05, merge_tolerance: 0.003}
masses:
  c1: {position: 0.120, m: 10.8984, J_d: 0.108984, J_p: 0.217968}
  c2: {position: 0.400, m: 3.40146, J_d: 0.0340146, J_p: 0.0680293}
  c3: {position: 0.565, m: 4.93224, J_d: 0.0493224, J_p: 0.0986448}
  c4: {position: 0.650, m: 6.89445, J_d: 0.0689445, J_p: 0.137889}
  c5: {position: 0.740, m: 7.75441, J_d: 0.0775441, J_p: 0.155088}
  c6: {position: 0.910, m: 6.87193, J_d: 0.0687193, J_p: 0.137439}
  t1: {position: 1.800, m: 6.75932, J_d: 0.01829, J_p: 0.0365801}
  t2: {position: 1.850, m: 6.6249, J_d: 0.0179263, J_p: 0.0358526}
supports:
  support1: {position: 0.04, k_b: 1.0e6}
  support2: {position: 1.10, k_b: 1.0e7}
  support3: {position: 1.65, k_b: 1.0e7}
unbalance:
  u6: {at: c6, me: 0.000239121, phase_deg: 0}
damping: {rayleigh: {alpha: 0.0, beta: 0.000251063}}
