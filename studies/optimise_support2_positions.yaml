study: optimise_support2_positions
description: >-
  As optimise_support2, plus the axial positions of supports 2 and 3 (continuous, through the
  symbolic assembly on the fixed baseline mesh): what moving the supports adds to the paper's
  design freedom. Positions within ±0.1 m of the paper's (1.10 m, 1.65 m). Grid 3 per variable.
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
    - {name: supports.support2.position, lower: 1.0, upper: 1.2}
    - {name: supports.support3.position, lower: 1.55, upper: 1.75}
  n_harmonics: 3
  eps_max: 0.9
  multistart: 3
  grid_points: 3
  reference_design: {supports.support2.sfd.C: 1.4e-5, supports.support2.k_bnl: 8.0e8}
outputs: {nodes: [support1, support2, support3], figures: true}
