# Paper Figs. 10-11 (SPEC §5, "SFD, support 2"): SFD at support 2, C = 1.6e-5 ... 1.8e-5 m.
# Paper: peak amplitude -8.2 % at C = 1.6e-5; < 1 % change from C = 1.8e-5 on.
# mu = 2.976e-5 (Table 2's value / 1000) is a hypothesis test, not the paper's value: with
# Table 2's mu our SFD cuts the peaks by 60-80 %; a 1000x weaker film gives the paper's size
# of change and its eccentricities > 0.95 (results/README.md).
# H = 1 is exact here: isotropic rotor, SFD only -> circular synchronous orbits.
study: sfd_support2_hb
description: >-
  Harmonic-balance FRC with an SFD (Table 2: mu = 0.02976 Pa s, R = 0.025 m, L = 0.005 m) at
  support 2 for the paper's clearances, compared peak by peak with the linear rotor.
model: paper_rotor.yaml
overrides:
  supports.support2.sfd: {mu: 0.02976, R: 0.025, L: 0.005, C: 1.6e-5}
grid:
  product:
    supports.support2.sfd.C: [1.6e-5, 1.65e-5, 1.7e-5, 1.8e-5]
    supports.support2.sfd.mu: [0.02976, 2.976e-5]
analysis:
  type: hb
  speed_range_rpm: [2000, 5000]
  n_harmonics: 1
outputs: {nodes: [support2, support1, support3], figures: true}
