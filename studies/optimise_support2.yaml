study: optimise_support2
description: >-
  Issue 5 item 5: Ipopt on the paper's design freedom at support 2 — SFD clearance C and cubic
  support stiffness k_bnl — against the true peak amplitude at support 2. Speed range 2000–5500
  rpm, not the paper's 2000–5000: on the reconstructed rotor a small gap shifts the third-critical
  peak above 5000 rpm (5110 rpm at C = 1.2e-5 m), and a window ending at 5000 rpm would report
  the rising flank at the bound as the "peak". Lower bound of C = 1.2e-5 m: a practical limit
  chosen 15 % below the paper's smallest support-2 gap (the peak falls monotonically with C here,
  so the bound is active). The paper's best combined case (C = 1.4e-5 m, k_bnl = 8e8 N/m³:
  −19 % at the third critical) is evaluated on the same model as `reference design`.
  Resolution chosen for minutes, not hours: H = 3 (odd harmonics of the per-axis cubic law),
  coarse continuation steps (every peak is refined exactly on the branch), 4×4 grid baseline.
model: paper_rotor.yaml
overrides:
  supports.support2.sfd: {mu: 0.02976, R: 0.025, L: 0.005, C: 1.6e-5}
analysis:
  type: optimise
  speed_range_rpm: [2000, 5500]  # paper: 2000–5000; see description
  objective_nodes: [support2]
  variables:
    - {name: supports.support2.sfd.C, lower: 1.2e-5, upper: 4.0e-5}
    - {name: supports.support2.k_bnl, lower: 0.0, upper: 1.0e9}
  n_harmonics: 3
  eps_max: 0.9
  multistart: 3
  grid_points: 4
  reference_design: {supports.support2.sfd.C: 1.4e-5, supports.support2.k_bnl: 8.0e8}
outputs: {nodes: [support1, support2, support3], figures: true}
