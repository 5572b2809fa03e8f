# Paper Fig. 19 (SPEC §5, "both, support 2"): SFD C = 1.4e-5 m and k_bnl = 8e8 at support 2.
# Paper: 3rd-critical amplitude -19 %, peak +2 Hz vs linear.
# k_bnl = 0: SFD alone; 8e8: the paper's value; 8e15: x 1e7 (see cubic_support2_hb.yaml).
# mu = 2.976e-5 (Table 2's value / 1000): the hypothesis test of sfd_support2_hb.yaml -- with
# Table 2's mu the SFD shrinks the support orbit to a few µm and the cubic term has no effect.
study: both_support2_hb
description: >-
  Harmonic-balance FRC (H = 3) with SFD (C = 1.4e-5 m) and cubic stiffness together at
  support 2, compared peak by peak with the linear rotor.
model: paper_rotor.yaml
overrides:
  supports.support2.sfd: {mu: 0.02976, R: 0.025, L: 0.005, C: 1.4e-5}
grid:
  product:
    supports.support2.k_bnl: [0.0, 8.0e8, 8.0e15]
    supports.support2.sfd.mu: [0.02976, 2.976e-5]
analysis:
  type: hb
  speed_range_rpm: [2000, 5000]
  n_harmonics: 3
outputs: {nodes: [support2, support1, support3], figures: true}
