# Paper Fig. 11 (SPEC §5, "SFD, support 2"): time response and orbit at support 2 with the SFD,
# C = 1.6e-5 m, at 76.5 Hz (4590 rpm); paper: settles after 0.1 s to a circular orbit.
study: time_sfd_support2
description: >-
  Newmark time trace and orbit at the supports, SFD at support 2 (C = 1.6e-5 m) at 76.5 Hz.
model: paper_rotor.yaml
overrides:
  supports.support2.sfd: {mu: 0.02976, R: 0.025, L: 0.005, C: 1.6e-5}
analysis:
  type: time
  speeds_rpm: [4590]
outputs: {nodes: [support2, support1, support3], figures: true}
