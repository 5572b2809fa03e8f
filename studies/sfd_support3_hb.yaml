# Paper Figs. 12-13 (SPEC §5, "SFD, support 3"): SFD at support 3 with L = 0.003 m,
# C = 9.5e-6 ... 1e-5 m. Paper: 2nd critical +~1 Hz, amplitude -0.6 % at C = 9.5e-6.
# mu = 2.976e-5 (Table 2's value / 1000) is a hypothesis test, not the paper's value: with
# Table 2's mu our SFD cuts the peaks by 60-80 %; a 1000x weaker film gives the paper's size
# of change and its eccentricities > 0.95 (results/README.md).
# H = 1 is exact: isotropic rotor, SFD only -> circular synchronous orbits.
study: sfd_support3_hb
description: >-
  Harmonic-balance FRC with an SFD (mu = 0.02976 Pa s, R = 0.025 m, L = 0.003 m) at support 3
  for the paper's clearances, compared peak by peak with the linear rotor.
model: paper_rotor.yaml
overrides:
  supports.support3.sfd: {mu: 0.02976, R: 0.025, L: 0.003, C: 9.5e-6}
grid:
  product:
    supports.support3.sfd.C: [9.5e-6, 9.75e-6, 1.0e-5]
    supports.support3.sfd.mu: [0.02976, 2.976e-5]
analysis:
  type: hb
  speed_range_rpm: [2000, 5000]
  n_harmonics: 1
  eps_limit: 0.995          # the weak-film cases run to ε ≈ 0.97 (the paper: 0.99)
outputs: {nodes: [support3, support1, support2], figures: true}
