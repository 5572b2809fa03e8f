# Found (results/optimise.md): k_bnl is inert here (the cubic force at the optimum is 1.2e-8 N
# against the film's 77 N at µm orbits), so the clearance and the positions decide the design.
study: optimise_support2_positions
description: >-
  As optimise_support2 (issue 10 item 4), plus the axial positions of supports 2 and 3
  (continuous, through the symbolic assembly on the fixed baseline mesh), and with every casing
  in the objective: minimise the largest force any of the three supports passes to its casing
  (one scale, N: `normalise: largest`) over 2000–6300 rpm (the operating range plus API 684's
  largest separation margin, 26 %: a critical moved out of the operating range keeps counting
  within that margin, instead of scoring the flank at a window edge), with the stage orbits
  c1–c6, t1, t2 within 25 µm, ε ≤ 0.9 and no fold. Position bounds from the hardware: support 2
  in 0.95–1.25 m (40 mm clear of the last compressor stage c6 at 0.91 m), support 3 in
  1.55–1.76 m (40 mm clear of the first turbine stage t1 at 1.80 m). The earlier study minimised
  the orbit at support 2 within ±0.1 m of the paper's positions and pushed support 2 onto its
  bound and the third critical out of a window ending at 5500 rpm. Grid 3 per variable (81
  continuations), 2 starts.
model: paper_rotor.yaml
overrides:
  supports.support2.sfd: {mu: 0.02976, R: 0.025, L: 0.005, C: 1.6e-5}
analysis:
  type: optimise
  speed_range_rpm: [2000, 6300]  # paper: 2000–5000; see description
  variables:
    - {name: supports.support2.sfd.C, lower: 1.2e-5, upper: 4.0e-5}
    - {name: supports.support2.k_bnl, lower: 0.0, upper: 1.0e9}
    - {name: supports.support2.position, lower: 0.95, upper: 1.25}
    - {name: supports.support3.position, lower: 1.55, upper: 1.76}
  objective: [force_support1, force_support2, force_support3]
  normalise: largest
  limits:
    amplitude_c1: 25.0e-6
    amplitude_c2: 25.0e-6
    amplitude_c3: 25.0e-6
    amplitude_c4: 25.0e-6
    amplitude_c5: 25.0e-6
    amplitude_c6: 25.0e-6
    amplitude_t1: 25.0e-6
    amplitude_t2: 25.0e-6
  eps_max: 0.9
  no_bistability: true
  n_harmonics: 3
  multistart: 2
  max_iter: 80  # per Ipopt round: 25 (the default) ended both starts at Maximum_Iterations_Exceeded
  grid_points: 3
  reference_design: {supports.support2.sfd.C: 1.4e-5, supports.support2.k_bnl: 8.0e8}
outputs: {nodes: [support1, support2, support3, c1, c6, t2], figures: true}
