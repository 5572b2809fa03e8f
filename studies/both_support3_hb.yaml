# Paper Fig. 20 (SPEC §5, "both, support 3"): SFD C = 9.6e-6 ... 1.1e-5 m (L = 0.003 m) and
# k_bnl = 2e9 at support 3. Paper: 2nd peak -2 %, 3rd +8 % vs linear.
# k_bnl: the paper's 2e9 and x 1e7 (see cubic_support3_hb.yaml).
# mu = 2.976e-5 (Table 2's value / 1000): the hypothesis test of sfd_support2_hb.yaml -- with
# Table 2's mu the SFD shrinks the support orbit to a few µm and the cubic term has no effect.
study: both_support3_hb
description: >-
  Harmonic-balance FRC (H = 3) with SFD (L = 0.003 m, C = 9.6e-6 ... 1.1e-5 m) and cubic
  stiffness together at support 3, compared peak by peak with the linear rotor.
model: paper_rotor.yaml
overrides:
  supports.support3.sfd: {mu: 0.02976, R: 0.025, L: 0.003, C: 9.6e-6}
grid:
  product:
    supports.support3.sfd.C: [9.6e-6, 1.0e-5, 1.1e-5]
    supports.support3.k_bnl: [2.0e9, 2.0e16]
    supports.support3.sfd.mu: [0.02976, 2.976e-5]
analysis:
  type: hb
  speed_range_rpm: [2000, 5000]
  n_harmonics: 3
  eps_limit: 0.995          # the weak-film cases run to ε ≈ 0.97 (the paper: 0.99)
outputs: {nodes: [support3, support1, support2], figures: true}
