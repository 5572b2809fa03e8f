# The paper's own method (SPEC §4): stepped Newmark sweeps up and down, SFD at support 2,
# C = 1.6e-5 m -- to set beside the HB FRC of sfd_support2_hb (case C=1.6e-05): HB = Newmark.
study: sweep_sfd_support2
description: >-
  Stepped Newmark sweep 2000-5000 rpm up and down, SFD at support 2 (C = 1.6e-5 m); compare
  with results/sfd_support2_hb (figure hb_vs_newmark.png in results/sweep_sfd_support2).
model: paper_rotor.yaml
overrides:
  supports.support2.sfd: {mu: 0.02976, R: 0.025, L: 0.005, C: 1.6e-5}
analysis:
  type: sweep
  speed_range_rpm: [2000, 5000]
  n_speeds: 61
  directions: [up, down]
outputs: {nodes: [support2, support1, support3], figures: true}
