# Bistability at the 3rd critical speed of our rotor with the SFD at support 1 (results/bistability.md).
# The pi-film force stiffens support 1 and lifts the 3rd critical (support 1 moving) far above the
# paper's 77 Hz; with me x 2 and beta = 1e-4 s it bends into a fold pair near 6550-6620 rpm.
# Run: rotordesign run studies/sfd_support1_third.yaml
study: sfd_support1_third
description: >-
  SFD at support 1 (paper film data), me x 2, beta = 1e-4 s: HB FRCs near the SFD-stiffened 3rd
  critical, 5000-7500 rpm, over C.
model: paper_rotor.yaml
overrides:
  supports.support1.sfd: {mu: 0.02976, R: 0.025, L: 0.005, C: 5.45e-5}
  unbalance.u6.me: 4.78242e-4
  damping.rayleigh.beta: 1.0e-4
grid:
  product: {supports.support1.sfd.C: [5.45e-5, 5.5e-5, 6.0e-5]}
analysis:
  type: hb
  speed_range_rpm: [5000, 7500]
  n_harmonics: 1
  stability: segments
  eps_limit: 0.97
  max_step_rpm: 10
outputs: {nodes: [support1, support2, support3], figures: true}
