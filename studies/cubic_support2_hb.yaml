# Paper Fig. 15 (SPEC §5, "cubic support 2"): cubic stiffness at support 2, k_bnl 1e8 ... 8e8.
# Paper at 8e8: 1st -3 %, +0.5 Hz; 2nd -4 %; 3rd -11 %, +1.4 Hz.
# Paper values (negligible here, see cubic_support1_hb.yaml) and the same x 1e7.
# H = 3: the cubic force acts per axis (odd harmonics).
study: cubic_support2_hb
description: >-
  Harmonic-balance FRC (H = 3) with a cubic support-2 stiffness, paper values 1e8 ... 8e8 N/m^3
  and the same x 1e7, compared peak by peak with the linear rotor.
model: paper_rotor.yaml
grid:
  product: {supports.support2.k_bnl: [1.0e8, 4.0e8, 8.0e8, 1.0e15, 4.0e15, 8.0e15]}
analysis:
  type: hb
  speed_range_rpm: [2000, 5000]
  n_harmonics: 3
outputs: {nodes: [support2, support1, support3], figures: true}
