# Paper Fig. 13 (SPEC §5, "SFD, support 3"): time response and orbit at support 3 with the SFD,
# L = 0.003 m, C = 9.5e-6 m, at 66.4 Hz (3984 rpm); paper: settles after 0.2 s, circular orbit.
study: time_sfd_support3
description: >-
  Newmark time trace and orbit at the supports, SFD at support 3 (L = 0.003 m, C = 9.5e-6 m)
  at 66.4 Hz.
model: paper_rotor.yaml
overrides:
  supports.support3.sfd: {mu: 0.02976, R: 0.025, L: 0.003, C: 9.5e-6}
analysis:
  type: time
  speeds_rpm: [3984]
outputs: {nodes: [support3, support1, support2], figures: true}
