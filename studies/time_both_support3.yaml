# Paper Fig. 21 (SPEC §5, "both"): orbits with SFD and cubic force together at support 3,
# C = 1.1e-5 m (L = 0.003 m), k_bnl = 2e9 (paper) and 2e16 (scaled), near the 2nd and 3rd
# critical speeds; paper: the 2nd and 3rd orbits converge, the 3rd slightly irregular.
study: time_both_support3
description: >-
  Newmark time traces and orbits with SFD (C = 1.1e-5 m, L = 0.003 m) and cubic stiffness at
  support 3 near the 2nd and 3rd critical speeds.
model: paper_rotor.yaml
overrides:
  supports.support3.sfd: {mu: 0.02976, R: 0.025, L: 0.003, C: 1.1e-5}
grid:
  product: {supports.support3.k_bnl: [2.0e9, 2.0e16]}
analysis:
  type: time
  speeds_rpm: [3935, 4260, 4580]
outputs: {nodes: [support3, support1, support2], figures: true}
