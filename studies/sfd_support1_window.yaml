# Close-up of the bistable window of studies/sfd_support1_bistable.yaml (me x 3, beta = 1e-4 s):
# FRCs over C at 10 rpm resolution or finer, 2400-3100 rpm. Run: rotordesign run studies/sfd_support1_window.yaml
study: sfd_support1_window
description: >-
  SFD at support 1, me x 3, beta = 1e-4 s: the bistable window (two folds, unstable middle
  branch) for C = 4.8e-5 ... 6.5e-5 m.
model: paper_rotor.yaml
overrides:
  supports.support1.sfd: {mu: 0.02976, R: 0.025, L: 0.005, C: 5.45e-5}
  unbalance.u6.me: 7.17363e-4
  damping.rayleigh.beta: 1.0e-4
grid:
  product: {supports.support1.sfd.C: [4.8e-5, 5.0e-5, 5.45e-5, 5.5e-5, 6.0e-5, 6.5e-5]}
analysis:
  type: hb
  speed_range_rpm: [2400, 3100]
  n_harmonics: 1
  stability: segments
  eps_limit: 0.97
  max_step_rpm: 5
outputs: {nodes: [support1, support2], figures: true}
