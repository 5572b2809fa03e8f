# Paper Fig. 17 (SPEC §5, "cubic support 3"): orbits with the cubic support force at support 3
# near the 2nd and 3rd critical speeds, where the paper sees irregular orbits at k_bnl = 2e9.
# The paper's 2e9 N/m^3 is negligible here (results/README.md); 2e16 is the scaled value of
# cubic_support3_hb.yaml. Speeds: 2nd critical (3935 rpm), between (4260), 3rd (4580).
study: time_cubic_support3
description: >-
  Newmark time traces and orbits with a cubic support-3 stiffness (paper 2e9 and scaled 2e16
  N/m^3) near the 2nd and 3rd critical speeds.
model: paper_rotor.yaml
grid:
  product: {supports.support3.k_bnl: [2.0e9, 2.0e16]}
analysis:
  type: time
  speeds_rpm: [3935, 4260, 4580]
outputs: {nodes: [support3, support1, support2], figures: true}
