# Paper Fig. 18 (SPEC §5, "both, support 1"): SFD C = 5.52e-5 m and cubic k_bnl = 1e8 at
# support 1. Paper: the SFD bistability near the 3rd critical disappears.
# k_bnl = 0 is the SFD alone (reference); 1e8 is the paper's value (negligible here, see
# cubic_support1_hb.yaml); 1e14 and 1e15 are the scaled values of cubic_support1_hb.
# H = 3 (cubic force per axis).
# mu = 2.976e-5 (Table 2's value / 1000): the hypothesis test of sfd_support2_hb.yaml -- with
# Table 2's mu the SFD shrinks the support orbit to a few µm and the cubic term has no effect.
study: both_support1_hb
description: >-
  Harmonic-balance FRC (H = 3) with SFD (C = 5.52e-5 m) and cubic stiffness together at
  support 1: does the cubic term remove the SFD's bistability near the 3rd critical speed?
model: paper_rotor.yaml
overrides:
  supports.support1.sfd: {mu: 0.02976, R: 0.025, L: 0.005, C: 5.52e-5}
grid:
  product:
    supports.support1.k_bnl: [0.0, 1.0e8, 1.0e14, 1.0e15]
    supports.support1.sfd.mu: [0.02976, 2.976e-5]
analysis:
  type: hb
  speed_range_rpm: [2000, 5000]
  n_harmonics: 3
  eps_limit: 0.995          # the weak-film cases run to ε ≈ 0.97 (the paper: 0.99)
outputs: {nodes: [support1, support2, support3], figures: true}
