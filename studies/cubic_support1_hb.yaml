# Paper Fig. 14 (SPEC §5, "cubic support 1"): F = -(k_b q + k_bnl q^3) per axis at support 1.
# Paper (k_bnl up to 1e8): 1st critical -6 % amplitude, +0.8 Hz; 3rd +4 %, +2.5 Hz.
# The paper's k_bnl (N/m^3, SPEC §3 in SI) give a cubic force ~1e-6 of k_b q at our ~50 µm
# orbits: no visible change. The grid runs the paper's values AND the same values x 1e6 and
# x 1e7 (the factor at which our shifts reach the paper's size; see results/README.md).
# H = 3: the cubic force acts per axis, so the orbit is not circular and odd harmonics appear.
study: cubic_support1_hb
description: >-
  Harmonic-balance FRC (H = 3) with a cubic support-1 stiffness, paper values 2.5e7 ... 1e8 N/m^3
  and scaled values (x 1e6, x 1e7), compared peak by peak with the linear rotor.
model: paper_rotor.yaml
grid:
  product: {supports.support1.k_bnl: [2.5e7, 5.0e7, 1.0e8, 2.5e13, 5.0e13, 1.0e14, 1.0e15]}
analysis:
  type: hb
  speed_range_rpm: [2000, 5000]
  n_harmonics: 3
outputs: {nodes: [support1, support2, support3], figures: true}
