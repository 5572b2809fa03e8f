# Paper Fig. 9 (SPEC §5, "SFD, support 1"): time response and orbit at support 1 with the SFD,
# C = 5.5e-5 m, at 77.1 Hz (4626 rpm), where the paper sees the amplitude alternate between two
# values (a period-2 / quasi-periodic orbit with an outer and an inner loop). Newmark (SPEC §4)
# from the linearised response until the motion is periodic (or reported as not settled).
study: time_sfd_support1
description: >-
  Newmark time trace and orbit at the supports, SFD at support 1 (C = 5.5e-5 m) at the paper's
  77.1 Hz point and at the 3rd linear critical speed.
model: paper_rotor.yaml
overrides:
  supports.support1.sfd: {mu: 0.02976, R: 0.025, L: 0.005, C: 5.5e-5}
analysis:
  type: time
  speeds_rpm: [4595, 4626]
  max_revolutions: 400
outputs: {nodes: [support1, support2, support3], figures: true}
