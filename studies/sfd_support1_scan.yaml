# Where does a fold pair appear? SFD at support 1 (paper film data, C = 5.45e-5 m) with the
# unbalance magnitude and the stiffness-proportional damping moved off the calibration (the paper
# gives neither). Table in results/bistability.md §2. Run: rotordesign run studies/sfd_support1_scan.yaml
study: sfd_support1_scan
description: >-
  HB FRCs, 2000-5000 rpm, over me (1, 1.5, 2, 3, 4, 6 x the calibrated 2.39121e-4 kg m) and
  beta (calibrated 2.51063e-4, 1e-4, 5e-5 s).
model: paper_rotor.yaml
overrides:
  supports.support1.sfd: {mu: 0.02976, R: 0.025, L: 0.005, C: 5.45e-5}
grid:
  product:
    unbalance.u6.me: [2.39121e-4, 3.586815e-4, 4.78242e-4, 7.17363e-4, 9.56484e-4, 1.434726e-3]
    damping.rayleigh.beta: [2.51063e-4, 1.0e-4, 5.0e-5]
analysis:
  type: hb
  speed_range_rpm: [2000, 5000]
  n_harmonics: 1
  stability: segments
  eps_limit: 0.97
  max_step_rpm: 10
outputs: {nodes: [support1], figures: false}
