# Paper Fig. 3 (Campbell diagram), Table 1 (critical speeds) and Fig. 4 (mode shapes) for the
# reconstructed rotor. Run: rotordesign run studies/paper_campbell.yaml --out results/paper
study: paper_campbell
description: >-
  Campbell diagram with forward/backward branches, the 1x line and the first three forward
  critical speeds (paper Table 1: 2071.14, 3929.41, 4587.68 rpm), and the mode shapes at them.
model: paper_rotor.yaml
analysis:
  type: campbell
  speed_range_rpm: [0, 6000]
  n_speeds: 121
  n_modes: 8
  n_critical: 3
  critical_range_rpm: [1000, 6000]
  damped_critical: false   # undamped 1x crossings, as Table 1 and the calibration read them
outputs: {nodes: [support1, support2, support3], figures: true}
