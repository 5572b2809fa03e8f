# Paper Fig. 21 (SPEC §5, "both"), support 1: SFD C = 5.5e-5 m with k_bnl = 1e8 (paper) and
# 1e14 (scaled) at 77.1 Hz (4626 rpm); paper: the bistability is gone, the orbit a circle.
study: time_both_support1
description: >-
  Newmark time traces and orbits with SFD (C = 5.5e-5 m) and cubic stiffness at support 1 at
  the paper's 77.1 Hz point.
model: paper_rotor.yaml
overrides:
  supports.support1.sfd: {mu: 0.02976, R: 0.025, L: 0.005, C: 5.5e-5}
grid:
  product: {supports.support1.k_bnl: [1.0e8, 1.0e14]}
analysis:
  type: time
  speeds_rpm: [4626]
outputs: {nodes: [support1, support2, support3], figures: true}
