# Paper Fig. 16 (SPEC §5, "cubic support 3"): cubic stiffness at support 3, k_bnl 5e8 ... 2e9.
# Paper at 2e9: 2nd critical +17 %, +3.5 Hz; 3rd +11 %.
# Paper values (negligible here, see cubic_support1_hb.yaml) and the same x 1e7.
# H = 3: the cubic force acts per axis (odd harmonics).
study: cubic_support3_hb
description: >-
  Harmonic-balance FRC (H = 3) with a cubic support-3 stiffness, paper values 5e8 ... 2e9 N/m^3
  and the same x 1e7, compared peak by peak with the linear rotor.
model: paper_rotor.yaml
grid:
  product: {supports.support3.k_bnl: [5.0e8, 1.0e9, 2.0e9, 5.0e15, 1.0e16, 2.0e16]}
analysis:
  type: hb
  speed_range_rpm: [2000, 5000]
  n_harmonics: 3
outputs: {nodes: [support3, support1, support2], figures: true}
