study: bad_study
model: ../good/small_rotor.yaml
analysis:
  type: optimise
  variables:
    - {name: supports.left.k_b, lower: 1.0e5, upper: 1.0e7}
  reference_design: {supports.right.k_b: 2.0e6}
