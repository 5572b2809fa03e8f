# The boundary of the bistable region in the (C, speed) plane for the bistable configuration of
# studies/sfd_support1_bistable.yaml (me x 3, beta = 1e-4 s): fold continuation in C from
# C = 5.45e-5 m, checked against plain FRCs at a few C. Run: rotordesign run studies/sfd_support1_fold_map.yaml
study: sfd_support1_fold_map
description: >-
  Fold continuation in the SFD clearance C (support 1), me x 3, beta = 1e-4 s: the two fold
  speeds against C and the C where the bistable window closes.
model: paper_rotor.yaml
overrides:
  supports.support1.sfd: {mu: 0.02976, R: 0.025, L: 0.005, C: 5.45e-5}
  unbalance.u6.me: 7.17363e-4
  damping.rayleigh.beta: 1.0e-4
grid:                     # both folds of the window, continued towards smaller and larger C
  product: {analysis.fold: [0, 1], analysis.param_end: [4.0e-5, 1.2e-4]}
analysis:
  type: fold_map
  element: support1.sfd
  param: C
  param_end: 1.2e-4
  check_values: [5.0e-5, 5.5e-5, 6.5e-5, 1.0e-4]
  speed_range_rpm: [2000, 5000]
  n_harmonics: 1
outputs: {nodes: [support1], figures: true}
